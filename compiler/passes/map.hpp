#pragma once
// `map`: place every layer on the cores of an architecture (docs/architecture.md, Mapping:
// neurons in contiguous blocks of ceil(n_out/C), so core 0 is the busiest) and check the
// SRAM capacities. One network is resident at a time (coarse and fine packets reload the
// weights); the state of every sample of a packet stays in the vmem SRAM across time steps.
#include "arch/src/spec.hpp"
#include "compiler/ir/lowered.hpp"

namespace spikenerf::passes {

void map_to_arch(ir::LoweredModel& m, const arch::ArchSpec& a);

}  // namespace spikenerf::passes
