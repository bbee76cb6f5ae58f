// `spikenerf bench reference`: the float reference SNN's synaptic operations per second (counted
// ACs over wall time) next to a plain vectorised double add loop measured in the same run (the
// reference accumulates in double), and samples/s at T = 256. Options (--set KEY=VALUE):
// preset=vanilla (a converted random-init network of that preset, calibrated on random scene
// points) or model=SNN_FILE; T=256; samples=64 (per measurement batch, as rays of 16 samples);
// coding=poisson|deterministic.
#include "cli/bench_common.hpp"
#include "cli/bench_registry.hpp"
#include "sim/reference/reference_backend.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>

namespace spikenerf::cli {
namespace {

using Clock = std::chrono::steady_clock;

BenchRegistrar reg("reference", "reference SNN: SOP/s vs a same-run plain vectorised double add loop, samples/s at T=256",
                   [](const BenchArgs& a) -> int {
  const BenchOptions o("reference", a.extra);
  const int T = o.get_int("T", 256);
  const int ns = o.get_int("samples", 64);
  const std::string preset = o.get("preset", "vanilla");
  ir::SnnModel snn;
  std::string what;
  if (o.has("model")) {
    what = o.get("model", "");
    snn = ir::load_snn(what);
  } else {
    snn = random_init_snn(preset, T, T);
    what = "random-init " + preset + " (calibrated on 4096 random points)";
  }
  if (o.has("coding")) snn.coding = o.get("coding", "");
  sim::ReferenceOptions ro;
  ro.T = T;
  ro.t_temp = T;
  sim::ReferenceBackend be(snn, ro);
  const auto& net = snn.nets[0];
  const nerf::PEConfig pe;
  if (net.n_inputs != pe.n_x() + pe.n_d()) fail("bench reference: the SNN takes {} inputs, expected the default PE", net.n_inputs);
  const sim::SampleBatch b = random_batch(pe, ns, 16, 3);
  int max_n = 0;
  for (const auto& L : net.layers) max_n = std::max(max_n, L.n_out);
  const double peak_before = add_loop_peak<double>(a.seconds / 4, max_n);
  sim::Counters c;
  const auto t0 = Clock::now();
  double el = 0;
  int reps = 0;
  while (el < a.seconds || reps == 0) {
    c.add(be.run(b).counters);
    ++reps;
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const double peak_after = add_loop_peak<double>(a.seconds / 4, max_n);
  const double peak = std::max(peak_before, peak_after);
  const double sops = static_cast<double>(c.ac) / el;
  const double sps = static_cast<double>(c.samples) / el;
  const double rate = static_cast<double>(c.spikes) / std::max(1.0, static_cast<double>(c.sample_steps));
  fmt::print("network      : {}\n", what);
  fmt::print("T            : {} (no ETS), {} samples x {} runs, {} coding\n", T, b.n_samples(), reps, snn.coding);
  fmt::print("spikes/step  : {:.1f} hidden, {:.1f} input per sample-step\n", rate,
             static_cast<double>(c.input_spikes) / std::max<double>(1.0, c.sample_steps));
  fmt::print("reference    : {:.3e} SOP/s (ACs {} in {:.2f} s), {:.1f} samples/s\n", sops, c.ac, el, sps);
  fmt::print("baseline     : {:.3e} adds/s (plain vectorised double add loop, rows of {}; before {:.3e}, after {:.3e})\n", peak, max_n, peak_before, peak_after);
  fmt::print("fraction     : {:.1f}% of the add-loop peak (target >= 25%)\n", 100 * sops / peak);
  if (!a.out_json.empty()) {
    nlohmann::json j{{"network", what},      {"T", T},           {"samples", b.n_samples()},
                     {"runs", reps},          {"seconds", el},    {"ac", c.ac},
                     {"sop_per_s", sops},     {"samples_per_s", sps}, {"peak_adds_per_s", peak},
                     {"peak_element", "double"}, {"fraction_of_peak", sops / peak}, {"coding", snn.coding}};
    write_file_atomic(a.out_json, j.dump(2) + "\n");
  }
  return 0;
});

}  // namespace
}  // namespace spikenerf::cli
