#pragma once
// ETS early-exit unit (docs/isa.md, ETS; paper Eq. 21 in its hardware form): per ray in depth
// order it accumulates the log-transmittance L = Σ σq·δq, compares with tau and clears the
// continue mask. ceil(R / lanes) · S cycles; every core waits (stall `ets_wait`).
#include "sim/systemc/clocked_module.hpp"
#include "sim/systemc/machine.hpp"

namespace spikenerf::sim::sc {

class EtsUnit : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> go{"go"}, cmd_a{"cmd_a"}, cmd_b{"cmd_b"};
  sc_core::sc_out<uint32_t> done{"done"};
  EtsUnit(sc_core::sc_module_name n, Snpu& m);

 private:
  void step() override;
  void decide(uint32_t layer, uint32_t neuron);
  Snpu& m_;
  uint32_t seq_ = 0;
  uint64_t left_ = 0;
  bool busy_ = false;
};

}  // namespace spikenerf::sim::sc
