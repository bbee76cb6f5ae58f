#pragma once
// Small hand-made networks for the reference-backend tests.
#include "compiler/ir/snn.hpp"
#include "compiler/passes/calibrate.hpp"
#include "sim/backend.hpp"
#include "workloads/nerf/model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace spikenerf::testing {

inline ir::SnnSegment in_seg(int begin, int n) { return {ir::SegSource::INPUT, 0, begin, n, "test"}; }
inline ir::SnnSegment layer_seg(int layer, int begin, int n) { return {ir::SegSource::LAYER, layer, begin, n, "test"}; }

inline ir::SnnLayer layer(std::string name, ir::SnnLayerKind kind, int n_out, std::vector<ir::SnnSegment> src) {
  ir::SnnLayer L;
  L.name = std::move(name);
  L.kind = kind;
  L.n_out = n_out;
  L.src = std::move(src);
  L.W = ir::MatrixXd::Zero(L.fan_in(), n_out);
  L.b = Eigen::VectorXd::Zero(n_out);
  return L;
}

inline ir::SnnModel model_of(ir::SnnNetwork n, int T, int t_temp, const std::string& coding) {
  ir::SnnModel m;
  m.nets.push_back(std::move(n));
  m.T = T;
  m.t_temp = t_temp;
  m.coding = coding;
  m.seed = 7;
  return m;
}

// One ray of `inputs.size() / n_inputs` samples.
inline sim::SampleBatch batch_of(int n_inputs, const std::vector<float>& inputs, std::vector<float> delta,
                                 int n_rays = 1) {
  sim::SampleBatch b;
  b.n_inputs = n_inputs;
  b.inputs = inputs;
  const int ns = static_cast<int>(inputs.size()) / n_inputs;
  b.n_rays = n_rays;
  b.samples_per_ray = ns / n_rays;
  b.delta = delta.empty() ? std::vector<float>(static_cast<size_t>(ns), 0.01f) : std::move(delta);
  for (int i = 0; i < ns; ++i) b.sample_id.push_back(static_cast<uint32_t>(1000 + i));
  return b;
}

// A NeRF of Fig. 2's shape, small: width w (default 4), d1 = 2 (stage 1), d2 = 1 (stage 2 with
// γ(x) re-inserted), view layer 3 wide, PE with L = 1 (γ(x): 9 inputs, γ(d): 9 inputs).
inline nerf::Network small_nerf(bool relu_feature, uint32_t seed, int w = 4) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-0.5f, 0.5f);
  auto dense = [&](int out, int in) {
    nerf::Dense d;
    d.W.resize(out, in);
    d.b.resize(out);
    for (Eigen::Index i = 0; i < d.W.size(); ++i) d.W.data()[i] = U(rng);
    for (Eigen::Index i = 0; i < d.b.size(); ++i) d.b(i) = 0.2f + 0.5f * U(rng);
    return d;
  };
  nerf::Network n;
  n.cfg.width = w;
  n.cfg.d1 = 2;
  n.cfg.d2 = 1;
  n.cfg.view_width = 3;
  n.cfg.relu_feature = relu_feature;
  n.trunk = {dense(w, 9), dense(w, w), dense(w, 9 + w)};
  n.sigma = dense(1, w);
  n.feature = dense(w, w);
  n.view = dense(3, w + 9);
  n.rgb = dense(3, 3);
  n.alpha = {50.f, 50.f, 50.f, 50.f};
  if (relu_feature) n.alpha.push_back(50.f);
  return n;
}

inline nerf::PEConfig small_pe() {
  nerf::PEConfig pe;
  pe.lx = 1;
  pe.ld = 1;
  return pe;
}

// Encoded inputs of small_pe(): x_id in [−1.5, 1.5] (exceeds 1), d_id a unit vector, sin/cos of them.
inline Eigen::MatrixXd inputs(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  Eigen::MatrixXd m(n, 18);
  for (int s = 0; s < n; ++s) {
    double x[3], d[3], nd = 0;
    for (int i = 0; i < 3; ++i) {
      x[i] = U(rng);
      d[i] = U(rng);
      nd += d[i] * d[i];
    }
    for (int i = 0; i < 3; ++i) d[i] /= std::sqrt(nd);
    for (int g = 0; g < 2; ++g) {
      const double* p = g == 0 ? x : d;
      const int o = 9 * g;
      for (int i = 0; i < 3; ++i) {
        m(s, o + i) = p[i];
        m(s, o + 3 + i) = std::sin(p[i]);
        m(s, o + 6 + i) = std::cos(p[i]);
      }
    }
  }
  return m;
}

// small_nerf(width) as a QCFS model with L levels, λ_l at the 90th percentile of the layer's
// positive ReLU activations on `x` (some units saturate).
inline nerf::Model qcfs_small(int L, int width, const Eigen::MatrixXd& x, bool relu_feature = false) {
  nerf::Model model;
  model.pe = small_pe();
  model.coarse = small_nerf(relu_feature, 11, width);
  model.coarse.cfg.levels = L;
  auto relu = model.coarse;
  relu.cfg.levels = 0;
  const auto gr = passes::ann_graph(relu, model.pe, "coarse");
  const auto a = passes::ann_forward(gr, x);
  int hl = 0;
  for (size_t l = 0; l < a.size(); ++l) {
    if (gr.net.layers[l].kind != ir::SnnLayerKind::IF) continue;
    std::vector<double> pos;
    for (Eigen::Index i = 0; i < a[l].size(); ++i)
      if (a[l].data()[i] > 0) pos.push_back(a[l].data()[i]);
    std::sort(pos.begin(), pos.end());
    model.coarse.alpha[static_cast<size_t>(hl++)] = static_cast<float>(pos.empty() ? 1.0 : pos[pos.size() * 9 / 10]);
  }
  return model;
}

// 1 input → IF (W = 1) → OUT (W = 1, all four outputs): the output is λ·(spike count)/T.
inline passes::AnnGraph one_if_neuron() {
  passes::AnnGraph g;
  g.net.n_inputs = 1;
  g.net.groups = {{"gx", 0, 1, 1.0}};
  auto h = layer("h", ir::SnnLayerKind::IF, 1, {in_seg(0, 1)});
  h.W(0, 0) = 1;
  auto o = layer("out", ir::SnnLayerKind::OUT, 4, {layer_seg(0, 0, 1)});
  o.W.setOnes();
  g.net.layers = {h, o};
  g.net.out = {1, 0, 1, 1};
  g.alpha = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  return g;
}

}  // namespace spikenerf::testing
