#include "compiler/passes/quantize.hpp"

#include "compiler/isa/numerics.hpp"
#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>

namespace spikenerf::passes {

namespace {

// ceil(log2 x) for x > 0, exact for powers of two.
int ceil_log2(double x) {
  int e = 0;
  const double f = std::frexp(x, &e);  // x = f·2^e, f ∈ [0.5, 1)
  return f == 0.5 ? e - 1 : e;
}

}  // namespace

uint32_t choose_F(double max_abs_w, double max_abs_b, isa::LayerKind kind, uint32_t wb, uint32_t vb) {
  const bool is_if = kind == isa::LayerKind::IF;
  int F = max_abs_w > 0 ? static_cast<int>(wb) - 1 - ceil_log2(max_abs_w) : static_cast<int>(wb) - 1;
  const int fmax = is_if ? static_cast<int>(vb) - 2 : num::kAccBits - 2;
  const double bmax = is_if ? std::ldexp(1.0, static_cast<int>(vb) - 2) : std::ldexp(1.0, 30);
  F = std::min(F, fmax);
  while (F > 0 && std::ldexp(max_abs_b, F) > bmax) --F;
  return static_cast<uint32_t>(std::max(F, 0));
}

ir::LayerBound bound_layer(const ir::QLayer& q, uint32_t T, uint32_t vmem_bits, const std::vector<bool>& signed_layers) {
  ir::LayerBound r;
  const bool is_if = q.kind == isa::LayerKind::IF;
  r.rail_min = is_if ? num::vmem_min(static_cast<int>(vmem_bits)) : num::kAccMin;
  r.rail_max = is_if ? num::vmem_max(static_cast<int>(vmem_bits)) : num::kAccMax;
  r.z_min = INT64_MAX;
  r.z_max = INT64_MIN;
  const int64_t thr = int64_t{1} << q.F;
  int64_t widest = -1;
  for (uint32_t o = 0; o < q.n_out; ++o) {
    int64_t up = q.b[o], dn = q.b[o];
    for (const auto& s : q.src)
      for (uint32_t j = 0; j < s.n; ++j) {
        const int64_t w = q.W[(size_t{s.row} + j) * q.n_out + o];
        const bool pm = s.kind == isa::SrcKind::INPUT || (s.layer < signed_layers.size() && signed_layers[s.layer]);
        if (pm) {  // an input or a signed layer spikes +1 or −1
          up += std::llabs(w);
          dn -= std::llabs(w);
        } else {  // a layer spike is 0 or 1
          up += std::max<int64_t>(w, 0);
          dn += std::min<int64_t>(w, 0);
        }
      }
    int64_t vmax = 0, vmin = 0, zmax_all = INT64_MIN, zmin_all = INT64_MAX;
    for (uint32_t t = 0; t < T; ++t) {
      // |v| < 2^48 after the clamp and |up|, |dn| < 2^33: no overflow.
      int64_t zmax = vmax + up, zmin = vmin + dn;
      zmax_all = std::max(zmax_all, zmax);
      zmin_all = std::min(zmin_all, zmin);
      zmax = std::clamp(zmax, r.rail_min, r.rail_max);
      zmin = std::clamp(zmin, r.rail_min, r.rail_max);
      if (is_if) {  // v ∈ {z − 2^F if z ≥ 2^F, z otherwise} for z ∈ [zmin, zmax]
        int64_t nmax, nmin;
        if (zmax < thr) {
          nmax = zmax;
          nmin = zmin;
        } else if (zmin >= thr) {
          nmax = zmax - thr;
          nmin = zmin - thr;
        } else {  // [zmin, 2^F − 1] stays, [2^F, zmax] resets to [0, zmax − 2^F]
          nmax = std::max(zmax - thr, thr - 1);
          nmin = std::min<int64_t>(zmin, 0);
        }
        // Signed: z < 0 with a positive count fires −1 and keeps z + 2^F ∈ [zmin + 2^F, 2^F),
        // inside the interval below whenever a +1 was possible: the neuron can only have fired
        // if zmax ≥ 2^F at an earlier step, and then every later zmax ≥ 2^F − 1 + up ≥ 2^F.
        if (nmax == vmax && nmin == vmin) break;  // fixed point: later steps repeat this one
        vmax = nmax;
        vmin = nmin;
      } else {
        vmax = zmax;
        vmin = zmin;
      }
    }
    r.z_max = std::max(r.z_max, zmax_all);
    r.z_min = std::min(r.z_min, zmin_all);
    const int64_t width = zmax_all - zmin_all;
    if (width > widest) {
      widest = width;
      r.worst_neuron = static_cast<int>(o);
    }
  }
  r.sat_reachable = r.z_max > r.rail_max || r.z_min < r.rail_min;
  return r;
}

ir::LoweredModel quantize(const ir::SnnModel& m, const QuantizeSpec& spec) {
  ir::LoweredModel out;
  out.T = spec.T ? spec.T : static_cast<uint32_t>(m.T);
  out.t_temp = spec.t_temp ? spec.t_temp : std::min(static_cast<uint32_t>(m.t_temp), out.T);
  if (out.T < 1 || out.T > isa::kMaxStep) fail("quantize: T = {} outside [1, {}]", out.T, isa::kMaxStep);
  if (out.t_temp < 1 || out.t_temp > out.T) fail("quantize: T_temp = {} outside [1, T = {}]", out.t_temp, out.T);
  if (spec.weight_bits < 2 || spec.weight_bits > 16) fail("quantize: weight_bits {} outside [2, 16]", spec.weight_bits);
  if (spec.vmem_bits < 8 || spec.vmem_bits > 32) fail("quantize: vmem_bits {} outside [8, 32]", spec.vmem_bits);
  if (m.coding == "poisson") out.coding = isa::Coding::POISSON;
  else if (m.coding == "deterministic") out.coding = isa::Coding::DETERMINISTIC;
  else fail("quantize: coding '{}' (expected poisson or deterministic)", m.coding);
  out.seed = m.seed;
  out.tau = m.tau;
  out.weight_bits = spec.weight_bits;
  out.vmem_bits = spec.vmem_bits;
  out.model_meta = m.meta;
  if (m.nets.empty() || m.nets.size() > 2) fail("quantize: {} networks (expected 1 or 2)", m.nets.size());
  const int64_t wlo = num::weight_min(static_cast<int>(spec.weight_bits));
  const int64_t whi = num::weight_max(static_cast<int>(spec.weight_bits));
  for (size_t ni = 0; ni < m.nets.size(); ++ni) {
    const ir::SnnNetwork& sn = m.nets[ni];
    ir::QNetwork qn;
    qn.name = ni == 0 ? "coarse" : "fine";
    ir::verify(sn, "quantize: " + qn.name);
    qn.n_inputs = static_cast<uint32_t>(sn.n_inputs);
    for (const auto& g : sn.groups)
      qn.groups.push_back({{"name", g.name}, {"begin", g.begin}, {"n", g.n}, {"lambda", g.lambda}});
    qn.sigma_layer = static_cast<uint32_t>(sn.out.sigma_layer);
    qn.sigma_neuron = static_cast<uint32_t>(sn.out.sigma_neuron);
    qn.rgb_layer = static_cast<uint32_t>(sn.out.rgb_layer);
    qn.rgb_neuron = static_cast<uint32_t>(sn.out.rgb_neuron);
    if (sn.layers.size() > isa::kMaxLayers)
      fail("quantize: {}: {} layers (the ISA addresses {})", qn.name, sn.layers.size(), isa::kMaxLayers);
    const auto lower = [&](const ir::SnnLayer& L) {
      ir::QLayer q;
      q.name = L.name;
      q.kind = L.kind == ir::SnnLayerKind::IF ? isa::LayerKind::IF : isa::LayerKind::OUT;
      q.sgn = L.signed_spikes;
      q.n_out = static_cast<uint32_t>(L.n_out);
      uint32_t row = 0;
      for (const auto& s : L.src) {
        q.src.push_back({s.src == ir::SegSource::INPUT ? isa::SrcKind::INPUT : isa::SrcKind::LAYER,
                         s.src == ir::SegSource::INPUT ? 0u : static_cast<uint32_t>(s.layer),
                         static_cast<uint32_t>(s.begin), static_cast<uint32_t>(s.n), row});
        row += static_cast<uint32_t>(s.n);
      }
      q.max_abs_w = L.W.size() ? L.W.cwiseAbs().maxCoeff() : 0.0;
      q.max_abs_b = L.b.size() ? L.b.cwiseAbs().maxCoeff() : 0.0;
      q.F = choose_F(q.max_abs_w, q.max_abs_b, q.kind, spec.weight_bits, spec.vmem_bits);
      const double scale = std::ldexp(1.0, static_cast<int>(q.F));
      q.W.resize(static_cast<size_t>(L.W.size()));
      for (Eigen::Index r = 0; r < L.W.rows(); ++r)
        for (Eigen::Index c = 0; c < L.W.cols(); ++c) {
          const double x = L.W(r, c) * scale;
          const int64_t v = num::round_clamp(x, wlo, whi);
          q.clipped += std::fabs(x) > static_cast<double>(whi) + 0.5;
          q.W[static_cast<size_t>(r * L.W.cols() + c)] = static_cast<int16_t>(v);
        }
      for (Eigen::Index o = 0; o < L.b.size(); ++o) {
        const double x = L.b(o) * scale;
        q.clipped += std::fabs(x) > 2147483647.0;
        q.b.push_back(static_cast<int32_t>(num::round_clamp(x, INT32_MIN, INT32_MAX)));
      }
      return q;
    };
    std::vector<bool> signed_layers;
    for (const auto& L : sn.layers) signed_layers.push_back(L.signed_spikes);
    for (const auto& L : sn.layers) {
      ir::QLayer q = lower(L);
      q.bound = bound_layer(q, out.T, spec.vmem_bits, signed_layers);
      qn.layers.push_back(std::move(q));
    }
    if (sn.has_direct()) qn.direct = lower(sn.direct);
    // docs/isa.md, ETS: τ in Acc·δ units of the σ layer after T_temp steps.
    const double tq = std::ldexp(m.tau * out.t_temp, static_cast<int>(qn.layers[qn.sigma_layer].F) + num::kDeltaFrac);
    qn.tau = static_cast<uint64_t>(num::round_clamp(tq, 0, static_cast<int64_t>(num::kLogTMax)));
    out.nets.push_back(std::move(qn));
  }
  ir::verify(out, "quantize");
  return out;
}

}  // namespace spikenerf::passes
