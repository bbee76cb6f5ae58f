// `spikenerf bench golden`: the golden model's synaptic operations per second (counted ACs over
// wall time) next to a plain vectorised int16→int32 row-add loop measured in the same run,
// and the compile time of the network. Options (--set KEY=VALUE): preset=vanilla (a converted
// random-init network of that preset, calibrated on random scene points) or snn=SNN_FILE;
// arch=large; T=64; t_temp=T; samples=256 (rays of 32); threads=1; weight_bits, vmem_bits.
#include "arch/src/spec.hpp"
#include "cli/bench_registry.hpp"
#include "compiler/passes/convert.hpp"
#include "compiler/passes/pipeline.hpp"
#include "sim/golden/golden_backend.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/nerf/model.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <random>

namespace spikenerf::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::map<std::string, std::string> parse_kv(const std::vector<std::string>& extra) {
  std::map<std::string, std::string> kv;
  for (const auto& e : extra) {
    const auto eq = e.find('=');
    if (eq == std::string::npos) fail("bench golden: --set '{}': expected KEY=VALUE", e);
    kv[e.substr(0, eq)] = e.substr(eq + 1);
  }
  return kv;
}

// The baseline: the operation golden does per spike (an int16 weight row added into int32
// partial sums) over a table of 256 rows, in a scrambled order, with nothing else around it.
__attribute__((noinline)) void add_rows(int32_t* __restrict z, const int16_t* __restrict w, int rows, int n,
                                        const int* order, int count) {
  for (int k = 0; k < count; ++k) {
    const int16_t* r = w + static_cast<size_t>(order[k % rows]) * n;
    for (int o = 0; o < n; ++o) z[o] += r[o];
  }
}

double peak_adds_per_s(double seconds, int n) {
  const int rows = 256;
  std::vector<int16_t> w(static_cast<size_t>(rows) * n);
  std::vector<int32_t> z(static_cast<size_t>(n), 0);
  std::mt19937 rng(1);
  for (auto& x : w) x = static_cast<int16_t>(rng() % 64) - 32;
  std::vector<int> order(rows);
  for (int i = 0; i < rows; ++i) order[i] = static_cast<int>((static_cast<uint32_t>(i) * 2654435761u) % rows);
  uint64_t adds = 0;
  const auto t0 = Clock::now();
  double el = 0;
  while (el < seconds) {
    add_rows(z.data(), w.data(), rows, n, order.data(), 4096);
    adds += 4096ull * static_cast<uint64_t>(n);
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  volatile int32_t sink = z[0];
  (void)sink;
  return static_cast<double>(adds) / el;
}

Eigen::MatrixXd random_inputs(const nerf::PEConfig& pe, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-1.5f, 1.5f);
  Eigen::MatrixXd m(n, pe.n_x() + pe.n_d());
  std::vector<float> gx(static_cast<size_t>(pe.n_x())), gd(static_cast<size_t>(pe.n_d()));
  for (int s = 0; s < n; ++s) {
    float x[3], d[3], nd = 0;
    for (int i = 0; i < 3; ++i) {
      x[i] = U(rng);
      d[i] = U(rng);
      nd += d[i] * d[i];
    }
    for (float& v : d) v /= std::sqrt(nd);
    nerf::encode(x, pe.lx, pe.identity, gx.data());
    nerf::encode(d, pe.ld, pe.identity, gd.data());
    for (int i = 0; i < pe.n_x(); ++i) m(s, i) = gx[static_cast<size_t>(i)];
    for (int i = 0; i < pe.n_d(); ++i) m(s, pe.n_x() + i) = gd[static_cast<size_t>(i)];
  }
  return m;
}

BenchRegistrar reg("golden", "golden model: SOP/s vs a same-run int16 row-add loop; compile time", [](const BenchArgs& a) -> int {
  auto kv = parse_kv(a.extra);
  const int T = kv.count("T") ? std::stoi(kv["T"]) : 64;
  const int t_temp = kv.count("t_temp") ? std::stoi(kv["t_temp"]) : T;
  const int ns = kv.count("samples") ? std::stoi(kv["samples"]) : 256;
  const int threads = kv.count("threads") ? std::stoi(kv["threads"]) : 1;
  const std::string preset = kv.count("preset") ? kv["preset"] : "vanilla";
  const std::string arch_name = kv.count("arch") ? kv["arch"] : "large";
  ir::SnnModel snn;
  std::string what;
  double convert_s = 0;
  nerf::PEConfig pe;
  if (kv.count("snn")) {
    snn = ir::load_snn(kv["snn"]);
    what = kv["snn"];
  } else {
    nerf::Model m;
    m.preset = preset;
    m.coarse = nerf::make_network(nerf::preset(preset), m.pe, 600.f, 1);
    pe = m.pe;
    passes::ConvertSpec spec;
    spec.T = T;
    spec.t_temp = t_temp;
    const auto t0 = Clock::now();
    snn = passes::convert(m, {random_inputs(m.pe, 4096, 2)}, spec);
    convert_s = std::chrono::duration<double>(Clock::now() - t0).count();
    what = "random-init " + preset + " (calibrated on 4096 random points)";
  }
  // Compile time: the backend pipeline (quantize, map, schedule, emit), best of 3.
  passes::CompileState st;
  st.arch = arch::load_arch_named(arch_name);
  st.snn = snn;
  st.opt.T = static_cast<uint32_t>(T);
  st.opt.t_temp = static_cast<uint32_t>(t_temp);
  if (kv.count("weight_bits")) st.opt.weight_bits = static_cast<uint32_t>(std::stoi(kv["weight_bits"]));
  if (kv.count("vmem_bits")) st.opt.vmem_bits = static_cast<uint32_t>(std::stoi(kv["vmem_bits"]));
  double compile_s = 1e30;
  std::vector<passes::PassTiming> timing;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    timing = passes::run_pipeline(passes::snn_pipeline(), st);
    compile_s = std::min(compile_s, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  const isa::Program& prog = st.program;
  const auto& net = snn.nets[0];
  sim::SampleBatch b;
  b.n_inputs = net.n_inputs;
  b.samples_per_ray = std::min(32, ns);
  b.n_rays = std::max(1, ns / b.samples_per_ray);
  if (net.n_inputs != pe.n_x() + pe.n_d())
    fail("bench golden: the SNN takes {} inputs, expected the default PE", net.n_inputs);
  const auto x = random_inputs(pe, b.n_samples(), 3);
  for (int s = 0; s < b.n_samples(); ++s) {
    for (int i = 0; i < net.n_inputs; ++i) b.inputs.push_back(static_cast<float>(x(s, i)));
    b.delta.push_back(0.01f);
    b.sample_id.push_back(static_cast<uint32_t>(s));
  }
  int max_n = 0;
  for (const auto& L : net.layers) max_n = std::max(max_n, L.n_out);
  const double peak = peak_adds_per_s(a.seconds / 2, max_n);
  sim::GoldenBackend be(prog, threads);
  const sim::FixedBatch fb = sim::quantize_inputs(b, prog);
  sim::Counters c;
  const auto t0 = Clock::now();
  double el = 0;
  int reps = 0;
  while (el < a.seconds || reps == 0) {
    c.add(be.run_fixed(fb).counters);
    ++reps;
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const double sops = static_cast<double>(c.ac) / el;
  const double sps = static_cast<double>(c.samples) / el;
  std::string per;
  for (const auto& t : timing) per += fmt::format(" {} {:.1f} ms,", t.name, 1e3 * t.seconds);
  fmt::print("network      : {}\n", what);
  fmt::print("compile      : {:.1f} ms for quantize+map+schedule+emit on arch {} (best of 3;{} last run){}\n",
             1e3 * compile_s, arch_name, per,
             convert_s > 0 ? fmt::format("; convert {:.1f} ms", 1e3 * convert_s) : std::string());
  fmt::print("T            : {}, T_temp {}, {} samples x {} runs, {} coding, {} thread(s)\n", T, t_temp, b.n_samples(),
             reps, snn.coding, threads);
  fmt::print("spikes/step  : {:.1f} hidden, {:.1f} input per sample-step; {} saturations\n",
             static_cast<double>(c.spikes) / std::max<double>(1.0, c.sample_steps),
             static_cast<double>(c.input_spikes) / std::max<double>(1.0, c.sample_steps), c.saturations);
  fmt::print("golden       : {:.3e} SOP/s (ACs {} in {:.2f} s), {:.1f} samples/s\n", sops, c.ac, el, sps);
  fmt::print("baseline     : {:.3e} adds/s (plain vectorised int16 row-add loop, rows of {})\n", peak, max_n);
  fmt::print("fraction     : {:.1f}% of the add-loop peak per thread (target >= 25%)\n", 100 * sops / peak / threads);
  if (!a.out_json.empty()) {
    nlohmann::json j{{"network", what},        {"arch", arch_name},       {"T", T},
                     {"t_temp", t_temp},       {"samples", b.n_samples()}, {"runs", reps},
                     {"threads", threads},     {"seconds", el},           {"ac", c.ac},
                     {"sop_per_s", sops},      {"samples_per_s", sps},    {"peak_adds_per_s", peak},
                     {"fraction_of_peak", sops / peak / threads}, {"compile_seconds", compile_s},
                     {"convert_seconds", convert_s}, {"coding", snn.coding}};
    write_file_atomic(a.out_json, j.dump(2) + "\n");
  }
  return 0;
});

}  // namespace
}  // namespace spikenerf::cli
