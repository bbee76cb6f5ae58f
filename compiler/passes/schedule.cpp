#include "compiler/passes/schedule.hpp"

namespace spikenerf::passes {

void schedule(ir::LoweredModel& m) {
  for (auto& n : m.nets)
    n.code = isa::canonical_code(static_cast<uint32_t>(n.layers.size()), m.T, m.t_temp, n.sigma_layer, n.sigma_neuron);
  m.scheduled = true;
  ir::verify(m, "schedule");
}

}  // namespace spikenerf::passes
