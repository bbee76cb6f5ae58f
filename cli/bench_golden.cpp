// `spikenerf bench golden`: the golden model's synaptic operations per second (counted ACs over
// wall time) next to a plain vectorised int32 add loop measured in the same run (golden sums
// spiking rows into int32 partial sums), and the compile time of the network. Options
// (--set KEY=VALUE): preset=vanilla (a converted random-init network of that preset, calibrated
// on random scene points) or snn=SNN_FILE; arch=large; T=256; t_temp=T; samples=256 (rays of
// 32); threads=1; weight_bits, vmem_bits.
#include "arch/src/spec.hpp"
#include "cli/bench_common.hpp"
#include "cli/bench_registry.hpp"
#include "compiler/passes/pipeline.hpp"
#include "sim/golden/golden_backend.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>

namespace spikenerf::cli {
namespace {

using Clock = std::chrono::steady_clock;

BenchRegistrar reg("golden", "golden model: SOP/s vs a same-run plain vectorised int32 add loop; compile time", [](const BenchArgs& a) -> int {
  const BenchOptions o("golden", a.extra);
  const int T = o.get_int("T", 256);
  const int t_temp = o.get_int("t_temp", T);
  const int ns = o.get_int("samples", 256);
  const int threads = o.get_int("threads", 1);
  const std::string preset = o.get("preset", "vanilla");
  const std::string arch_name = o.get("arch", "large");
  ir::SnnModel snn;
  std::string what;
  double convert_s = 0;
  if (o.has("snn")) {
    what = o.get("snn", "");
    snn = ir::load_snn(what);
  } else {
    snn = random_init_snn(preset, T, t_temp, &convert_s);
    what = "random-init " + preset + " (calibrated on 4096 random points)";
  }
  // Compile time: the backend pipeline (quantize, map, schedule, emit), best of 3.
  passes::CompileState st;
  st.arch = arch::load_arch_named(arch_name);
  st.snn = snn;
  st.opt.T = static_cast<uint32_t>(T);
  st.opt.t_temp = static_cast<uint32_t>(t_temp);
  if (o.has("weight_bits")) st.opt.weight_bits = static_cast<uint32_t>(o.get_int("weight_bits", 16));
  if (o.has("vmem_bits")) st.opt.vmem_bits = static_cast<uint32_t>(o.get_int("vmem_bits", 32));
  double compile_s = 1e30;
  std::vector<passes::PassTiming> timing;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    timing = passes::run_pipeline(passes::snn_pipeline(), st);
    compile_s = std::min(compile_s, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  const isa::Program& prog = st.program;
  const auto& net = snn.nets[0];
  const nerf::PEConfig pe;
  if (net.n_inputs != pe.n_x() + pe.n_d())
    fail("bench golden: the SNN takes {} inputs, expected the default PE", net.n_inputs);
  const sim::SampleBatch b = random_batch(pe, ns, 32, 3);
  int max_n = 0;
  for (const auto& L : net.layers) max_n = std::max(max_n, L.n_out);
  const double peak_before = add_loop_peak<int32_t>(a.seconds / 4, max_n);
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
  const double peak_after = add_loop_peak<int32_t>(a.seconds / 4, max_n);
  const double peak = std::max(peak_before, peak_after);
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
  fmt::print("baseline     : {:.3e} adds/s (plain vectorised int32 add loop, rows of {}; before {:.3e}, after {:.3e})\n", peak, max_n, peak_before, peak_after);
  fmt::print("fraction     : {:.1f}% of the add-loop peak per thread (target >= 25%)\n", 100 * sops / peak / threads);
  if (!a.out_json.empty()) {
    nlohmann::json j{{"network", what},        {"arch", arch_name},       {"T", T},
                     {"t_temp", t_temp},       {"samples", b.n_samples()}, {"runs", reps},
                     {"threads", threads},     {"seconds", el},           {"ac", c.ac},
                     {"sop_per_s", sops},      {"samples_per_s", sps},    {"peak_adds_per_s", peak}, {"peak_element", "int32"},
                     {"fraction_of_peak", sops / peak / threads}, {"compile_seconds", compile_s},
                     {"convert_seconds", convert_s}, {"coding", snn.coding}};
    write_file_atomic(a.out_json, j.dump(2) + "\n");
  }
  return 0;
});

}  // namespace
}  // namespace spikenerf::cli
