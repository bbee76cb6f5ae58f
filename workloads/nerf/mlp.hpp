#pragma once
// The MLP forward and its hand-derived backward, templated on the scalar so the trainer runs
// them in float and the gradient check in float64. Batched: every layer is one GEMM over all
// samples of a batch. Concatenated inputs ([γ(x), h] and [feature, γ(d)]) are never copied:
// the layer's weight is split by columns and the two GEMMs are summed.
#include "workloads/nerf/model.hpp"

namespace spikenerf::nerf {

// Activations kept by forward for backward. h[i] is the output of clipped layer i (same order
// as Network::alpha); `feature` is the feature layer's output when it is linear.
template <typename S>
struct MlpCache {
  std::vector<MatrixX<S>> h;
  MatrixX<S> feature;  // used when !cfg.relu_feature
  MatrixX<S> out;      // n × 4: σ pre-ReLU, rgb pre-sigmoid
};

// TCL: min(relu(z), α), Ho & Chang's trainable clipping.
template <typename S>
inline void tcl_inplace(MatrixX<S>& z, S alpha) {
  z = z.array().max(S(0)).min(alpha).matrix();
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

template <typename S>
void mlp_forward(const NetworkT<S>& net, const MatrixX<S>& gx, const MatrixX<S>& gd, MlpCache<S>& c) {
  const int d1 = net.cfg.d1;
  const size_t nt = net.trunk.size();
  c.h.resize(static_cast<size_t>(net.n_hidden()));
  for (size_t l = 0; l < nt; ++l) {
    const bool skip = l > 0 && static_cast<int>(l) == d1;
    if (l == 0)
      dense_forward(net.trunk[l], gx, static_cast<const MatrixX<S>*>(nullptr), c.h[l]);
    else if (skip)
      dense_forward(net.trunk[l], gx, &c.h[l - 1], c.h[l]);
    else
      dense_forward(net.trunk[l], c.h[l - 1], static_cast<const MatrixX<S>*>(nullptr), c.h[l]);
    tcl_inplace(c.h[l], net.alpha[l]);
  }
  const MatrixX<S>& top = c.h[nt - 1];
  const size_t fi = nt;  // index of the feature layer's α when it is clipped
  MatrixX<S>* feat = &c.feature;
  if (net.cfg.relu_feature) feat = &c.h[fi];
  dense_forward(net.feature, top, static_cast<const MatrixX<S>*>(nullptr), *feat);
  if (net.cfg.relu_feature) tcl_inplace(*feat, net.alpha[fi]);
  const size_t vi = net.cfg.relu_feature ? nt + 1 : nt;
  dense_forward(net.view, *feat, &gd, c.h[vi]);
  tcl_inplace(c.h[vi], net.alpha[vi]);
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
  dalpha[vi] += tcl_backward_inplace(s.dv, c.h[vi], net.alpha[vi]);
  // view layer sees [feature, γ(d)]
  dense_grad(g.view, s.dv, feat, &gd);
  s.dfeat.noalias() = s.dv * net.view.W.leftCols(fw);
  if (net.cfg.relu_feature) dalpha[fi] += tcl_backward_inplace(s.dfeat, c.h[fi], net.alpha[fi]);
  dense_grad(g.feature, s.dfeat, top, static_cast<const MatrixX<S>*>(nullptr));
  s.dh.noalias() = s.dfeat * net.feature.W;
  // σ head
  s.dgate = dout.leftCols(1);
  dense_grad(g.sigma, s.dgate, top, static_cast<const MatrixX<S>*>(nullptr));
  s.dh.noalias() += s.dgate * net.sigma.W;
  for (size_t l = nt; l-- > 0;) {
    dalpha[l] += tcl_backward_inplace(s.dh, c.h[l], net.alpha[l]);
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
    tcl_inplace(h, net.alpha[l]);
    prev.swap(h);
  }
  dense_forward(net.sigma, prev, static_cast<const MatrixX<S>*>(nullptr), tmp);
  return tmp.col(0);
}
}  // namespace spikenerf::nerf
