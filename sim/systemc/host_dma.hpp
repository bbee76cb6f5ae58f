#pragma once
// Host DMA: moves the packet's per-sample words (sample id, δ, inputs) into the input buffer
// at the start of a run and reports the words moved both ways. Double-buffered against the
// previous packet, so its cycles are counted as `busy.dma`, not in `cycles`
// (docs/architecture.md, "Busy cycles per unit").
#include "sim/systemc/clocked_module.hpp"
#include "sim/systemc/machine.hpp"

namespace spikenerf::sim::sc {

class HostDma : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> run_seq{"run_seq"};
  sc_core::sc_out<uint32_t> done{"done"};
  HostDma(sc_core::sc_module_name n, Snpu& m);

 private:
  void step() override;
  Snpu& m_;
  uint32_t run_ = 0;
};

}  // namespace spikenerf::sim::sc
