// `spikenerf bench rtl`: simulated SNPU cycles per wall second and per CPU second (of this
// thread) of the Verilator RTL, and in the same run the SystemC cycle model's on the same
// program, inputs and architecture; the
// ratio systemc/rtl is the reason the cycle model exists (target >= 10x). Both count the
// machine cycles of the run (counters.cycles) and both include their own packet load.
// Options (--set KEY=VALUE): arch=default (a config of arch/configs, within the verilated
// model), seed=3, width=40 (max layer width of the random program), T=12, rays=8, spr=16;
// program=FILE.snp runs a compiled program (network 0) instead of the random one, on the same
// random packet.
#include "arch/src/spec.hpp"
#include "cli/bench_registry.hpp"
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "rtl/tb/rtl_backend.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/systemc/systemc_backend.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>

namespace spikenerf::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct Speed {
  double cycles_per_s = 0, seconds = 0;          // per wall second
  double cycles_per_cpu_s = 0, cpu_seconds = 0;  // per CPU second of this thread
  uint64_t cycles = 0;
  int runs = 0;
};

// CPU time of the calling thread: both simulators run on it, and other processes' load on
// the machine does not count (wall time does).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <typename F>
Speed measure(double budget, F run) {
  Speed s;
  const auto t0 = Clock::now();
  const double c0 = thread_cpu_seconds();
  do {
    s.cycles += run();
    ++s.runs;
    s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (s.seconds < budget);
  s.cpu_seconds = thread_cpu_seconds() - c0;
  s.cycles_per_s = static_cast<double>(s.cycles) / s.seconds;
  s.cycles_per_cpu_s = static_cast<double>(s.cycles) / std::max(s.cpu_seconds, 1e-9);
  return s;
}

BenchRegistrar reg("rtl", "Verilator RTL cycles/s vs the SystemC model on the same program", [](const BenchArgs& a) {
  std::map<std::string, std::string> kv;
  for (const auto& e : a.extra) {
    const auto eq = e.find('=');
    if (eq == std::string::npos) fail("bench rtl: --set '{}': expected KEY=VALUE", e);
    const std::string k = e.substr(0, eq);
    if (k != "arch" && k != "seed" && k != "width" && k != "T" && k != "rays" && k != "spr" && k != "program")
      fail("bench rtl: --set '{}': unknown key '{}' (expected arch, seed, width, T, rays, spr or program)", e, k);
    kv[k] = e.substr(eq + 1);
  }
  const auto num = [&](const char* k, int d) { return kv.count(k) ? std::stoi(kv[k]) : d; };
  const arch::ArchSpec arch = arch::load_arch_named(kv.count("arch") ? kv["arch"] : "default");
  isa::RandomProgramOptions po;
  po.max_width = num("width", 40);
  po.max_T = num("T", 12);
  po.nets = 1;
  po.extreme = 0;
  const std::string file = kv.count("program") ? kv["program"] : "";
  const isa::Program prog =
      file.empty() ? isa::random_program(static_cast<uint64_t>(num("seed", 3)), po) : isa::load_program(file);
  const sim::FixedBatch fb = sim::quantize_inputs(
      sim::random_batch(static_cast<uint64_t>(num("seed", 3)), prog, 0, num("rays", 8), num("spr", 16)), prog);

  sim::GoldenBackend golden(prog);
  const sim::BackendResult gr = golden.run_fixed(fb);
  rtl::RtlOptions ro;
  ro.check_arch_hash = false;
  rtl::RtlBackend rtl(prog, arch, ro);
  sim::SystemcOptions so;
  so.check_arch_hash = false;
  sim::SystemcBackend sc(prog, arch, so);
  sim::BackendResult rr, sr;
  const uint64_t ticks0 = rtl.total_ticks();
  const Speed rs = measure(a.seconds, [&] {
    rr = rtl.run_fixed(fb);
    return rr.counters.cycles;
  });
  const Speed ss = measure(a.seconds, [&] {
    sr = sc.run_fixed(fb);
    return sr.counters.cycles;
  });
  // The RTL also clocks the host DMA (code, descriptors, packet in; results out) that the
  // machine-cycle counter leaves out: its clock rate is the simulator's raw speed.
  const double ticks_per_s = static_cast<double>(rtl.total_ticks() - ticks0) / rs.seconds;
  const double ticks_per_cpu_s = static_cast<double>(rtl.total_ticks() - ticks0) / std::max(rs.cpu_seconds, 1e-9);
  const bool exact = rr.raw == gr.raw && sr.raw == gr.raw;
  const double ratio = ss.cycles_per_s / rs.cycles_per_s;
  const double cpu_ratio = ss.cycles_per_cpu_s / rs.cycles_per_cpu_s;
  const std::string what = file.empty() ? fmt::format("random seed {}", num("seed", 3)) : file;
  fmt::print("program: {}, {} layers, {} inputs; packet {} samples (seed {}); arch {}; rtl model {}\n", what,
             prog.nets[0].layers.size(), prog.nets[0].consts.n_inputs, fb.n_samples(), num("seed", 3), arch.name,
             rtl::to_string(rtl.model()));
  fmt::print("cycles per run: rtl {} systemc {} ({})\n", rr.counters.cycles, sr.counters.cycles,
             rr.counters.cycles == sr.counters.cycles ? "equal" : "DIFFERENT");
  fmt::print("outputs bit-identical to golden: {}\n", exact ? "yes" : "NO");
  fmt::print("{:<8}  {:>14} {:>14} {:>6} {:>8} {:>8}\n", "", "cycles/wall s", "cycles/CPU s", "runs", "wall s",
             "CPU s");
  fmt::print("{:<8}  {:>14.0f} {:>14.0f} {:>6} {:>8.2f} {:>8.2f}\n", "rtl", rs.cycles_per_s, rs.cycles_per_cpu_s, rs.runs,
             rs.seconds, rs.cpu_seconds);
  fmt::print("{:<8}  {:>14.0f} {:>14.0f} {:>6} {:>8.2f} {:>8.2f}\n", "systemc", ss.cycles_per_s, ss.cycles_per_cpu_s,
             ss.runs, ss.seconds, ss.cpu_seconds);
  fmt::print("rtl clock ticks incl. host DMA: {:.0f}/wall s, {:.0f}/CPU s\n", ticks_per_s, ticks_per_cpu_s);
  fmt::print("systemc/rtl speed ratio: {:.1f}x wall, {:.1f}x CPU (target >= 10x)\n", ratio, cpu_ratio);
  if (!a.out_json.empty()) {
    nlohmann::json j = {{"bench", "rtl"},
                        {"arch", arch.name},
                        {"rtl_model", rtl::to_string(rtl.model())},
                        {"samples", fb.n_samples()},
                        {"cycles_rtl", rr.counters.cycles},
                        {"cycles_systemc", sr.counters.cycles},
                        {"bit_exact_vs_golden", exact},
                        {"program", file.empty() ? nlohmann::json(nullptr) : nlohmann::json(file)},
                        {"seed", num("seed", 3)},
                        {"rtl_cycles_per_s", rs.cycles_per_s},
                        {"rtl_cycles_per_cpu_s", rs.cycles_per_cpu_s},
                        {"rtl_wall_s", rs.seconds},
                        {"rtl_cpu_s", rs.cpu_seconds},
                        {"rtl_ticks_per_s", ticks_per_s},
                        {"rtl_ticks_per_cpu_s", ticks_per_cpu_s},
                        {"rtl_runs", rs.runs},
                        {"systemc_runs", ss.runs},
                        {"systemc_cycles_per_s", ss.cycles_per_s},
                        {"systemc_cycles_per_cpu_s", ss.cycles_per_cpu_s},
                        {"systemc_wall_s", ss.seconds},
                        {"systemc_cpu_s", ss.cpu_seconds},
                        {"ratio", ratio},
                        {"ratio_cpu", cpu_ratio}};
    write_file_atomic(a.out_json, j.dump(2) + "\n");
  }
  return 0;
});

}  // namespace
}  // namespace spikenerf::cli
