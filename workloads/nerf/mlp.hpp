#pragma once
// The MLP forward and its hand-derived backward, templated on the scalar so the trainer runs
// them in float and the gradient check in float64. Batched: every layer is one GEMM over all
// samples of a batch. Concatenated inputs ([γ(x), h] and [feature, γ(d)]) are never copied:
// the layer's weight is split by columns and the two GEMMs are summed.
#include "workloads/nerf/model.hpp"

#include <algorithm>
#include <cmath>

namespace spikenerf::nerf {

// Activations kept by forward for backward. h[i] is the output of clipped layer i (same order
// as Network::alpha); `feature` is the feature layer's output when it is linear. z[i] is the
// pre-activation of clipped layer i, kept only for QCFS (cfg.levels > 0).
template <typename S>
struct MlpCache {
  std::vector<MatrixX<S>> h;
  std::vector<MatrixX<S>> z;
  MatrixX<S> feature;  // used when !cfg.relu_feature
  MatrixX<S> out;      // n × 4: σ pre-ReLU, rgb pre-sigmoid
};

// TCL: min(relu(z), α), Ho & Chang's trainable clipping.
template <typename S>
inline void tcl_inplace(MatrixX<S>& z, S alpha) {
  z = z.array().max(S(0)).min(alpha).matrix();
}

// QCFS (Bu et al., ICLR 2022): h = (λ/L)·clip(floor(z·L/λ + φ), 0, L), φ = ½, λ = the layer's
// α. With `surrogate` the floor is the identity (the straight-through surrogate).
template <typename S>
inline S qcfs_unit(S z, S lambda, int levels, bool surrogate) {
  const S L = S(levels);
  S u = z * L / lambda + S(0.5);
  if (!surrogate) u = std::floor(u);
  return lambda / L * std::min(std::max(u, S(0)), L);
}

// The hidden activation of `cfg` (TCL or QCFS) in place.
template <typename S>
inline void act_inplace(MatrixX<S>& z, S alpha, const MlpConfig& cfg) {
  if (cfg.levels <= 0) return tcl_inplace(z, alpha);
  for (Eigen::Index i = 0; i < z.size(); ++i) z.data()[i] = qcfs_unit(z.data()[i], alpha, cfg.levels, cfg.ste_surrogate);
}

// y = x W^T + b, with x split into [a, c] along columns if c is given.
template <typename S>
inline void dense_forward(const DenseT<S>& d, const MatrixX<S>& a, const MatrixX<S>* c, MatrixX<S>& y) {
  if (c) {
    y.noalias() = a * d.W.leftCols(a.cols()).transpose();
    y.noalias() += *c * d.W.rightCols(c->cols()).transpose();
  } else {
    y.noalias() = a * d.W.transpose();
  }
  y.rowwise() += d.b.transpose();
}

// `rate_offset` (the tandem gradient check only, workloads/train/snn_forward.hpp): per clipped
// layer i, h_i += α_i·rate_offset[i] after the activation.
template <typename S>
void mlp_forward(const NetworkT<S>& net, const MatrixX<S>& gx, const MatrixX<S>& gd, MlpCache<S>& c,
                 const std::vector<MatrixX<S>>* rate_offset = nullptr) {
  const int d1 = net.cfg.d1;
  const size_t nt = net.trunk.size();
  c.h.resize(static_cast<size_t>(net.n_hidden()));
  const bool qcfs = net.cfg.levels > 0;
  if (qcfs) c.z.resize(c.h.size());
  auto activate = [&](size_t i, MatrixX<S>& m) {
    if (qcfs) c.z[i] = m;
    act_inplace(m, net.alpha[i], net.cfg);
    if (rate_offset) m += net.alpha[i] * (*rate_offset)[i];
  };
  for (size_t l = 0; l < nt; ++l) {
    const bool skip = l > 0 && static_cast<int>(l) == d1;
    if (l == 0)
      dense_forward(net.trunk[l], gx, static_cast<const MatrixX<S>*>(nullptr), c.h[l]);
    else if (skip)
      dense_forward(net.trunk[l], gx, &c.h[l - 1], c.h[l]);
    else
      dense_forward(net.trunk[l], c.h[l - 1], static_cast<const MatrixX<S>*>(nullptr), c.h[l]);
    activate(l, c.h[l]);
  }
  const MatrixX<S>& top = c.h[nt - 1];
  const size_t fi = nt;  // index of the feature layer's α when it is clipped
  MatrixX<S>* feat = &c.feature;
  if (net.cfg.relu_feature) feat = &c.h[fi];
  dense_forward(net.feature, top, static_cast<const MatrixX<S>*>(nullptr), *feat);
  if (net.cfg.relu_feature) activate(fi, *feat);
  const size_t vi = net.cfg.relu_feature ? nt + 1 : nt;
  dense_forward(net.view, *feat, &gd, c.h[vi]);
  activate(vi, c.h[vi]);
  const Eigen::Index n = gx.rows();
  c.out.resize(n, 4);
  MatrixX<S> tmp;
  dense_forward(net.sigma, top, static_cast<const MatrixX<S>*>(nullptr), tmp);
  c.out.col(0) = tmp.col(0);
  dense_forward(net.rgb, c.h[vi], static_cast<const MatrixX<S>*>(nullptr), tmp);
  c.out.rightCols(3) = tmp;
}

// Backward of TCL: the upstream passes where 0 < h < α; where h hit α (z ≥ α) it flows to α.
template <typename S>
inline S tcl_backward_inplace(MatrixX<S>& dh, const MatrixX<S>& h, S alpha) {
  S da = 0;
  for (Eigen::Index i = 0; i < dh.size(); ++i) {
    const S v = h.data()[i];
    S& g = dh.data()[i];
    if (v >= alpha) {
      da += g;
      g = 0;
    } else if (!(v > 0)) {
      g = 0;
    }
  }
  return da;
}

// Backward of QCFS with the straight-through rule (floor' = 1), u = z·L/λ + ½:
// dh/dz = [0 < u < L], dh/dλ = h/λ − (z/λ)·[0 < u < L]. These are the exact derivatives of the
// surrogate (floor → identity) at the surrogate's h, and the STE derivatives at QCFS's h.
template <typename S>
inline S qcfs_backward_inplace(MatrixX<S>& dh, const MatrixX<S>& h, const MatrixX<S>& z, S lambda, int levels) {
  S da = 0;
  const S L = S(levels);
  for (Eigen::Index i = 0; i < dh.size(); ++i) {
    const S zi = z.data()[i];
    const S u = zi * L / lambda + S(0.5);
    const bool inside = u > 0 && u < L;
    S& g = dh.data()[i];
    da += g * (h.data()[i] - (inside ? zi : S(0))) / lambda;
    if (!inside) g = 0;
  }
  return da;
}

template <typename S>
inline S act_backward_inplace(MatrixX<S>& dh, const MlpCache<S>& c, size_t i, S alpha, const MlpConfig& cfg) {
  if (cfg.levels <= 0) return tcl_backward_inplace(dh, c.h[i], alpha);
  return qcfs_backward_inplace(dh, c.h[i], c.z[i], alpha, cfg.levels);
}

template <typename S>
inline void dense_grad(DenseT<S>& g, const MatrixX<S>& dz, const MatrixX<S>& a, const MatrixX<S>* c) {
  if (c) {
    g.W.leftCols(a.cols()).noalias() += dz.transpose() * a;
    g.W.rightCols(c->cols()).noalias() += dz.transpose() * *c;
  } else {
    g.W.noalias() += dz.transpose() * a;
  }
  g.b += dz.colwise().sum().transpose();
}

// Scratch for backward, reused across calls so a training step allocates nothing once warm.
template <typename S>
struct MlpBackScratch {
  MatrixX<S> dh, dprev, dfeat, dv, dgate;
};

// Accumulates dL/dθ into `g` (same shapes as `net`) and dL/dα into `dalpha`, given
// dout = dL/d(out) (n × 4).
template <typename S>
void mlp_backward(const NetworkT<S>& net, const MatrixX<S>& gx, const MatrixX<S>& gd, const MlpCache<S>& c,
                  const MatrixX<S>& dout, NetworkT<S>& g, std::vector<S>& dalpha, MlpBackScratch<S>& s) {
  const int d1 = net.cfg.d1;
  const size_t nt = net.trunk.size();
  const size_t fi = nt;
  const size_t vi = net.cfg.relu_feature ? nt + 1 : nt;
  const MatrixX<S>& top = c.h[nt - 1];
  const MatrixX<S>& feat = net.cfg.relu_feature ? c.h[fi] : c.feature;
  const int fw = net.feature.out();
  // rgb head
  s.dgate = dout.rightCols(3);
  dense_grad(g.rgb, s.dgate, c.h[vi], static_cast<const MatrixX<S>*>(nullptr));
  s.dv.noalias() = s.dgate * net.rgb.W;
  dalpha[vi] += act_backward_inplace(s.dv, c, vi, net.alpha[vi], net.cfg);
  // view layer sees [feature, γ(d)]
  dense_grad(g.view, s.dv, feat, &gd);
  s.dfeat.noalias() = s.dv * net.view.W.leftCols(fw);
  if (net.cfg.relu_feature) dalpha[fi] += act_backward_inplace(s.dfeat, c, fi, net.alpha[fi], net.cfg);
  dense_grad(g.feature, s.dfeat, top, static_cast<const MatrixX<S>*>(nullptr));
  s.dh.noalias() = s.dfeat * net.feature.W;
  // σ head
  s.dgate = dout.leftCols(1);
  dense_grad(g.sigma, s.dgate, top, static_cast<const MatrixX<S>*>(nullptr));
  s.dh.noalias() += s.dgate * net.sigma.W;
  for (size_t l = nt; l-- > 0;) {
    dalpha[l] += act_backward_inplace(s.dh, c, l, net.alpha[l], net.cfg);
    const bool skip = l > 0 && static_cast<int>(l) == d1;
    if (l == 0) {
      dense_grad(g.trunk[l], s.dh, gx, static_cast<const MatrixX<S>*>(nullptr));
    } else if (skip) {
      dense_grad(g.trunk[l], s.dh, gx, &c.h[l - 1]);
      s.dprev.noalias() = s.dh * net.trunk[l].W.rightCols(c.h[l - 1].cols());
      s.dh.swap(s.dprev);
    } else {
      dense_grad(g.trunk[l], s.dh, c.h[l - 1], static_cast<const MatrixX<S>*>(nullptr));
      s.dprev.noalias() = s.dh * net.trunk[l].W;
      s.dh.swap(s.dprev);
    }
  }
}

// A network of the same shapes with every parameter zero (gradient accumulator).
template <typename S>
NetworkT<S> zeros_like(const NetworkT<S>& n) {
  NetworkT<S> z = n;
  for (auto* d : z.layers()) {
    d->W.setZero();
    d->b.setZero();
  }
  for (auto& a : z.alpha) a = 0;
  return z;
}

}  // namespace spikenerf::nerf

namespace spikenerf::nerf {
// Density only (trunk + σ head): what the occupancy grid needs. Returns n raw σ (pre-ReLU).
template <typename S>
VectorX<S> mlp_density(const NetworkT<S>& net, const MatrixX<S>& gx) {
  MatrixX<S> h, prev, tmp;
  for (size_t l = 0; l < net.trunk.size(); ++l) {
    const bool skip = l > 0 && static_cast<int>(l) == net.cfg.d1;
    if (l == 0)
      dense_forward(net.trunk[l], gx, static_cast<const MatrixX<S>*>(nullptr), h);
    else if (skip)
      dense_forward(net.trunk[l], gx, &prev, h);
    else
      dense_forward(net.trunk[l], prev, static_cast<const MatrixX<S>*>(nullptr), h);
    act_inplace(h, net.alpha[l], net.cfg);
    prev.swap(h);
  }
  dense_forward(net.sigma, prev, static_cast<const MatrixX<S>*>(nullptr), tmp);
  return tmp.col(0);
}
}  // namespace spikenerf::nerf
