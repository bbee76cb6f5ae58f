// `spikenerf bench systemc`: simulated cycles per wall second and samples per second of the
// SystemC cycle model on one core, with idle skipping (the default) and, in the same run, the
// same model cycle-stepped (every module evaluated every cycle); the ratio is the speed-up
// idle skipping buys. Golden's samples/s on the same packet is the baseline.
// Options (--set KEY=VALUE): arch=default, seed=5, width=64 (max layer width of the random
// program), T=32, rays=16, spr=8, program=FILE (a compiled .snp instead of a random program).
#include "arch/src/spec.hpp"
#include "cli/bench_registry.hpp"
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/systemc/systemc_backend.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <map>

namespace spikenerf::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct Speed {
  double seconds = 0, cycles_per_s = 0, samples_per_s = 0;
  uint64_t cycles = 0, samples = 0;
  int runs = 0;
};

template <typename F>
Speed measure(double budget, uint64_t samples_per_run, F run) {
  Speed s;
  const auto t0 = Clock::now();
  do {
    s.cycles += run();
    s.samples += samples_per_run;
    ++s.runs;
    s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (s.seconds < budget);
  s.cycles_per_s = static_cast<double>(s.cycles) / s.seconds;
  s.samples_per_s = static_cast<double>(s.samples) / s.seconds;
  return s;
}

BenchRegistrar reg("systemc", "SystemC cycle model: cycles/s and samples/s, idle skipping vs cycle-stepped",
                   [](const BenchArgs& a) {
  std::map<std::string, std::string> kv;
  for (const auto& e : a.extra) {
    const auto eq = e.find('=');
    if (eq == std::string::npos) fail("bench systemc: --set '{}': expected KEY=VALUE", e);
    kv[e.substr(0, eq)] = e.substr(eq + 1);
  }
  const auto num = [&](const char* k, int d) { return kv.count(k) ? std::stoi(kv[k]) : d; };
  const arch::ArchSpec arch = arch::load_arch_named(kv.count("arch") ? kv["arch"] : "default");
  const uint64_t seed = static_cast<uint64_t>(num("seed", 5));
  isa::Program prog;
  if (kv.count("program")) {
    prog = isa::load_program(kv["program"]);
  } else {
    isa::RandomProgramOptions po;
    po.max_width = num("width", 64);
    po.min_if_layers = 3;
    po.max_T = num("T", 32);
    po.nets = 1;
    po.extreme = 0;
    prog = isa::random_program(seed, po);
  }
  const sim::FixedBatch fb =
      sim::quantize_inputs(sim::random_batch(seed, prog, 0, num("rays", 16), num("spr", 8)), prog);
  const uint64_t P = static_cast<uint64_t>(fb.n_samples());

  sim::GoldenBackend golden(prog);
  const sim::BackendResult gr = golden.run_fixed(fb);
  sim::SystemcOptions so;
  so.check_arch_hash = false;
  sim::SystemcBackend sc(prog, arch, so);
  const sim::BackendResult r_skip = sc.run_fixed(fb);
  sc.set_skip_idle(false);
  const sim::BackendResult r_tick = sc.run_fixed(fb);
  if (r_skip.raw != gr.raw || r_tick.raw != gr.raw) fail("bench systemc: outputs differ from golden");
  if (r_skip.counters.cycles != r_tick.counters.cycles)
    fail("bench systemc: cycle-stepped run took {} cycles, idle-skipping {}", r_tick.counters.cycles,
         r_skip.counters.cycles);
  const uint64_t cyc = r_skip.counters.cycles;

  sc.set_skip_idle(true);
  const Speed skip = measure(a.seconds, P, [&] { return sc.run_fixed(fb).counters.cycles; });
  sc.set_skip_idle(false);
  const Speed tick = measure(a.seconds, P, [&] { return sc.run_fixed(fb).counters.cycles; });
  const Speed gold = measure(a.seconds, P, [&] {
    golden.run_fixed(fb);
    return uint64_t{0};
  });
  const double speedup = skip.cycles_per_s / tick.cycles_per_s;

  fmt::print("program: {} layers, {} inputs, T {}; packet {} samples; arch {} ({} cores × {} lanes)\n",
             prog.nets[0].layers.size(), prog.nets[0].consts.n_inputs, prog.meta.value("T", 0), P, arch.name,
             arch.cores, arch.lanes_per_core);
  fmt::print("cycles per run: {} (identical with and without idle skipping; outputs == golden)\n", cyc);
  fmt::print("systemc, idle skipping : {:>12.0f} cycles/s {:>10.0f} samples/s ({} runs, {:.2f} s)\n",
             skip.cycles_per_s, skip.samples_per_s, skip.runs, skip.seconds);
  fmt::print("systemc, cycle-stepped : {:>12.0f} cycles/s {:>10.0f} samples/s ({} runs, {:.2f} s)\n",
             tick.cycles_per_s, tick.samples_per_s, tick.runs, tick.seconds);
  fmt::print("golden (baseline)      : {:>12s}          {:>10.0f} samples/s ({} runs, {:.2f} s)\n", "-",
             gold.samples_per_s, gold.runs, gold.seconds);
  fmt::print("idle-skipping speed-up : {:.2f}x; target >= 1M cycles/s: {}\n", speedup,
             skip.cycles_per_s >= 1e6 ? "met" : "NOT met");
  if (!a.out_json.empty()) {
    nlohmann::json j = {{"bench", "systemc"},
                        {"arch", arch.name},
                        {"samples_per_run", P},
                        {"cycles_per_run", cyc},
                        {"skip_cycles_per_s", skip.cycles_per_s},
                        {"skip_samples_per_s", skip.samples_per_s},
                        {"tick_cycles_per_s", tick.cycles_per_s},
                        {"tick_samples_per_s", tick.samples_per_s},
                        {"golden_samples_per_s", gold.samples_per_s},
                        {"skip_speedup", speedup}};
    write_file_atomic(a.out_json, j.dump(2) + "\n");
  }
  return 0;
});

}  // namespace
}  // namespace spikenerf::cli
