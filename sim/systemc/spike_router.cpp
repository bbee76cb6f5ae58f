#include "sim/systemc/spike_router.hpp"

namespace spikenerf::sim::sc {

SpikeRouter::SpikeRouter(sc_core::sc_module_name n, Snpu& m, std::vector<SpikeFifo>& fifos,
                         std::vector<SpikeLink>& links)
    : sc_core::sc_module(n), m_(m), fifos_(fifos), links_(links) {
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
  const Timing& tm = m_.cfg.tm;
  for (uint32_t c = 0; c < tm.cores; ++c) {
    links_[c].advance();  // ids already on the links move first, the popped one enters behind
    uint32_t id = 0;
    if (fifos_[c].pop(id)) {
      links_[c].enter(id, tm.hop(c));
      ++popped_;
    }
  }
}

}  // namespace spikenerf::sim::sc
