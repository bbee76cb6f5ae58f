#include "sim/systemc/spike_router.hpp"

namespace spikenerf::sim::sc {

SpikeRouter::SpikeRouter(sc_core::sc_module_name n, Snpu& m, std::vector<SpikeFifo>& fifos)
    : sc_core::sc_module(n), m_(m), fifos_(fifos) {
  SC_HAS_PROCESS(SpikeRouter);
  SC_METHOD(drain);
  sensitive << clk.neg();
  dont_initialize();
}

void SpikeRouter::drain() {
  if (m_.cfg.skip_idle) {
    next_trigger(run_seq.value_changed_event());  // re-check the mode on the next run
    return;
  }
  for (uint32_t c = 0; c < m_.cfg.tm.cores; ++c) popped_ += fifos_[c].pop();
}

}  // namespace spikenerf::sim::sc
