#pragma once
// Base of every SNPU module: one SC_METHOD (`clocked`) on clk.pos(). Cycle-stepped, a module
// runs on every rising edge (static sensitivity). With idle skipping the clock is stopped
// (ClockGen) and a module always says when it must run next: k cycles later (`sleep_cycles`),
// or after an event (`sleep_on`) and then on the following cycle. "Cycle n" is then time n ns,
// evaluated in its first delta cycle, so every module reads what was written in earlier
// cycles, exactly as on a clock edge.
#include <systemc>

#include <cstdint>

namespace spikenerf::sim::sc {

class ClockedModule : public sc_core::sc_module {
 public:
  sc_core::sc_in<bool> clk{"clk"};

 protected:
  ClockedModule(sc_core::sc_module_name n, const bool& skip) : sc_core::sc_module(n), skip_(skip) {}
  virtual void step() = 0;

  // The SC_METHOD body: derived constructors register it with SC_METHOD(clocked).
  void clocked() {
    armed_ = false;
    if (rearm_) {  // woken by an event: act on the next cycle, like the next clock edge
      rearm_ = false;
      armed_ = true;
      if (skip_) next_trigger(sc_core::sc_time(1, sc_core::SC_NS));
      else next_trigger(clk.posedge_event());
      return;
    }
    step();
    if (skip_ && !armed_) sleep_cycles(1);
  }
  void sleep_cycles(uint64_t k) {
    armed_ = true;
    if (skip_) next_trigger(sc_core::sc_time(static_cast<double>(k), sc_core::SC_NS));
    else if (k > 1) next_trigger(sc_core::sc_time(static_cast<double>(k) - 0.5, sc_core::SC_NS)), rearm_ = true;
    else next_trigger(clk.posedge_event());
  }
  template <typename E>
  void sleep_on(const E& e) {
    armed_ = true;
    rearm_ = true;
    next_trigger(e);
  }
  // Wait for `e` and run at once (not on a cycle): for state resets only.
  template <typename E>
  void wait_event(const E& e) {
    armed_ = true;
    next_trigger(e);
  }
  // Wake `dt` ns from now (a fraction of a cycle): idle-skipping mode only.
  void sleep_ns(double dt) {
    armed_ = true;
    next_trigger(sc_core::sc_time(dt, sc_core::SC_NS));
  }
  bool skip() const { return skip_; }
  uint64_t cycle_now() const {
    return static_cast<uint64_t>(sc_core::sc_time_stamp().to_seconds() * 1e9 + 1e-3);
  }

 private:
  const bool& skip_;
  bool rearm_ = false, armed_ = false;
};

}  // namespace spikenerf::sim::sc
