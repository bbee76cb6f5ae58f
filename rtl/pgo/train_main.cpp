// The training run of the verilated model's profile-guided build (rtl/CMakeLists.txt,
// SPIKENERF_RTL_PGO): an instrumented copy of the model and its harness runs a few random
// programs of NeRF-like sizes (up to 128 neurons a layer, T up to 32, 128-sample packets) on
// the verilated spec, six on the event model and the same six time_batched on the windowed
// model, and GCC writes the branch and call counts it saw. Nothing here is checked: the regression
// (tests/regress) checks the optimised models against golden.
#include "arch/src/spec.hpp"
#include "compiler/isa/random_program.hpp"
#include "rtl/tb/rtl_backend.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <cstdio>
#include <exception>

int main() {
  using namespace spikenerf;
  try {
    const arch::ArchSpec arch = arch::load_arch_named(rtl::rtl_limits().arch);
    uint64_t cycles = 0;
    // Each seed's program runs twice: as drawn (no WIN: the event model, rtl::rtl_model_for)
    // and with windows of 4 steps and batches of 8, every layer time_batched (the windowed
    // model), so each model's profile comes from its own kind of program.
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      isa::RandomProgramOptions po;
      po.max_width = 128;
      po.max_T = 32;
      po.nets = 1;
      po.extreme = 0;
      const isa::Program ev = isa::random_program(seed, po);
      isa::LoopSchedule s;
      s.window = 4;
      s.batch = 8;  // s.order empty: every layer time_batched
      for (const isa::Program& prog : {ev, isa::reschedule(ev, s)}) {
        rtl::RtlOptions ro;
        ro.check_arch_hash = false;
        rtl::RtlBackend hw(prog, arch, ro);
        cycles += hw.run_fixed(sim::quantize_inputs(sim::random_batch(seed, prog, 0, 8, 16), prog)).counters.cycles;
      }
    }
    std::printf("rtl profile training: %llu machine cycles\n", static_cast<unsigned long long>(cycles));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtl profile training: %s\n", e.what());
    return 1;
  }
  return 0;
}
