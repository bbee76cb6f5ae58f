#pragma once
// `schedule`: the time-step loop of every network (docs/isa.md, "Canonical program"): phase 1
// runs steps 1..T_temp for the whole packet, ETS on the σ neuron, phase 2 runs steps
// T_temp+1..T for the samples that survive. Layers run in topological order in each step.
// With a time_batched spec (map set time_window) every loop body opens with `WIN W, B` and
// each layer runs its W steps × B samples at a time in the order map chose for it.
#include "compiler/ir/lowered.hpp"

namespace spikenerf::passes {

void schedule(ir::LoweredModel& m);

}  // namespace spikenerf::passes
