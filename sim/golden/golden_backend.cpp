#include "sim/golden/golden_backend.hpp"

#include "compiler/isa/numerics.hpp"
#include "compiler/isa/program_io.hpp"
#include "sim/common/decode_output.hpp"
#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

namespace spikenerf::sim {

using isa::LayerKind;
using isa::Op;
using isa::SrcKind;

namespace {
// A validated program terminates (LOOP always advances t and t_end ≤ 8191), unless SETT sits
// inside a loop body; this bound turns that into an error instead of a hang.
constexpr uint64_t kMaxTraceOps = uint64_t{1} << 26;
}  // namespace

GoldenCore::GoldenCore(const isa::Network& net, int threads)
    : net_(net), threads_(std::max(1, threads)), n_in_(net.consts.n_inputs) {
  for (const auto& d : net_.layers) {
    row_base_.push_back(rows_);
    rows_ += d.fan_in();
  }
}

// Control flow depends only on t, t_end and pc, never on sample data, so it is resolved once
// per region (up to the next ETS or HALT) and every sample replays the resulting op list.
void GoldenCore::trace_region(uint32_t& pc, uint32_t& t, uint32_t& t_end, std::vector<TraceOp>& out) const {
  out.clear();
  uint64_t steps = 0;
  const auto& code = net_.code;
  // WIN (docs/isa.md, "Windows"): its body's ENC and LAYER cover steps t..t+win-1. Golden runs
  // them step-major, which the windowed order equals (sources are earlier layers, one
  // saturation per neuron step, exact psums: docs/numerics.md), so a window is recorded once
  // and expanded at its LOOP.
  bool in_win = false;
  uint32_t win = 1, batch = 1, window = 0;
  size_t win_start = 0;
  while (pc < code.size()) {
    if (++steps > kMaxTraceOps) fail("golden: program executes more than {} instructions without HALT", kMaxTraceOps);
    const isa::Instr& in = code[pc];
    switch (in.op) {
      case Op::NOP: ++pc; break;
      case Op::HALT:
      case Op::ETS: return;
      case Op::CLR:
        out.push_back({Op::CLR, 0, 0});
        t = 1;
        t_end = 0;
        ++pc;
        break;
      case Op::SETT:
        t = in.a;
        t_end = in.b;
        ++pc;
        break;
      case Op::WIN:
        in_win = true;
        win = std::min(in.a, t <= t_end ? t_end - t + 1 : 1u);
        batch = in.b;
        win_start = out.size();
        ++pc;
        break;
      case Op::ENC:
        out.push_back({Op::ENC, 0, t});
        ++pc;
        break;
      case Op::LAYER:
        out.push_back({Op::LAYER, in.a, t, static_cast<isa::LoopOrder>(in.b)});
        ++pc;
        break;
      case Op::LOOP:
        if (in_win) {
          const std::vector<TraceOp> body(out.begin() + static_cast<std::ptrdiff_t>(win_start), out.end());
          out.resize(win_start);
          for (uint32_t k = 0; k < win; ++k)
            for (TraceOp op : body) {
              op.t += k;
              op.window = window;
              op.first = k == 0;
              op.batch = batch;
              out.push_back(op);
            }
          ++window;
          in_win = false;
        }
        t = (t + win) & 0xFFFF;  // t is u16
        win = 1;
        pc = t <= t_end ? in.a : pc + 1;
        break;
    }
  }
}

void GoldenCore::clear_sample(int p) {
  const size_t ps = static_cast<size_t>(p);
  for (size_t l = 0; l < net_.layers.size(); ++l) {
    const size_t n = net_.layers[l].n_out;
    if (!st_.v[l].empty()) std::fill_n(st_.v[l].begin() + ps * n, n, 0);
    if (!st_.s[l].empty()) std::fill_n(st_.s[l].begin() + ps * n, n, 0);
    if (!st_.cnt[l].empty()) std::fill_n(st_.cnt[l].begin() + ps * n, n, 0);
    if (!st_.acc[l].empty()) std::fill_n(st_.acc[l].begin() + ps * n, n, 0);
  }
  std::fill_n(st_.enc.begin() + ps * n_in_, n_in_, 0u);
  std::fill_n(st_.sin.begin() + ps * n_in_, n_in_, int8_t{0});
  st_.active[ps] = 1;
  st_.t_act[ps] = 0;
}

void GoldenCore::encode(int p, uint32_t t, const FixedBatch& b, Counters& c) {
  const size_t ps = static_cast<size_t>(p);
  const num::Rate* q = b.in.data() + ps * n_in_;
  int8_t* sp = st_.sin.data() + ps * n_in_;
  uint64_t fired = 0;
  if (net_.consts.coding == isa::Coding::POISSON) {
    const uint32_t seed = net_.consts.seed, sid = b.sample_id[ps];
    for (size_t i = 0; i < n_in_; ++i) {
      sp[i] = static_cast<int8_t>(num::poisson_spike(seed, sid, static_cast<uint32_t>(i), t, q[i]));
      fired += sp[i] != 0;
    }
    c.rng_calls += n_in_;
  } else {
    uint32_t* e = st_.enc.data() + ps * n_in_;
    for (size_t i = 0; i < n_in_; ++i) {
      sp[i] = static_cast<int8_t>(num::deterministic_spike(e[i], q[i]));
      fired += sp[i] != 0;
    }
  }
  c.input_spikes += fired;
  c.sample_steps += 1;
  st_.t_act[ps] = static_cast<uint16_t>(t);
}

// docs/isa.md, LAYER: psum is the exact sum of the spiking rows (event-driven, one vector add
// per spike), then one saturation per neuron.
void GoldenCore::layer_step(int p, const TraceOp& op, std::vector<int32_t>& psum_buf, Counters& c, Reuse& ru) {
  const uint32_t l = op.arg, t = op.t;
  const isa::LayerDesc& d = net_.layers[l];
  const bool tb = op.order == isa::LoopOrder::TIME_BATCHED;
  uint64_t* seen = tb ? ru.seen.data() + (size_t{op.window} * rows_ + row_base_[l]) / 64 : nullptr;
  const uint32_t seen_off = tb ? static_cast<uint32_t>((size_t{op.window} * rows_ + row_base_[l]) % 64) : 0;
  uint64_t new_rows = 0;
  // A time_batched layer loads a row's weight chunk once per (row, window, batch).
  auto first_use = [&](uint32_t r) {
    const uint32_t x = seen_off + r;
    const uint64_t m = uint64_t{1} << (x % 64);
    if (seen[x / 64] & m) return;
    seen[x / 64] |= m;
    ++new_rows;
  };
  const size_t n = d.n_out, ps = static_cast<size_t>(p);
  int32_t* __restrict psum = psum_buf.data();
  std::memset(psum, 0, n * sizeof(int32_t));
  uint64_t n_spk = 0;
  const int16_t* W = net_.weights.data() + d.w_off;
  uint32_t trow = 0;  // the trace's row: source segments concatenated
  if (trace_) trace_->ran(p, l, t);
  for (const auto& seg : d.src) {
    // A spike is +1 or −1 (inputs, signed layers) and adds or subtracts its weight row.
    const int8_t* sp = seg.kind == SrcKind::INPUT
                           ? st_.sin.data() + ps * n_in_ + seg.begin
                           : st_.s[seg.layer].data() + ps * net_.layers[seg.layer].n_out + seg.begin;
    for (uint32_t j = 0; j < seg.n; ++j) {
      if (sp[j] == 0) continue;
      const int16_t* __restrict row = W + (size_t{seg.row} + j) * n;
      ++n_spk;
      if (trace_) trace_->spike(p, l, trow + j, t);
      if (tb) first_use(trow + j);
      if (sp[j] > 0)
        for (size_t o = 0; o < n; ++o) psum[o] += row[o];
      else
        for (size_t o = 0; o < n; ++o) psum[o] -= row[o];
    }
    trow += seg.n;
  }
  c.ac += n_spk * n;
  c.ac_per_layer[l] += n_spk * n;
  c.bias_add += n;
  if (!tb) {
    c.weight_reads += n_spk * n;
    c.vmem_reads += n;
    c.vmem_writes += n;
  } else {  // docs/architecture.md, "Dataflows": what the lane registers save
    c.weight_reads += new_rows * n;
    ru.wreg_writes += new_rows * n;
    ru.wreg_reads += n_spk * n;
    ru.psum += n_spk * n + n;  // each add, and the neuron update's read (and clear)
    ru.vreg_reads += 2 * n;    // the membrane and the bias register
    ru.vreg_writes += n;
    if (op.first) {  // the vmem SRAM once per (neuron, sample, window)
      c.vmem_reads += n;
      c.vmem_writes += n;
    }
    uint64_t& ran = ru.ran[(size_t{op.window} * net_.layers.size() + l) / 64];
    const uint64_t m = uint64_t{1} << ((size_t{op.window} * net_.layers.size() + l) % 64);
    if (!(ran & m)) {  // the biases once per (window, batch)
      ran |= m;
      ru.bias_reads += n;
    }
  }
  const int32_t* B = net_.biases.data() + d.b_off;
  uint64_t sats = 0;
  if (d.kind == LayerKind::IF) {
    const int64_t lo = num::vmem_min(static_cast<int>(net_.consts.vmem_bits));
    const int64_t hi = num::vmem_max(static_cast<int>(net_.consts.vmem_bits));
    const int64_t thr = int64_t{1} << d.thr_exp;
    num::Vmem* v = st_.v[l].data() + ps * n;
    int8_t* s = st_.s[l].data() + ps * n;
    uint16_t* cn = d.sgn ? st_.cnt[l].data() + ps * n : nullptr;
    uint64_t fired = 0;
    for (size_t o = 0; o < n; ++o) {
      int64_t z = int64_t{v[o]} + B[o] + psum[o];
      if (z < lo) {
        z = lo;
        ++sats;
      } else if (z > hi) {
        z = hi;
        ++sats;
      }
      s[o] = static_cast<int8_t>(num::if_fire(z, thr, v[o], cn ? cn + o : nullptr));  // Eq. 7/8, signed −1
      fired += s[o] != 0;
    }
    c.spikes += fired;
    c.spikes_per_layer[l] += fired;
  } else {
    num::Acc* a = st_.acc[l].data() + ps * n;
    for (size_t o = 0; o < n; ++o) {  // Eq. 14: integrate only
      int64_t z = a[o] + B[o] + psum[o];
      if (z < num::kAccMin) {
        z = num::kAccMin;
        ++sats;
      } else if (z > num::kAccMax) {
        z = num::kAccMax;
        ++sats;
      }
      a[o] = z;
    }
  }
  c.saturations += sats;
}

void GoldenCore::run_samples(const std::vector<TraceOp>& tr, const FixedBatch& b, int begin, int end, Counters& c) {
  size_t max_n = 1;
  for (const auto& d : net_.layers) max_n = std::max<size_t>(max_n, d.n_out);
  std::vector<int32_t> psum(max_n);
  bool has_clr = false;
  uint32_t windows = 0, batch = 1;
  for (const auto& op : tr) {
    has_clr |= op.op == Op::CLR;
    if (op.order == isa::LoopOrder::TIME_BATCHED) windows = std::max(windows, op.window + 1), batch = op.batch;
  }
  Reuse ru;
  for (int p = begin; p < end; ++p) {
    if (!has_clr && !st_.active[static_cast<size_t>(p)]) continue;  // stopped samples cost nothing
    if (windows > 0 && p / static_cast<int64_t>(batch) != ru.batch) {  // batches: B consecutive packet samples
      ru.batch = p / static_cast<int64_t>(batch);
      ru.seen.assign((size_t{windows} * rows_ + 63) / 64 + 1, 0);
      ru.ran.assign((size_t{windows} * net_.layers.size() + 63) / 64 + 1, 0);
    }
    for (const auto& op : tr) {
      switch (op.op) {
        case Op::CLR: clear_sample(p); break;
        case Op::ENC:
          if (st_.active[static_cast<size_t>(p)]) encode(p, op.t, b, c);
          break;
        case Op::LAYER:
          if (st_.active[static_cast<size_t>(p)]) layer_step(p, op, psum, c, ru);
          break;
        default: break;
      }
    }
  }
  if (windows > 0) {
    c.reuse["bias_reads"] += ru.bias_reads;
    c.reuse["weight_reg_writes"] += ru.wreg_writes;
    c.reuse["weight_reg_reads"] += ru.wreg_reads;
    c.reuse["psum_reads"] += ru.psum;
    c.reuse["psum_writes"] += ru.psum;
    c.reuse["vmem_reg_reads"] += ru.vreg_reads;
    c.reuse["vmem_reg_writes"] += ru.vreg_writes;
  }
}

// docs/isa.md, ETS: per ray in depth order, log-space transmittance against tau (Eq. 21).
void GoldenCore::ets(uint32_t l, uint32_t n, const FixedBatch& b, Counters& c) {
  const size_t w = net_.layers[l].n_out;
  const int S = b.samples_per_ray;
  for (int r = 0; r < b.n_rays; ++r) {
    num::LogTransmittance L = 0;
    for (int k = 0; k < S; ++k) {
      const size_t p = static_cast<size_t>(r) * static_cast<size_t>(S) + static_cast<size_t>(k);
      if (!st_.active[p]) continue;
      const int64_t sq = std::max<int64_t>(st_.acc[l][p * w + n], 0);
      const bool stop = sq == 0 || L >= net_.consts.tau;
      if (stop) {
        st_.active[p] = 0;
        ++c.ets_stopped;
      } else {
        ++c.ets_continued;
      }
      L = num::logt_add(L, sq, b.delta[p]);
    }
  }
}

void GoldenCore::run(const FixedBatch& b, Counters& c) {
  if (b.n_inputs != static_cast<int>(n_in_))
    fail("golden: batch has {} inputs per sample, network expects {}", b.n_inputs, n_in_);
  const int P = b.n_samples();
  const size_t ps = static_cast<size_t>(P);
  if (b.in.size() != ps * n_in_ || b.delta.size() != ps || b.sample_id.size() != ps)
    fail("golden: fixed batch field sizes do not match {} samples", P);
  const size_t L = net_.layers.size();
  st_.n_samples = P;
  st_.v.assign(L, {});
  st_.acc.assign(L, {});
  st_.s.assign(L, {});
  st_.cnt.assign(L, {});
  for (size_t l = 0; l < L; ++l) {
    const size_t n = net_.layers[l].n_out * ps;
    if (net_.layers[l].kind == LayerKind::IF) {
      st_.v[l].assign(n, 0);
      st_.s[l].assign(n, 0);
      if (net_.layers[l].sgn) st_.cnt[l].assign(n, 0);
    } else {
      st_.acc[l].assign(n, 0);
    }
  }
  st_.enc.assign(ps * n_in_, 0);
  st_.sin.assign(ps * n_in_, 0);
  st_.active.assign(ps, 1);  // the packet starts in the CLR state
  st_.t_act.assign(ps, 0);
  c.samples += ps;
  if (c.spikes_per_layer.size() < L) c.spikes_per_layer.resize(L, 0);
  if (c.ac_per_layer.size() < L) c.ac_per_layer.resize(L, 0);

  uint32_t pc = 0, t = 1, t_end = 0;
  std::vector<TraceOp> tr;
  if (trace_) {
    uint32_t t_max = 1;
    for (const auto& in : net_.code)
      if (in.op == Op::SETT) t_max = std::max({t_max, in.a, in.b});
    trace_->reset(net_, P, t_max);
  }
  const int nt = std::min(threads_, std::max(1, P / 16));
  while (true) {
    trace_region(pc, t, t_end, tr);
    // A thread owns whole sample batches of the region's windows (the reuse counts union them).
    int64_t batch = 1;
    for (const auto& op : tr)
      if (op.order == isa::LoopOrder::TIME_BATCHED) batch = op.batch;
    auto split = [&](int k) {
      return k == nt ? P : static_cast<int>(int64_t{P} * k / nt / batch * batch);
    };
    if (nt <= 1) {
      run_samples(tr, b, 0, P, c);
    } else {
      std::vector<Counters> tc(static_cast<size_t>(nt));
      std::vector<std::thread> th;
      for (int k = 0; k < nt; ++k) {
        tc[static_cast<size_t>(k)].spikes_per_layer.assign(L, 0);
        tc[static_cast<size_t>(k)].ac_per_layer.assign(L, 0);
        th.emplace_back([&, k] {
          run_samples(tr, b, split(k), split(k + 1), tc[static_cast<size_t>(k)]);
        });
      }
      for (auto& x : th) x.join();
      for (const auto& x : tc) c.add(x);
    }
    if (pc >= net_.code.size() || net_.code[pc].op == Op::HALT) break;
    if (trace_) {
      uint32_t last = 0;
      for (const auto& op : tr) last = std::max(last, op.t);
      trace_->boundary(last);
    }
    ets(net_.code[pc].a, net_.code[pc].b, b, c);  // trace_region stops only at ETS or HALT
    ++pc;
  }
}

GoldenBackend::GoldenBackend(const isa::Program& p, int threads) : prog_(p) {
  isa::validate_program(prog_, "golden");
  for (const auto& n : prog_.nets) cores_.emplace_back(n, threads);
}

BackendResult GoldenBackend::run(const SampleBatch& batch) { return run_fixed(quantize_inputs(batch, prog_)); }

BackendResult GoldenBackend::run_fixed(const FixedBatch& b, const GoldenCore** core_out) {
  if (b.net < 0 || static_cast<size_t>(b.net) >= cores_.size())
    fail("golden: batch net {} but the program has {} network(s)", b.net, cores_.size());
  GoldenCore& core = cores_[static_cast<size_t>(b.net)];
  BackendResult r;
  core.set_trace(tally_ ? &trace_ : nullptr);
  core.run(b, r.counters);
  if (tally_) tally_->add_packet(static_cast<size_t>(b.net), trace_);
  const isa::OutputRef o = isa::output_ref(prog_, static_cast<size_t>(b.net));
  const auto& st = core.state();
  const auto& layers = core.network().layers;
  const size_t P = static_cast<size_t>(b.n_samples());
  r.n_outputs = 4;
  r.values.resize(P * 4);
  r.raw.resize(P * 4);
  r.t_actual = st.t_act;
  const uint32_t lay[4] = {o.sigma_layer, o.rgb_layer, o.rgb_layer, o.rgb_layer};
  const uint32_t neu[4] = {o.sigma_neuron, o.rgb_neuron, o.rgb_neuron + 1, o.rgb_neuron + 2};
  for (size_t p = 0; p < P; ++p)
    for (int k = 0; k < 4; ++k) {
      const num::Acc a = st.acc[lay[k]][p * layers[lay[k]].n_out + neu[k]];
      r.raw[p * 4 + static_cast<size_t>(k)] = a;
      r.values[p * 4 + static_cast<size_t>(k)] = decode_output(a, st.t_act[p], layers[lay[k]].thr_exp);
    }
  if (core_out) *core_out = &core;
  return r;
}

}  // namespace spikenerf::sim
