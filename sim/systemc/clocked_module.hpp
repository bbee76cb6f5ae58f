#pragma once
// Base of every SNPU module: one SC_METHOD on clk.pos() (static sensitivity, so a module that
// does not ask otherwise runs every cycle) plus the idle-skipping helpers. A module that knows
// it has nothing to do for k cycles sleeps until that edge instead of ticking through them.
#include <systemc>

#include <cstdint>

namespace spikenerf::sim::sc {

class ClockedModule : public sc_core::sc_module {
 public:
  sc_core::sc_in<bool> clk{"clk"};

 protected:
  explicit ClockedModule(sc_core::sc_module_name n) : sc_core::sc_module(n) {}

  // Returns true when this activation was only the wake-up before an edge (see below); the
  // caller returns at once and runs again on the edge, in the same delta as every module.
  bool rearming() {
    if (!rearm_) return false;
    rearm_ = false;
    next_trigger(clk.posedge_event());
    return true;
  }
  // Next activation at the posedge `k` cycles after the current one (k ≥ 1). A timed wake-up
  // half a cycle early, then the edge: waking exactly on the edge time would race the clock.
  void sleep_cycles(uint64_t k) {
    if (k <= 1) {
      next_trigger(clk.posedge_event());
      return;
    }
    rearm_ = true;
    next_trigger(sc_core::sc_time(static_cast<double>(k) - 0.5, sc_core::SC_NS));
  }
  // Sleep until `e`, then act on the next posedge.
  template <typename E>
  void sleep_on(const E& e) {
    rearm_ = true;
    next_trigger(e);
  }
  uint64_t cycle_now() const {
    return static_cast<uint64_t>(sc_core::sc_time_stamp().to_seconds() * 1e9 + 0.5);
  }

 private:
  bool rearm_ = false;
};

}  // namespace spikenerf::sim::sc
