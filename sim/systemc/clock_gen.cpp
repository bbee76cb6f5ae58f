#include "sim/systemc/clock_gen.hpp"

namespace spikenerf::sim::sc {

ClockGen::ClockGen(sc_core::sc_module_name n, const bool& skip) : sc_core::sc_module(n), skip_(skip) {
  SC_HAS_PROCESS(ClockGen);
  SC_METHOD(toggle);
}

void ClockGen::toggle() {
  if (skip_ && !level_ && run_seq.read() == edge_run_) {
    next_trigger(run_seq.value_changed_event());  // this run had its edge: stopped until the next
    return;
  }
  level_ = !level_;
  clk.write(level_);
  if (level_) edge_run_ = run_seq.read();
  next_trigger(sc_core::sc_time(0.5, sc_core::SC_NS));
}

}  // namespace spikenerf::sim::sc
