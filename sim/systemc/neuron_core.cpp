#include "sim/systemc/neuron_core.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

namespace spikenerf::sim::sc {

using isa::LayerKind;
using isa::SrcKind;

NeuronCore::NeuronCore(sc_core::sc_module_name n, uint32_t index, Snpu& m, SpikeFifo& fifo, SpikeLink& link)
    : ClockedModule(n, m.cfg.skip_idle), c_(index), m_(m), fifo_(fifo), link_(link) {
  SC_HAS_PROCESS(NeuronCore);
  SC_METHOD(clocked);
  sensitive << clk.pos();
  dont_initialize();
}

// docs/isa.md, LAYER, restricted to neurons [lo, lo+m): psum is the exact sum of the spiking
// weight rows (event-driven), then one saturation per neuron. Same arithmetic as golden.
uint64_t NeuronCore::accumulate(size_t p, uint32_t k, std::vector<uint8_t>* rows) {
  const isa::Network& net = *m_.cfg.net;
  const isa::LayerDesc& d = net.layers[layer_];
  const size_t n = d.n_out, lo = slice_.lo, m = slice_.m;
  const size_t n_in = net.consts.n_inputs;
  const MachineState& st = m_.st;
  const size_t ps = st.slot_sample(k, p);
  psum_.assign(m, 0);
  int32_t* psum = psum_.data();
  uint64_t n_spk = 0;
  uint32_t trow = 0;
  const int16_t* W = net.weights.data() + d.w_off;
  for (const auto& seg : d.src) {
    // A spike is +1 or −1 (inputs, signed layers) and adds or subtracts its weight row.
    const int8_t* sp = seg.kind == SrcKind::INPUT ? st.sin.data() + ps * n_in + seg.begin
                                                  : st.s[seg.layer].data() + ps * net.layers[seg.layer].n_out + seg.begin;
    for (uint32_t j = 0; j < seg.n; ++j) {
      if (sp[j] == 0) continue;
      ++n_spk;
      if (rows) (*rows)[trow + j] = 1;
      const int16_t* row = W + (size_t{seg.row} + j) * n + lo;
      if (sp[j] > 0)
        for (size_t o = 0; o < m; ++o) psum[o] += row[o];
      else
        for (size_t o = 0; o < m; ++o) psum[o] -= row[o];
    }
    trow += seg.n;
  }
  return n_spk;
}

void NeuronCore::update(size_t p, uint32_t k, uint32_t* fired, std::vector<std::vector<uint32_t>>* ids) {
  const isa::Network& net = *m_.cfg.net;
  const isa::LayerDesc& d = net.layers[layer_];
  const size_t n = d.n_out, lo = slice_.lo, m = slice_.m;
  MachineState& st = m_.st;
  Counters& c = m_.core_stats[c_];
  const int32_t* psum = psum_.data();
  const int32_t* B = net.biases.data() + d.b_off + lo;
  uint64_t sats = 0;
  if (d.kind == LayerKind::IF) {
    const int64_t vlo = num::vmem_min(static_cast<int>(net.consts.vmem_bits));
    const int64_t vhi = num::vmem_max(static_cast<int>(net.consts.vmem_bits));
    const int64_t thr = int64_t{1} << d.thr_exp;
    num::Vmem* v = st.v[layer_].data() + p * n + lo;
    const size_t sbase = st.slot_sample(k, p) * n;
    int8_t* s = st.s[layer_].data() + sbase + lo;
    uint16_t* cn = d.sgn ? st.cnt[layer_].data() + p * n + lo : nullptr;
    uint64_t total = 0;
    for (size_t o = 0; o < m; ++o) {
      bool sat = false;
      const int64_t z = num::sat(int64_t{v[o]} + B[o] + psum[o], vlo, vhi, sat);
      sats += sat;
      const int8_t f = static_cast<int8_t>(num::if_fire(z, thr, v[o], cn ? cn + o : nullptr));  // Eq. 7/8, signed −1
      s[o] = ids ? 0 : f;
      if (f && ids)
        (*ids)[o / m_.cfg.tm.lanes].push_back(static_cast<uint32_t>((tb_ ? sbase : 0) + lo + o) |
                                                (f < 0 ? SpikeLink::kNegative : 0u));
      fired[o / m_.cfg.tm.lanes] += f != 0;
      total += f != 0;
    }
    c.spikes += total;
    c.spikes_per_layer[layer_] += total;
  } else {
    num::Acc* a = st.acc[layer_].data() + p * n + lo;
    for (size_t o = 0; o < m; ++o) {  // Eq. 14: integrate only
      bool sat = false;
      a[o] = num::sat(a[o] + B[o] + psum[o], num::kAccMin, num::kAccMax, sat);
      sats += sat;
    }
  }
  c.saturations += sats;
}

void NeuronCore::compute(size_t p, uint32_t k) {
  const isa::Network& net = *m_.cfg.net;
  const size_t m = slice_.m;
  Counters& c = m_.core_stats[c_];
  if (c.ac_per_layer.size() < net.layers.size()) c.ac_per_layer.resize(net.layers.size(), 0);
  if (c.spikes_per_layer.size() < net.layers.size()) c.spikes_per_layer.resize(net.layers.size(), 0);
  const uint64_t n_spk = accumulate(p, k, nullptr);
  n_spk_ = n_spk;
  c.ac += n_spk * m;
  c.ac_per_layer[layer_] += n_spk * m;
  c.weight_reads += n_spk * m;
  c.bias_add += m;
  c.vmem_reads += m;
  c.vmem_writes += m;
  fired_.assign(slice_.chunks, 0);
  ids_.clear();
  const bool via_router = !m_.cfg.skip_idle;  // cycle-stepped: the spikes travel as ids
  std::vector<std::vector<uint32_t>> ids(via_router ? slice_.chunks : 0);
  update(p, k, fired_.data(), via_router ? &ids : nullptr);
  for (const auto& x : ids) ids_.insert(ids_.end(), x.begin(), x.end());
}

// docs/architecture.md, "Dataflows": batch i of a time_batched window. Each (step, sample)
// forms its exact psum as in the event order; the weight chunk of a row is read once for the
// batch's window, the membranes once per sample. With P parallel steps ("Parallel steps") the
// window's slots form groups of P: a row's adds for one (sample, group) land in one cycle (P
// adders, one per slot: independent psums). The updates run step-major, Pu samples of one step
// per cycle (Pu update units, `time_batch.update_units`: independent membranes), so each
// sample's steps apply in order, one per cycle.
void NeuronCore::compute_tb(size_t i) {
  const isa::Network& net = *m_.cfg.net;
  const isa::LayerDesc& d = net.layers[layer_];
  const size_t m = slice_.m;
  Counters& c = m_.core_stats[c_];
  if (c.ac_per_layer.size() < net.layers.size()) c.ac_per_layer.resize(net.layers.size(), 0);
  if (c.spikes_per_layer.size() < net.layers.size()) c.spikes_per_layer.resize(net.layers.size(), 0);
  const Item bt = items_[i];  // p = offset into batch_samples_, k = its count
  const uint32_t P = std::min(m_.cfg.tm.par, win_n_);
  const uint64_t S = bt.k, Q = S * win_n_, J = ceil_div(S, m_.cfg.tm.upd);  // J: update cycles per step
  const size_t fan_in = d.fan_in();
  rows_.assign(fan_in, 0);
  grp_.assign(fan_in * S, 0);  // per (sample, row): 1 + the last slot group with a spike on it
  const bool via_router = !m_.cfg.skip_idle;
  std::vector<std::vector<uint32_t>> ids(via_router ? slice_.chunks : 0);
  std::vector<std::vector<uint32_t>> fired(slice_.chunks, std::vector<uint32_t>(win_n_ * J, 0));
  std::vector<uint32_t> f(slice_.chunks);
  std::vector<uint8_t> hit(fan_in);
  uint64_t n_spk = 0, adds = 0;
  for (uint32_t k = 0; k < win_n_; ++k)
    for (uint64_t j = 0; j < S; ++j) {
      const size_t p = batch_samples_[bt.p + j];
      const uint32_t g1 = 1 + k / P;
      std::fill(hit.begin(), hit.end(), 0);
      n_spk += accumulate(p, k, &hit);
      std::fill(f.begin(), f.end(), 0u);
      update(p, k, f.data(), via_router ? &ids : nullptr);
      const uint64_t u = k * J + j / m_.cfg.tm.upd;
      for (uint32_t ch = 0; ch < slice_.chunks; ++ch) fired[ch][u] += f[ch];
      uint32_t* last = grp_.data() + j * fan_in;
      for (size_t r = 0; r < fan_in; ++r)
        if (hit[r]) {
          rows_[r] = 1;
          if (last[r] != g1) ++adds, last[r] = g1;
        }
    }
  uint64_t U = 0;
  for (uint8_t r : rows_) U += r;
  n_spk_ = n_spk;
  c.ac += n_spk * m;
  c.ac_per_layer[layer_] += n_spk * m;
  c.bias_add += Q * m;
  c.weight_reads += U * m;
  c.vmem_reads += S * m;
  c.vmem_writes += S * m;
  c.reuse["bias_reads"] += m;
  c.reuse["weight_reg_writes"] += U * m;
  c.reuse["weight_reg_reads"] += n_spk * m;
  c.reuse["psum_reads"] += (n_spk + Q) * m;
  c.reuse["psum_writes"] += (n_spk + Q) * m;
  c.reuse["vmem_reg_reads"] += 2 * Q * m;
  c.reuse["vmem_reg_writes"] += Q * m;
  pushes_.clear();
  fired_.assign(slice_.chunks, 0);
  for (uint32_t ch = 0; ch < slice_.chunks; ++ch) {
    tb_chunk_pushes(S, U, adds, fired[ch], m_.cfg.tm, pushes_);
    for (uint32_t x : fired[ch]) fired_[ch] += x;
  }
  ids_.clear();
  for (const auto& x : ids) ids_.insert(ids_.end(), x.begin(), x.end());
  tb_weight_fetch_ = slice_.chunks * U * (m_.cfg.tm.wf - 1);
}

const sc_core::sc_event_or_list& NeuronCore::fin_any() {
  if (fin_events_cores_ != m_.cfg.tm.cores) {
    fin_events_ = sc_core::sc_event_or_list();
    for (uint32_t c = 0; c < m_.cfg.tm.cores; ++c) fin_events_ |= fin_in[c].value_changed_event();
    fin_events_cores_ = m_.cfg.tm.cores;
  }
  return fin_events_;
}

bool NeuronCore::barrier_open() const {
  for (uint32_t c = 0; c < m_.cfg.tm.cores; ++c)
    if (fin_in[c].read() != fin_value_) return false;
  return true;
}

// The edge that starts the step's first cycle.
void NeuronCore::begin_step() {
  fin_value_ = (uint64_t{seq_} << 32) | i_;
  pushes_.clear();
  if (slice_.m > 0 && tb_) compute_tb(i_);
  else if (slice_.m > 0) compute(items_[i_].p, items_[i_].k);
  else n_spk_ = 0, fired_.clear();
  if (tb_) {
    closed_ = fifo_steps(pushes_, m_.cfg.tm.fifo_depth, m_.cfg.tm.hop(c_));
    closed_.weight_fetch = slice_.m > 0 ? tb_weight_fetch_ : 0;
  } else {
    closed_ = core_step(n_spk_, fired_, m_.cfg.tm, m_.cfg.tm.hop(c_));
  }
  m_.units.core[c_] += closed_.T;
  if (skip()) {
    // Every core computed its step in this same delta; half a cycle later all T_c are known
    // and the barrier's opening edge, max_c T_c cycles after this one, follows.
    m_.core_steps[c_].push_back({closed_});
    ++m_.progress;
    state_ = State::SK_MAX;
    sleep_ns(0.5);
    return;
  }
  if (closed_.T <= 1) {  // a core without neurons: finished before the step began
    finish_step();
    return;
  }
  state_ = State::STEP;
  fifo_.reset(m_.cfg.tm.fifo_depth);
  {
    // Event: ids are neurons of this (step, sample)'s vector; time_batched: of the layer's
    // window slots (docs/architecture.md, "Dataflows").
    const isa::LayerDesc& d = m_.cfg.net->layers[layer_];
    int8_t* dst = d.kind == LayerKind::IF ? m_.st.s[layer_].data() : nullptr;
    if (dst && !tb_) dst += m_.st.slot_sample(items_[i_].k, items_[i_].p) * d.n_out;
    link_.reset(dst);
  }
  phase_ = Phase::FIRST;
  k_ = 0, cycles_ = 0, id_off_ = 0;
  pending_write_ = wb_read_ = false;
  ticked_ = CoreStep{};
  push_i_ = 0;
  item_left_ = tb_ ? pushes_[0].cycles : 0;
  if (tb_ ? tick_pushes() : tick_cycle()) finish_step();
}

void NeuronCore::finish_step() {
  if (!m_.cfg.skip_idle && slice_.m > 0) {
    ticked_.T = cycles_;
    ticked_.fired = closed_.fired;
    // The cycle-stepped FIFO must reproduce the recurrence of docs/architecture.md exactly.
    // (time_batched: the FIFO and router are stepped, the compute phases counted down, so
    // their weight_fetch comes from the closed form.)
    if (tb_) ticked_.weight_fetch = closed_.weight_fetch;
    if (ticked_.T != closed_.T || ticked_.fifo_full != closed_.fifo_full ||
        ticked_.weight_fetch != closed_.weight_fetch || ticked_.bank_conflict != closed_.bank_conflict ||
        ticked_.spike_drain != closed_.spike_drain) {
      if (m_.error.empty())
        m_.error = fmt::format("systemc: core {} step took {} cycles stepped vs {} by the formula", c_,
                               ticked_.T, closed_.T);
    }
  }
  m_.core_steps[c_].push_back({closed_});
  ++m_.progress;
  fin.write(fin_value_);
  state_ = State::BARRIER;
}

// One beat of the weight macro: one width_bits word from every bank of the current spike's
// row (docs/architecture.md, "Weight macro"); the row is complete when its bits are all read.
void NeuronCore::beat() {
  const Timing& tm = m_.cfg.tm;
  bits_ += tm.w_beat_bits;
  if (bits_ >= tm.w_row_bits) {  // the add lands next cycle, under the next row's first beat
    bits_ = 0;
    --spk_left_;
  }
}

bool NeuronCore::spikes_gone() const { return fifo_.occupancy() == 0 && !link_.persists(); }

// One cycle of the cycle-stepped core, classified per docs/architecture.md.
bool NeuronCore::tick_cycle() {
  const Timing& tm = m_.cfg.tm;
  ++cycles_;
  if (pending_write_) {
    if (!fifo_.try_write(ids_.data() + id_off_, fired_[k_])) {
      ++ticked_.fifo_full;  // not ready: retry next cycle while the router drains
      return false;
    }
    pending_write_ = false;
    id_off_ += fired_[k_];
    ++k_;
    phase_ = k_ == slice_.chunks ? Phase::TAIL : Phase::FIRST;
  }
  switch (phase_) {
    case Phase::FIRST:  // bias read; the first spike's first beat
      bits_ = 0;
      spk_left_ = n_spk_;
      if (spk_left_ > 0) beat();
      phase_ = n_spk_ > 0 ? Phase::FETCH : Phase::WB;
      return false;
    case Phase::FETCH:
      if (bits_ > 0) {  // the row needs more beats: the lanes wait
        ++ticked_.weight_fetch;
        beat();
      } else if (spk_left_ > 0) {
        beat();  // the next spike's row, under the previous one's add
      } else {
        phase_ = Phase::WB;  // this cycle: the last add
      }
      return false;
    case Phase::WB:
      if (tm.vmem_ports < 2 && !wb_read_) {  // one port: the read takes it this cycle
        wb_read_ = true;
        ++ticked_.bank_conflict;
        return false;
      }
      wb_read_ = false;  // the write-back: the chunk's spikes go to the FIFO on the next edge
      if (fired_[k_] > 0) {
        pending_write_ = true;
        return false;
      }
      ++k_;
      if (k_ < slice_.chunks) {
        phase_ = Phase::FIRST;
        return false;
      }
      phase_ = Phase::TAIL;
      return spikes_gone();
    case Phase::TAIL:  // the router drains the FIFO and the links
      ++ticked_.spike_drain;
      return spikes_gone();
  }
  return false;
}

// One cycle of a cycle-stepped time_batched step: the pushes' work counted down, each push a
// write into the FIFO (refused while it does not fit), then the drain through the router.
bool NeuronCore::tick_pushes() {
  ++cycles_;
  if (pending_write_) {
    if (!fifo_.try_write(ids_.data() + id_off_, pushes_[push_i_].fired)) {
      ++ticked_.fifo_full;
      return false;
    }
    pending_write_ = false;
    id_off_ += pushes_[push_i_].fired;
    if (++push_i_ < pushes_.size()) item_left_ = pushes_[push_i_].cycles;
  }
  if (push_i_ >= pushes_.size()) {  // the router drains the FIFO and the links
    ++ticked_.spike_drain;
    return spikes_gone();
  }
  if (--item_left_ > 0) return false;
  if (pushes_[push_i_].fired > 0) {  // the spikes go to the FIFO on the next edge
    pending_write_ = true;
    return false;
  }
  if (++push_i_ < pushes_.size()) {
    item_left_ = pushes_[push_i_].cycles;
    return false;
  }
  return spikes_gone();
}

void NeuronCore::step() {
  const bool skip = m_.cfg.skip_idle;
  if (disabled_) {  // woken by a new run, before its first command: earlier ones are not ours
    disabled_ = false;
    seq_ = go.read();
    state_ = State::IDLE;
  }
  if (c_ >= m_.cfg.tm.cores) {  // not present in this architecture
    disabled_ = true;
    wait_event(run_seq.value_changed_event());
    return;
  }
  switch (state_) {
    case State::IDLE: {
      if (go.read() == seq_) {
        if (skip) sleep_on(go.value_changed_event());
        return;
      }
      seq_ = go.read();
      layer_ = cmd_a.read();
      tb_ = cmd_b.read() == static_cast<uint32_t>(isa::LoopOrder::TIME_BATCHED);
      win_n_ = std::max<uint32_t>(cmd_n.read(), 1);
      slice_ = core_slice(m_.cfg.net->layers[layer_].n_out, c_, m_.cfg.tm);
      items_.clear();
      batch_samples_.clear();
      const auto& act = m_.st.active;
      if (!tb_) {
        for (uint32_t k = 0; k < win_n_; ++k)
          for (size_t p = 0; p < act.size(); ++p)
            if (act[p]) items_.push_back({static_cast<uint32_t>(p), k});
      } else {  // the non-empty batches: active samples among [jB, (j+1)B)
        const size_t B = std::max<uint32_t>(cmd_batch.read(), 1);
        for (size_t b0 = 0; b0 < act.size(); b0 += B) {
          const uint32_t off = static_cast<uint32_t>(batch_samples_.size());
          for (size_t p = b0; p < std::min(act.size(), b0 + B); ++p)
            if (act[p]) batch_samples_.push_back(static_cast<uint32_t>(p));
          if (batch_samples_.size() > off) items_.push_back({off, static_cast<uint32_t>(batch_samples_.size() - off)});
        }
      }
      n_steps_ = items_.size();
      i_ = 0;
      begin_step();
      if (state_ == State::BARRIER && skip) sleep_on(fin_any());
      return;
    }
    case State::STEP:
      if (tb_ ? tick_pushes() : tick_cycle()) finish_step();
      return;
    case State::SK_MAX: {
      uint64_t T = 0;
      for (uint32_t c = 0; c < m_.cfg.tm.cores; ++c) T = std::max(T, m_.core_steps[c][i_].step.T);
      if (i_ + 1 < n_steps_) {
        state_ = State::SK_NEXT;
        sleep_ns(static_cast<double>(T) - 0.5);
      } else {  // the last step: announce it on the edge that starts its last cycle
        state_ = State::SK_FIN;
        sleep_ns(static_cast<double>(T) - 1.5);
      }
      return;
    }
    case State::SK_NEXT:
      ++i_;
      begin_step();
      return;
    case State::SK_FIN:
      fin.write(fin_value_);
      state_ = State::IDLE;
      sleep_on(go.value_changed_event());
      return;
    case State::BARRIER:
      if (!barrier_open()) {
        if (skip) sleep_on(fin_any());
        return;
      }
      if (++i_ >= n_steps_) {
        state_ = State::IDLE;
        if (skip) sleep_on(go.value_changed_event());
        return;
      }
      begin_step();
      if (state_ == State::BARRIER && skip) sleep_on(fin_any());
      return;
  }
}

}  // namespace spikenerf::sim::sc
