#pragma once
// Spike router: removes one spike per cycle from each core's spike FIFO (on the falling edge,
// so that within a cycle the drain comes before the core's write at the next rising edge,
// docs/architecture.md "Spike FIFO") and delivers it to every core over the topology. In
// idle-skipping mode the cores account the FIFO in closed form and the router sleeps.
#include "sim/systemc/machine.hpp"
#include "sim/systemc/spike_fifo.hpp"

#include <systemc>

#include <vector>

namespace spikenerf::sim::sc {

class SpikeRouter : public sc_core::sc_module {
 public:
  sc_core::sc_in<bool> clk{"clk"};
  sc_core::sc_in<uint32_t> run_seq{"run_seq"};
  SpikeRouter(sc_core::sc_module_name n, Snpu& m, std::vector<SpikeFifo>& fifos);
  uint64_t popped() const { return popped_; }

 private:
  void drain();
  Snpu& m_;
  std::vector<SpikeFifo>& fifos_;
  uint64_t popped_ = 0;
};

}  // namespace spikenerf::sim::sc
