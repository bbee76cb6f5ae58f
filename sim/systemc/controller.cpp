#include "sim/systemc/controller.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace spikenerf::sim::sc {

using isa::Op;

// A validated program terminates unless SETT sits inside a loop body (golden has the same
// bound); this turns that into an error instead of a hang.
constexpr uint64_t kMaxExecuted = uint64_t{1} << 28;

Controller::Controller(sc_core::sc_module_name n, Snpu& m) : ClockedModule(n, m.cfg.skip_idle), m_(m) {
  SC_HAS_PROCESS(Controller);
  SC_METHOD(clocked);
  sensitive << clk.pos();
  dont_initialize();
}

void Controller::fail_run(const std::string& what) {
  if (m_.error.empty()) m_.error = what;
  m_.halted = true;
  sc_core::sc_pause();
  state_ = State::HALTED;
}

uint64_t Controller::count_active() const {
  uint64_t n = 0;
  for (uint8_t a : m_.st.active) n += a;
  return n;
}

uint64_t Controller::count_batches() const {
  uint64_t n = 0;
  const auto& a = m_.st.active;
  for (size_t b0 = 0; b0 < a.size(); b0 += batch_)
    for (size_t p = b0; p < std::min(a.size(), b0 + batch_); ++p)
      if (a[p]) {
        ++n;
        break;
      }
  return n;
}

bool Controller::layer_done() const {
  for (uint32_t c = 0; c < m_.cfg.tm.cores; ++c)
    if (core_fin[c].read() != fin_expected_) return false;
  return true;
}

// Stalls and router busy of the layer, per docs/architecture.md: per sample step, the critical
// core is the lowest-numbered core with T_c = max T_c.
void Controller::finish_layer() {
  const uint32_t C = m_.cfg.tm.cores;
  uint64_t total = 0;
  for (uint64_t i = 0; i < layer_steps_; ++i) {
    uint64_t T = 0, F = 0;
    uint32_t crit = 0;
    for (uint32_t c = 0; c < C; ++c) {
      const CoreStep& s = m_.core_steps[c][i].step;
      if (s.T > T) T = s.T, crit = c;
      F = std::max(F, s.fired);
    }
    const CoreStep& s = m_.core_steps[crit][i].step;
    UnitStats& u = m_.units;
    u.weight_fetch += s.weight_fetch;
    u.bank_conflict += s.bank_conflict;
    u.fifo_full += s.fifo_full;
    u.spike_drain += s.spike_drain;
    u.router += F;
    total += T;
  }
  // The barrier must have cost exactly Σ max_c T_c cycles after the issue cycle.
  const uint64_t elapsed = cycle_now() - layer_issue_cycle_ - 1;
  if (elapsed != total)
    fail_run(fmt::format("systemc: LAYER {} took {} cycles, the cycle model says {}", layer_, elapsed, total));
}

void Controller::step() {
  const bool skip = m_.cfg.skip_idle;
  switch (state_) {
    case State::IDLE:
    case State::HALTED:
      if (run_seq.read() == run_) {
        if (skip) sleep_on(run_seq.value_changed_event());
        return;
      }
      run_ = run_seq.read();
      state_ = State::WAIT_DMA;
      [[fallthrough]];
    case State::WAIT_DMA:
      if (dma_done.read() != run_) {
        if (skip) sleep_on(dma_done.value_changed_event());
        return;
      }
      state_ = State::RUN;
      pc_ = 0, t_ = 1, t_end_ = 0, executed_ = 0;
      start_cycle_ = cycle_now();
      break;
    case State::RUN: break;
    case State::WAIT_ENC:
      if (enc_done.read() != seq_) {
        if (skip) sleep_on(enc_done.value_changed_event());
        return;
      }
      break;
    case State::WAIT_ETS:
      if (ets_done.read() != seq_) {
        if (skip) sleep_on(ets_done.value_changed_event());
        return;
      }
      break;
    case State::WAIT_LAYER:
      if (!layer_done()) {
        if (skip) {
          if (fin_events_cores_ != m_.cfg.tm.cores) {
            fin_events_ = sc_core::sc_event_or_list();
            for (uint32_t c = 0; c < m_.cfg.tm.cores; ++c) fin_events_ |= core_fin[c].value_changed_event();
            fin_events_cores_ = m_.cfg.tm.cores;
          }
          sleep_on(fin_events_);
        }
        return;
      }
      finish_layer();
      if (state_ == State::HALTED) return;
      break;
  }
  state_ = State::RUN;
  issue();
}

void Controller::issue() {
  const auto& code = m_.cfg.net->code;
  if (pc_ >= code.size() || ++executed_ > kMaxExecuted) {
    fail_run(fmt::format("systemc: program runs past its end or more than {} instructions", kMaxExecuted));
    return;
  }
  const isa::Instr in = code[pc_];
  pc_o.write(pc_);
  m_.units.controller += 1;
  ++m_.progress;
  m_.where_pc = pc_;
  m_.where_t = t_;
  switch (in.op) {
    case Op::NOP: ++pc_; break;
    case Op::CLR:
      m_.st.clear(*m_.cfg.net, m_.st.in.n_samples(), m_.st.slots);
      t_ = 1, t_end_ = 0;
      win_ = 1, in_win_ = false;
      ++pc_;
      break;
    case Op::SETT:
      t_ = in.a, t_end_ = in.b;
      win_ = 1, in_win_ = false;
      ++pc_;
      break;
    case Op::WIN:
      win_ = std::min(in.a, t_ <= t_end_ ? t_end_ - t_ + 1 : 1u);
      batch_ = in.b;
      in_win_ = true;
      ++pc_;
      break;
    case Op::LOOP:
      t_ = (t_ + win_) & 0xFFFF;  // t is u16
      win_ = 1, in_win_ = false;
      pc_ = t_ <= t_end_ ? in.a : pc_ + 1;
      break;
    case Op::ENC:
      ++pc_;
      if (count_active() == 0) break;
      cmd_t.write(t_);
      cmd_n.write(win_);
      enc_go.write(++seq_);
      state_ = State::WAIT_ENC;
      break;
    case Op::LAYER: {
      ++pc_;
      // The cores' steps: one per (step, active sample), or per non-empty sample batch of a
      // time_batched window.
      const bool tb = in_win_ && in.b == static_cast<uint32_t>(isa::LoopOrder::TIME_BATCHED);
      layer_steps_ = tb ? count_batches() : count_active() * win_;
      if (layer_steps_ == 0) break;
      layer_ = in.a;
      for (uint32_t c = 0; c < m_.cfg.tm.cores; ++c) m_.core_steps[c].clear();
      cmd_a.write(in.a);
      cmd_b.write(tb ? 1u : 0u);
      cmd_n.write(win_);
      cmd_batch.write(batch_);
      layer_go.write(++seq_);
      fin_expected_ = (uint64_t{seq_} << 32) | (layer_steps_ - 1);
      layer_issue_cycle_ = cycle_now();
      state_ = State::WAIT_LAYER;
      break;
    }
    case Op::ETS:
      ++pc_;
      cmd_a.write(in.a);
      cmd_b.write(in.b);
      ets_go.write(++seq_);
      state_ = State::WAIT_ETS;
      break;
    case Op::HALT:
      m_.cycles = cycle_now() - start_cycle_ + 1;
      halt.write(run_);
      state_ = State::HALTED;
      break;
  }
}

}  // namespace spikenerf::sim::sc
