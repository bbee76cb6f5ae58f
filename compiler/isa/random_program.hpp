#pragma once
// Small valid random programs for property tests: golden, systemc and rtl must agree on every
// one of them (docs/isa.md). The inputs that go with them are sim::random_batch
// (sim/common/quantize_inputs.hpp), which lives below sim so that compiler never depends on it.
#include "compiler/isa/program.hpp"

#include <cstdint>

namespace spikenerf::isa {

struct RandomProgramOptions {
  int min_if_layers = 1, max_if_layers = 4;
  int max_width = 40;      // IF widths and the number of inputs are drawn from 1..max_width
  int max_T = 12;
  int nets = 0;            // 1 or 2; 0 draws it
  double extreme = 0.1;    // probability of an extreme weight / bias / threshold
  int coding = -1;         // -1 draws it, else isa::Coding
  int weight_bits = 0;     // 0 draws 2..16
  int vmem_bits = 0;       // 0 draws 8..32
  double signed_if = 0;    // probability that an IF layer has signed spikes (0: never drawn, as before)
};

// Deterministic in `seed`. Every program passes isa::validate_program, has one σ OUT layer
// (the ETS target) and an rgb OUT layer, and runs the canonical code (ETS split when t_temp < T).
Program random_program(uint64_t seed, const RandomProgramOptions& o = {});

// The same program with its canonical code rebuilt for another loop order (docs/isa.md,
// "Windows"): T and t_temp from META, the ETS target from the code. `s.window == 0` gives the
// event step loop back.
Program reschedule(const Program& p, const LoopSchedule& s);

// A random loop schedule for `p` (the property tests of systemc and rtl draw theirs here):
// window 1..max_window, batch 1..max_batch and, for a one-network program in a third of the
// draws, a random loop order per layer (else time_batched for all). `g` is any 64-bit
// generator value source: it is called for each draw, in that order.
template <class Gen>
LoopSchedule random_schedule(Gen& g, const Program& p, uint32_t max_window, uint32_t max_batch) {
  LoopSchedule s;
  s.window = 1 + static_cast<uint32_t>(g() % max_window);
  s.batch = 1 + static_cast<uint32_t>(g() % max_batch);
  if (p.nets.size() == 1 && g() % 3 == 0)
    for (size_t l = 0; l < p.nets[0].layers.size(); ++l)
      s.order.push_back(g() % 2 ? LoopOrder::TIME_BATCHED : LoopOrder::EVENT);
  return s;
}

}  // namespace spikenerf::isa
