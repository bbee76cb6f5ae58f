// `spikenerf bench reference`: the float reference SNN's synaptic operations per second (counted
// ACs over wall time) next to this machine's plain vectorised add loop measured in the same run,
// and samples/s at T = 256. Options (--set KEY=VALUE): preset=vanilla (a converted random-init
// network of that preset, calibrated on random scene points) or model=SNN_FILE; T=256;
// samples=64 (per measurement batch, as rays of 16 samples); coding=poisson|deterministic.
#include "cli/bench_registry.hpp"
#include "compiler/isa/numerics.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/reference/reference_backend.hpp"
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
    if (eq == std::string::npos) fail("bench reference: --set '{}': expected KEY=VALUE", e);
    kv[e.substr(0, eq)] = e.substr(eq + 1);
  }
  return kv;
}

// The baseline: rows of `n` doubles added into an accumulator, the same operation the backend
// does per spike, over a weight table that fits in L2 (as a layer's rows do).
__attribute__((noinline)) void add_rows(double* __restrict z, const double* __restrict w, int rows, int n,
                                        const int* order, int count) {
  for (int k = 0; k < count; ++k) {
    const double* r = w + static_cast<size_t>(order[k % rows]) * n;
    for (int o = 0; o < n; ++o) z[o] += r[o];
  }
}

double peak_adds_per_s(double seconds, int n) {
  const int rows = 256;
  std::vector<double> w(static_cast<size_t>(rows) * n), z(static_cast<size_t>(n), 0.0);
  std::mt19937 rng(1);
  for (auto& x : w) x = std::uniform_real_distribution<double>(-1e-3, 1e-3)(rng);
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
  volatile double sink = z[0];
  (void)sink;
  return static_cast<double>(adds) / el;
}

// Random scene points inside [−1.5, 1.5]^3 and unit directions, encoded as the renderer does.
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

BenchRegistrar reg("reference", "reference SNN: SOP/s vs a plain vectorised add loop, samples/s at T=256",
                   [](const BenchArgs& a) -> int {
                     auto kv = parse_kv(a.extra);
                     const int T = kv.count("T") ? std::stoi(kv["T"]) : 256;
                     const int ns = kv.count("samples") ? std::stoi(kv["samples"]) : 64;
                     const std::string preset = kv.count("preset") ? kv["preset"] : "vanilla";
                     ir::SnnModel snn;
                     std::string what;
                     if (kv.count("model")) {
                       snn = ir::load_snn(kv["model"]);
                       what = kv["model"];
                     } else {
                       nerf::Model m;
                       m.preset = preset;
                       m.coarse = nerf::make_network(nerf::preset(preset), m.pe, 600.f, 1);
                       passes::ConvertSpec spec;
                       spec.T = T;
                       spec.t_temp = T;
                       snn = passes::convert(m, {random_inputs(m.pe, 4096, 2)}, spec);
                       what = "random-init " + preset + " (calibrated on random points)";
                     }
                     if (kv.count("coding")) snn.coding = kv["coding"];
                     sim::ReferenceOptions o;
                     o.T = T;
                     o.t_temp = T;
                     sim::ReferenceBackend be(snn, o);
                     const auto& net = snn.nets[0];
                     // A batch of ns samples (rays of 16) at random points.
                     sim::SampleBatch b;
                     b.n_inputs = net.n_inputs;
                     b.samples_per_ray = std::min(16, ns);
                     b.n_rays = std::max(1, ns / b.samples_per_ray);
                     nerf::PEConfig pe;
                     if (net.n_inputs != pe.n_x() + pe.n_d()) fail("bench reference: the SNN takes {} inputs, expected the default PE", net.n_inputs);
                     const auto x = random_inputs(pe, b.n_samples(), 3);
                     for (int s = 0; s < b.n_samples(); ++s) {
                       for (int i = 0; i < net.n_inputs; ++i) b.inputs.push_back(static_cast<float>(x(s, i)));
                       b.delta.push_back(0.01f);
                       b.sample_id.push_back(static_cast<uint32_t>(s));
                     }
                     int max_n = 0;
                     for (const auto& L : net.layers) max_n = std::max(max_n, L.n_out);
                     const double peak = peak_adds_per_s(a.seconds / 2, max_n);
                     sim::Counters c;
                     const auto t0 = Clock::now();
                     double el = 0;
                     int reps = 0;
                     while (el < a.seconds || reps == 0) {
                       c.add(be.run(b).counters);
                       ++reps;
                       el = std::chrono::duration<double>(Clock::now() - t0).count();
                     }
                     const double sops = static_cast<double>(c.ac) / el;
                     const double sps = static_cast<double>(c.samples) / el;
                     const double rate = static_cast<double>(c.spikes) /
                                         std::max(1.0, static_cast<double>(c.sample_steps));
                     fmt::print("network      : {}\n", what);
                     fmt::print("T            : {} (no ETS), {} samples x {} runs, {} coding\n", T, b.n_samples(), reps, snn.coding);
                     fmt::print("spikes/step  : {:.1f} hidden, {:.1f} input per sample-step\n", rate,
                                static_cast<double>(c.input_spikes) / std::max<double>(1.0, c.sample_steps));
                     fmt::print("reference    : {:.3e} SOP/s (ACs {} in {:.2f} s), {:.1f} samples/s\n", sops, c.ac, el, sps);
                     fmt::print("baseline     : {:.3e} adds/s (plain vectorised row-add loop, rows of {} doubles)\n", peak, max_n);
                     fmt::print("fraction     : {:.1f}% of the add-loop peak (target >= 25%)\n", 100 * sops / peak);
                     if (!a.out_json.empty()) {
                       nlohmann::json j{{"network", what},      {"T", T},           {"samples", b.n_samples()},
                                        {"runs", reps},          {"seconds", el},    {"ac", c.ac},
                                        {"sop_per_s", sops},     {"samples_per_s", sps}, {"peak_adds_per_s", peak},
                                        {"fraction_of_peak", sops / peak}, {"coding", snn.coding}};
                       write_file_atomic(a.out_json, j.dump(2) + "\n");
                     }
                     return 0;
                   });

}  // namespace
}  // namespace spikenerf::cli
