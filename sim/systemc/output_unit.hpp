#pragma once
// Output unit: after HALT it reads the OUT accumulators named by META `outputs` and t_act of
// every sample (docs/isa.md, Outputs) for the host compositor, then ends the run (sc_pause).
#include "sim/systemc/clocked_module.hpp"
#include "sim/systemc/machine.hpp"

namespace spikenerf::sim::sc {

class OutputUnit : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> halt{"halt"};
  OutputUnit(sc_core::sc_module_name n, Snpu& m);

 private:
  void step() override;
  Snpu& m_;
  uint32_t run_ = 0;
};

}  // namespace spikenerf::sim::sc
