#pragma once
// Spike router: removes one spike id per cycle from each core's spike FIFO (on the falling
// edge, so that within a cycle the drain comes before the core's write at the next rising
// edge, docs/architecture.md "Spike FIFO") and moves it hop by hop through the core's
// broadcast path (SpikeLink: hop_cycles link registers per hop, hops_c hops on the spec's
// topology) into the spike vector of every core. In idle-skipping mode the cores account the
// FIFO and the links in closed form, write their spikes directly, and the router sleeps.
#include "sim/systemc/machine.hpp"
#include "sim/systemc/spike_fifo.hpp"
#include "sim/systemc/spike_link.hpp"

#include <systemc>

#include <vector>

namespace spikenerf::sim::sc {

class SpikeRouter : public sc_core::sc_module {
 public:
  sc_core::sc_in<bool> clk{"clk"};
  sc_core::sc_in<uint32_t> run_seq{"run_seq"};
  SpikeRouter(sc_core::sc_module_name n, Snpu& m, std::vector<SpikeFifo>& fifos, std::vector<SpikeLink>& links);
  uint64_t popped() const { return popped_; }

 private:
  void drain();
  Snpu& m_;
  std::vector<SpikeFifo>& fifos_;
  std::vector<SpikeLink>& links_;
  uint64_t popped_ = 0;
};

}  // namespace spikenerf::sim::sc
