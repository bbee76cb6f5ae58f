#include "sim/reference/reference_backend.hpp"

#include "compiler/isa/numerics.hpp"
#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>

namespace spikenerf::sim {

Decoding parse_decoding(const std::string& s) {
  if (s == "precise") return Decoding::PRECISE;
  if (s == "rate") return Decoding::RATE;
  if (s == "membrane") return Decoding::MEMBRANE;
  fail("--decoding '{}': expected precise, rate or membrane", s);
}

EtsForm parse_ets_form(const std::string& s) {
  if (s == "epsilon") return EtsForm::EPSILON;
  if (s == "tau") return EtsForm::TAU;
  fail("--ets '{}': expected epsilon or tau", s);
}

namespace {
void add_u64(std::vector<uint64_t>& a, const std::vector<uint64_t>& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0);
  for (size_t i = 0; i < b.size(); ++i) a[i] += b[i];
}
}  // namespace

void ReferenceStats::add(const ReferenceStats& o) {
  if (spikes_per_layer_step.size() < o.spikes_per_layer_step.size())
    spikes_per_layer_step.resize(o.spikes_per_layer_step.size());
  for (size_t l = 0; l < o.spikes_per_layer_step.size(); ++l) add_u64(spikes_per_layer_step[l], o.spikes_per_layer_step[l]);
  add_u64(input_spikes_per_step, o.input_spikes_per_step);
  ets_stop.insert(ets_stop.end(), o.ets_stop.begin(), o.ets_stop.end());
}

struct ReferenceBackend::Plan {
  struct Seg {
    bool input = true;
    int src = 0;  // source layer (LAYER)
    int begin = 0, n = 0, row = 0;
    bool sgn = false;  // LAYER from a signed layer: its spikes carry a sign
  };
  struct Layer {
    bool out = false;
    int n_out = 0;
    int v_off = 0;  // IF: v; OUT: acc
    int u_off = -1, cnt_off = -1;  // OUT under rate decoding: IF state and spike count
    bool sgn = false;              // IF with signed spikes: cnt_off holds the net spike count
    const double* W = nullptr;    // fan_in × n_out, row-major
    const double* b = nullptr;
    std::vector<Seg> segs;
  };
  int n_inputs = 0;      // encoder inputs (raw + direct)
  int n_raw = 0;         // inputs of the batch
  std::vector<double> lambda_in;  // λ_g of every input
  const ir::SnnLayer* direct = nullptr;  // --input-layer direct: its currents are inputs [n_raw, n_inputs)
  std::vector<Layer> layers;
  int state = 0;  // doubles of per-sample state
  int sigma_layer = 0, sigma_neuron = 0, rgb_layer = 0, rgb_neuron = 0;
};

ReferenceBackend::ReferenceBackend(const ir::SnnModel& m, ReferenceOptions opt, size_t caller_layout)
    : model_(std::make_shared<const ir::SnnModel>(m)), opt_(std::move(opt)) {
  const size_t mine = sizeof(ReferenceBackend) * 1024 + sizeof(ReferenceOptions);
  if (caller_layout != mine)
    fail("reference: this binary mixes objects built from different versions of sim/reference/reference_backend.hpp "
         "(caller layout {}, library {}): rebuild it", caller_layout, mine);
  T_ = opt_.T > 0 ? opt_.T : model_->T;
  t_temp_ = opt_.t_temp > 0 ? opt_.t_temp : std::min(model_->t_temp, T_);
  if (T_ < 1 || T_ > 65535) fail("reference: T = {} (expected 1..65535)", T_);
  if (t_temp_ < 1 || t_temp_ > T_) fail("reference: t_temp = {} (expected 1..T = {})", t_temp_, T_);
  const std::string coding = opt_.coding.empty() ? model_->coding : opt_.coding;
  if (coding != "poisson" && coding != "deterministic")
    fail("reference: coding '{}' (expected poisson or deterministic)", coding);
  deterministic_ = coding == "deterministic";
  tau_ = opt_.tau >= 0 ? opt_.tau : model_->tau;
  if (!(opt_.epsilon >= 0) || !std::isfinite(tau_)) fail("reference: epsilon {} / tau {} (expected finite, >= 0)", opt_.epsilon, tau_);
  if (model_->nets.empty()) fail("reference: the SNN has no networks");
  for (size_t k = 0; k < model_->nets.size(); ++k) {
    const auto& n = model_->nets[k];
    ir::verify(n, fmt::format("reference: net {}", k));
    auto p = std::make_shared<Plan>();
    p->n_inputs = n.n_inputs;
    p->n_raw = n.n_raw_inputs();
    if (n.has_direct()) p->direct = &n.direct;
    p->lambda_in.assign(static_cast<size_t>(n.n_inputs), 1.0);
    for (const auto& g : n.groups)
      for (int i = g.begin; i < g.begin + g.n; ++i) p->lambda_in[static_cast<size_t>(i)] = g.lambda;
    int off = 0;
    for (const auto& L : n.layers) {
      Plan::Layer pl;
      pl.out = L.kind == ir::SnnLayerKind::OUT;
      pl.n_out = L.n_out;
      pl.W = L.W.data();
      pl.b = L.b.data();
      pl.v_off = off;
      off += L.n_out;
      if (pl.out && opt_.decoding == Decoding::RATE) {
        pl.u_off = off;
        pl.cnt_off = off + L.n_out;
        off += 2 * L.n_out;
      }
      if (L.signed_spikes) {
        pl.sgn = true;
        pl.cnt_off = off;
        off += L.n_out;
      }
      int row = 0;
      for (const auto& s : L.src) {
        const bool from_signed = s.src == ir::SegSource::LAYER && n.layers[static_cast<size_t>(s.layer)].signed_spikes;
        pl.segs.push_back({s.src == ir::SegSource::INPUT, s.layer, s.begin, s.n, row, from_signed});
        row += s.n;
      }
      p->layers.push_back(std::move(pl));
    }
    p->state = off;
    p->sigma_layer = n.out.sigma_layer;
    p->sigma_neuron = n.out.sigma_neuron;
    p->rgb_layer = n.out.rgb_layer;
    p->rgb_neuron = n.out.rgb_neuron;
    plans_.push_back(std::move(p));
  }
}

namespace {

// The row adds are the whole cost of an event-driven SNN: kept as plain loops the compiler
// vectorises (AVX2/AVX-512 with -march=native).
inline void add_row(double* __restrict z, const double* __restrict w, int n) {
  for (int o = 0; o < n; ++o) z[o] += w[o];
}
inline void sub_row(double* __restrict z, const double* __restrict w, int n) {
  for (int o = 0; o < n; ++o) z[o] -= w[o];
}

struct Work {
  std::vector<int32_t> in_idx;           // input spikes at this step, ascending
  std::vector<int8_t> in_sign;
  std::vector<std::vector<int32_t>> spk;  // per layer: neurons that fired at this step, ascending
  std::vector<std::vector<int8_t>> spk_sign;  // per layer, beside spk: +1, or −1 (signed layers)
  std::vector<double> scratch;
};

// First index of `v` (ascending) that is ≥ x.
inline size_t lower(const std::vector<int32_t>& v, int32_t x) {
  return static_cast<size_t>(std::lower_bound(v.begin(), v.end(), x) - v.begin());
}

}  // namespace

BackendResult ReferenceBackend::simulate(const SampleBatch& batch, ReferenceStats* rs) const {
  if (batch.net < 0 || batch.net >= static_cast<int>(plans_.size()))
    fail("reference: batch net {} (the SNN has {} networks)", batch.net, plans_.size());
  const Plan& p = *plans_[static_cast<size_t>(batch.net)];
  const int S = batch.samples_per_ray;
  if (batch.n_rays < 0 || S < 0) fail("reference: batch has {} rays x {} samples", batch.n_rays, S);
  const size_t ns = static_cast<size_t>(batch.n_samples());
  if (batch.n_inputs != p.n_raw)
    fail("reference: batch n_inputs {} (the SNN takes {})", batch.n_inputs, p.n_raw);
  if (batch.inputs.size() != ns * static_cast<size_t>(p.n_raw) || batch.delta.size() != ns ||
      batch.sample_id.size() != ns)
    fail("reference: batch arrays have {} inputs, {} deltas, {} ids (expected {}, {}, {})", batch.inputs.size(),
         batch.delta.size(), batch.sample_id.size(), ns * static_cast<size_t>(p.n_raw), ns, ns);
  for (size_t i = 0; i < batch.inputs.size(); ++i)
    if (!std::isfinite(batch.inputs[i])) fail("reference: sample {} input {} is not finite", i / p.n_raw, i % p.n_raw);

  const size_t nl = p.layers.size();
  BackendResult res;
  res.n_outputs = 4;
  res.values.assign(ns * 4, 0.0);
  res.t_actual.assign(ns, 0);
  Counters& c = res.counters;
  c.samples = ns;
  c.spikes_per_layer.assign(nl, 0);
  c.ac_per_layer.assign(nl, 0);
  if (rs) {
    rs->spikes_per_layer_step.assign(nl, std::vector<uint64_t>(static_cast<size_t>(T_), 0));
    rs->input_spikes_per_step.assign(static_cast<size_t>(T_), 0);
    rs->ets_stop.assign(ns, 0);
  }

  Work w;
  w.spk.resize(nl);
  w.spk_sign.resize(nl);
  for (size_t l = 0; l < nl; ++l) w.spk[l].reserve(static_cast<size_t>(p.layers[l].n_out));
  w.in_idx.reserve(static_cast<size_t>(p.n_inputs));
  w.in_sign.reserve(static_cast<size_t>(p.n_inputs));
  int max_out = 0;
  for (const auto& L : p.layers) max_out = std::max(max_out, L.n_out);
  w.scratch.resize(static_cast<size_t>(max_out));

  // Per-ray state, kept across the ETS decision: S samples × (state doubles, encoder u32, rates).
  const size_t n_in = static_cast<size_t>(p.n_inputs);
  std::vector<double> st(static_cast<size_t>(S) * static_cast<size_t>(p.state));
  std::vector<uint32_t> enc(deterministic_ ? static_cast<size_t>(S) * n_in : 0);
  std::vector<num::Rate> rate(static_cast<size_t>(S) * n_in);
  std::vector<uint8_t> active(static_cast<size_t>(S));
  const uint32_t seed = model_->seed;
  const bool rate_dec = opt_.decoding == Decoding::RATE;

  // One step t of sample k (ray-local index) with global id sid: Eqs. 6–8 for IF layers,
  // Eq. 14's integration for OUT layers; layers advance through step t in order.
  auto step = [&](size_t k, uint32_t sid, uint32_t t) {
    double* v = st.data() + k * static_cast<size_t>(p.state);
    const num::Rate* q = rate.data() + k * n_in;
    w.in_idx.clear();
    w.in_sign.clear();
    if (deterministic_) {
      uint32_t* e = enc.data() + k * n_in;
      for (size_t i = 0; i < n_in; ++i) {
        const int s = num::deterministic_spike(e[i], q[i]);
        if (s) {
          w.in_idx.push_back(static_cast<int32_t>(i));
          w.in_sign.push_back(static_cast<int8_t>(s));
        }
      }
    } else {
      for (size_t i = 0; i < n_in; ++i) {
        const int s = num::poisson_spike(seed, sid, static_cast<uint32_t>(i), t, q[i]);
        if (s) {
          w.in_idx.push_back(static_cast<int32_t>(i));
          w.in_sign.push_back(static_cast<int8_t>(s));
        }
      }
      c.rng_calls += n_in;
    }
    c.input_spikes += w.in_idx.size();
    if (rs) rs->input_spikes_per_step[t - 1] += w.in_idx.size();
    ++c.sample_steps;
    for (size_t l = 0; l < nl; ++l) {
      const auto& L = p.layers[l];
      const int n = L.n_out;
      // OUT layers sum this step's input in scratch (the rate decoding needs it apart from acc).
      double* z = L.out ? w.scratch.data() : v + L.v_off;
      if (L.out)
        std::copy(L.b, L.b + n, z);
      else
        add_row(z, L.b, n);  // Eq. 6: the bias enters every step
      uint64_t adds = 0;
      for (const auto& sg : L.segs) {
        if (sg.input) {
          for (size_t j = lower(w.in_idx, sg.begin); j < w.in_idx.size() && w.in_idx[j] < sg.begin + sg.n; ++j) {
            const double* row = L.W + static_cast<size_t>(sg.row + w.in_idx[j] - sg.begin) * static_cast<size_t>(n);
            if (w.in_sign[j] > 0)
              add_row(z, row, n);
            else
              sub_row(z, row, n);
            ++adds;
          }
        } else {
          const auto& src = w.spk[static_cast<size_t>(sg.src)];
          const auto& sgn = w.spk_sign[static_cast<size_t>(sg.src)];  // filled by signed layers only
          for (size_t j = lower(src, sg.begin); j < src.size() && src[j] < sg.begin + sg.n; ++j) {
            const double* row = L.W + static_cast<size_t>(sg.row + src[j] - sg.begin) * static_cast<size_t>(n);
            if (!sg.sgn || sgn[j] > 0)
              add_row(z, row, n);
            else
              sub_row(z, row, n);
            ++adds;
          }
        }
      }
      const uint64_t ac = adds * static_cast<uint64_t>(n);  // Eq. 23: each spike reaches n_out synapses
      c.ac += ac;
      c.ac_per_layer[l] += ac;
      c.weight_reads += ac;
      c.bias_add += static_cast<uint64_t>(n);
      c.vmem_reads += static_cast<uint64_t>(n);
      c.vmem_writes += static_cast<uint64_t>(n);
      if (L.out) {
        double* acc = v + L.v_off;
        for (int o = 0; o < n; ++o) acc[o] += z[o];
        if (rate_dec) {
          double* u = v + L.u_off;
          double* cnt = v + L.cnt_off;
          for (int o = 0; o < n; ++o) {
            u[o] += z[o];
            if (u[o] >= 1.0) {
              u[o] -= 1.0;
              cnt[o] += 1.0;
            }
          }
        }
      } else {
        auto& out = w.spk[l];
        auto& sign = w.spk_sign[l];
        out.clear();
        sign.clear();
        double* cnt = L.sgn ? v + L.cnt_off : nullptr;
        for (int o = 0; o < n; ++o)
          if (z[o] >= 1.0) {  // Eq. 7: fire when z ≥ V_th = 1 (equality fires)
            z[o] -= 1.0;      // Eq. 8: reset by subtraction
            out.push_back(o);
            if (cnt) {
              sign.push_back(1);
              cnt[o] += 1.0;
            }
          } else if (cnt && z[o] < 0.0 && cnt[o] > 0.0) {  // signed: take back one earlier spike
            z[o] += 1.0;
            out.push_back(o);
            sign.push_back(-1);
            cnt[o] -= 1.0;
          }
        c.spikes += out.size();
        c.spikes_per_layer[l] += out.size();
        if (rs) rs->spikes_per_layer_step[l][t - 1] += out.size();
      }
    }
  };

  const bool ets = t_temp_ < T_;
  const auto& Ls = p.layers[static_cast<size_t>(p.sigma_layer)];
  std::vector<double> sigma(static_cast<size_t>(S));
  for (int r = 0; r < batch.n_rays; ++r) {
    const size_t s0 = static_cast<size_t>(r) * static_cast<size_t>(S);
    std::fill(st.begin(), st.end(), 0.0);
    std::fill(enc.begin(), enc.end(), 0u);
    const size_t n_raw = static_cast<size_t>(p.n_raw);
    for (size_t k = 0; k < static_cast<size_t>(S); ++k) {
      const float* x = batch.inputs.data() + (s0 + k) * n_raw;
      for (size_t i = 0; i < n_raw; ++i)
        rate[k * n_in + i] = num::to_rate(static_cast<double>(x[i]) / p.lambda_in[i]);
      if (p.direct) {
        // The direct layer's per-step current W·min(max(x/λ_g, −1), 1) + b (analog MACs, counted
        // by the renderer; x/λ_g clamped as the encoder would), coded as a rate in [0, 1].
        const ir::SnnLayer& D = *p.direct;
        for (int o = 0; o < D.n_out; ++o) {
          double z = D.b(o);
          int row = 0;
          for (const auto& sg : D.src)
            for (int i = 0; i < sg.n; ++i, ++row)
              z += D.W(row, o) * std::clamp(static_cast<double>(x[sg.begin + i]) / p.lambda_in[static_cast<size_t>(sg.begin + i)], -1.0, 1.0);
          rate[k * n_in + n_raw + static_cast<size_t>(o)] = num::to_rate(std::max(z, 0.0));
        }
      }
    }
    const int t1 = ets ? t_temp_ : T_;
    for (size_t k = 0; k < static_cast<size_t>(S); ++k)
      for (int t = 1; t <= t1; ++t) step(k, batch.sample_id[s0 + k], static_cast<uint32_t>(t));
    std::fill(active.begin(), active.end(), uint8_t{1});
    if (ets) {
      // Eq. 21 on σ_i(T_temp) = max(z_σ(T_temp)/T_temp, 0); transmittance in log space.
      double L = 0;  // Σ_{j<i} σ_j δ_j
      for (size_t k = 0; k < static_cast<size_t>(S); ++k) {
        const double zs = st[k * static_cast<size_t>(p.state) + static_cast<size_t>(Ls.v_off + p.sigma_neuron)];
        const double sg = std::max(zs / t_temp_, 0.0);
        const double d = static_cast<double>(batch.delta[s0 + k]);
        const double sd = sg > 0 && d > 0 ? sg * d : 0.0;
        bool stop;
        if (opt_.ets == EtsForm::EPSILON) {
          const double wi = -std::expm1(-sd) * std::exp(-L);
          stop = !(wi > opt_.epsilon);
        } else {
          stop = !(sg > 0) || L >= tau_;
        }
        L += sd;
        active[k] = stop ? 0 : 1;
        if (stop) ++c.ets_stopped;
        else ++c.ets_continued;
        if (rs) rs->ets_stop[s0 + k] = stop ? 1 : 0;
      }
      for (size_t k = 0; k < static_cast<size_t>(S); ++k)
        if (active[k])
          for (int t = t_temp_ + 1; t <= T_; ++t) step(k, batch.sample_id[s0 + k], static_cast<uint32_t>(t));
    }
    for (size_t k = 0; k < static_cast<size_t>(S); ++k) {
      const int ta = active[k] ? T_ : t1;
      res.t_actual[s0 + k] = static_cast<uint16_t>(ta);
      const double* v = st.data() + k * static_cast<size_t>(p.state);
      auto decode = [&](int layer, int neuron) {
        const auto& L = p.layers[static_cast<size_t>(layer)];
        switch (opt_.decoding) {
          case Decoding::PRECISE: return v[L.v_off + neuron] / ta;  // Eq. 14
          case Decoding::RATE: return v[L.cnt_off + neuron] / ta;
          case Decoding::MEMBRANE: return v[L.v_off + neuron];
        }
        return 0.0;
      };
      double* out = res.values.data() + (s0 + k) * 4;
      out[0] = decode(p.sigma_layer, p.sigma_neuron);
      for (int ch = 0; ch < 3; ++ch) out[1 + ch] = decode(p.rgb_layer, p.rgb_neuron + ch);
    }
  }
  return res;
}

}  // namespace spikenerf::sim
