#pragma once
// The SNPU clock, 1 ns per cycle. Cycle-stepped runs toggle it every half cycle. Idle-skipping
// runs stop it (SystemC 2.3's sc_clock cannot be stopped, and its two events per cycle would
// be the floor of the model's cost): it gives one edge at the start of the run, which wakes
// any module still waiting on the clock from a cycle-stepped run, then sleeps until the next.
#include <systemc>

#include <cstdint>

namespace spikenerf::sim::sc {

class ClockGen : public sc_core::sc_module {
 public:
  sc_core::sc_in<uint32_t> run_seq{"run_seq"};
  sc_core::sc_out<bool> clk{"clk"};
  ClockGen(sc_core::sc_module_name n, const bool& skip);

 private:
  void toggle();
  const bool& skip_;
  bool level_ = false;
  uint32_t edge_run_ = 0;  // the last run that saw a rising edge
};

}  // namespace spikenerf::sim::sc
