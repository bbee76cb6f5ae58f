#pragma once
// One network's photometric loss on a packed sample set and its exact gradient, templated on
// the scalar: the trainer runs it in float, the gradient check (tests/workloads) in float64.
//   raw = MLP(γ(x), γ(d));  σ = ReLU(raw_σ), c = sigmoid(raw_rgb);
//   C_r = composite(σ, c, δ) over the background (Eqs. 2–3, log space);
//   L = scale · Σ_r Σ_k (C_rk − gt_rk)²
#include "workloads/nerf/mlp.hpp"
#include "workloads/train/snn_forward.hpp"
#include "workloads/nerf/render.hpp"
#include "workloads/nerf/volrend.hpp"

#include <cmath>
#include <vector>

namespace spikenerf::train {

template <typename S>
struct LossWork {
  nerf::MlpCache<S> cache;
  nerf::MatrixX<S> gx_dec, gd_dec;  // tandem: the SNN's decoded inputs (the backward's inputs)
  // Tandem gradient check only: mlp_forward's rate_offset (the frozen SNN residual).
  const std::vector<nerf::MatrixX<S>>* rate_offset = nullptr;
  nerf::MlpBackScratch<S> back;
  nerf::MatrixX<S> dout;
  std::vector<S> sig, col, dsig, dcol, w, delta;
  std::vector<S> rgb;  // n_rays × 3 rendered colour
};

// Returns the loss; if g != nullptr accumulates dL/dθ into g and dL/dα into dalpha. The
// per-sample weights are left in work.w (the fine pass samples from them). With `snn` (tandem
// learning, snn_forward.hpp) the raw outputs are the converted SNN's and the backward is the
// QCFS straight-through gradient at the SNN's decoded activations and mean input currents.
template <typename S>
S render_loss(const nerf::NetworkT<S>& net, const nerf::SampleSet& s, const nerf::MatrixX<S>& gx,
              const nerf::MatrixX<S>& gd, const float* gt, bool white_bkgd, S scale, nerf::NetworkT<S>* g,
              std::vector<S>* dalpha, LossWork<S>& wk, const SnnForwardSpec* snn = nullptr) {
  const Eigen::Index n = static_cast<Eigen::Index>(s.size());
  const S bgv = white_bkgd ? S(1) : S(0);
  const S bg[3] = {bgv, bgv, bgv};
  wk.rgb.assign(static_cast<size_t>(s.n_rays) * 3, bgv);
  wk.w.assign(static_cast<size_t>(n), S(0));
  if (n > 0 && snn) snn_forward(net, gx, gd, *snn, wk.cache, wk.gx_dec, wk.gd_dec);
  else if (n > 0) nerf::mlp_forward(net, gx, gd, wk.cache, wk.rate_offset);
  const auto& raw = wk.cache.out;
  if (g) wk.dout.setZero(n, 4);
  S loss = 0;
  for (int r = 0; r < s.n_rays; ++r) {
    const int a = s.start[static_cast<size_t>(r)], b = s.start[static_cast<size_t>(r) + 1], m = b - a;
    wk.sig.resize(static_cast<size_t>(m));
    wk.col.resize(static_cast<size_t>(m) * 3);
    wk.dsig.resize(static_cast<size_t>(m));
    wk.dcol.resize(static_cast<size_t>(m) * 3);
    auto& delta = wk.delta;
    delta.resize(static_cast<size_t>(m));
    for (int i = 0; i < m; ++i) {
      wk.sig[static_cast<size_t>(i)] = std::max(S(0), raw(a + i, 0));
      for (int k = 0; k < 3; ++k) wk.col[static_cast<size_t>(i) * 3 + k] = S(1) / (S(1) + std::exp(-raw(a + i, 1 + k)));
      delta[static_cast<size_t>(i)] = static_cast<S>(s.delta[static_cast<size_t>(a + i)]);
    }
    S C[3];
    nerf::composite(wk.sig.data(), wk.col.data(), delta.data(), m, bg, C, wk.w.data() + a, static_cast<S*>(nullptr));
    S dC[3];
    for (int k = 0; k < 3; ++k) {
      const S e = C[k] - static_cast<S>(gt[3 * r + k]);
      loss += scale * e * e;
      dC[k] = scale * S(2) * e;
      wk.rgb[static_cast<size_t>(r) * 3 + k] = C[k];
    }
    if (!g || m == 0) continue;
    nerf::composite_backward(wk.sig.data(), wk.col.data(), delta.data(), m, bg, dC, wk.dsig.data(), wk.dcol.data());
    for (int i = 0; i < m; ++i) {
      // ReLU on σ, sigmoid on rgb: dc/draw = c (1 − c)
      wk.dout(a + i, 0) = raw(a + i, 0) > 0 ? wk.dsig[static_cast<size_t>(i)] : S(0);
      for (int k = 0; k < 3; ++k) {
        const S c = wk.col[static_cast<size_t>(i) * 3 + k];
        wk.dout(a + i, 1 + k) = wk.dcol[static_cast<size_t>(i) * 3 + k] * c * (S(1) - c);
      }
    }
  }
  if (g && n > 0 && snn) nerf::mlp_backward(net, wk.gx_dec, wk.gd_dec, wk.cache, wk.dout, *g, *dalpha, wk.back);
  else if (g && n > 0) nerf::mlp_backward(net, gx, gd, wk.cache, wk.dout, *g, *dalpha, wk.back);
  return loss;
}

// L2 regularisation on the TCL clipping values (Ho & Chang; the paper's section 5.1.3):
// reg · Σ_l α_l², gradient 2·reg·α_l.
template <typename S>
S alpha_reg_loss(const std::vector<S>& alpha, S reg, std::vector<S>* dalpha) {
  S l = 0;
  for (size_t i = 0; i < alpha.size(); ++i) {
    l += reg * alpha[i] * alpha[i];
    if (dalpha) (*dalpha)[i] += S(2) * reg * alpha[i];
  }
  return l;
}

}  // namespace spikenerf::train
