#include "compiler/passes/schedule.hpp"

namespace spikenerf::passes {

void schedule(ir::LoweredModel& m) {
  for (auto& n : m.nets) {
    isa::LoopSchedule s;  // the loop order map chose (docs/isa.md, "Windows")
    s.window = m.time_window;
    s.batch = m.sample_batch;
    for (const auto& q : n.layers) s.order.push_back(q.order);
    n.code = isa::canonical_code(static_cast<uint32_t>(n.layers.size()), m.T, m.t_temp, n.sigma_layer, n.sigma_neuron, s);
  }
  m.scheduled = true;
  ir::verify(m, "schedule");
}

}  // namespace spikenerf::passes
