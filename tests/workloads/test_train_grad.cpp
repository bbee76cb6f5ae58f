// Acceptance 1: the hand-derived backward (MLP, TCL, σ ReLU / rgb sigmoid heads, log-space
// compositing, α regularisation) against central finite differences in float64.
#include "workloads/nerf/mlp.hpp"
#include "workloads/nerf/render.hpp"
#include "workloads/train/loss.hpp"
#include "workloads/train/snn_forward.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <random>

using namespace spikenerf;
using nerf::MatrixX;
using Net = nerf::NetworkT<double>;

namespace {

struct Problem {
  nerf::SampleSet s;
  MatrixX<double> gx, gd;
  std::vector<float> gt;
};

Problem make_problem(const nerf::PEConfig& pe, int n_rays, int n_samples, uint64_t seed) {
  Problem p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f), c(0.f, 1.f);
  std::vector<float> o, d, t(static_cast<size_t>(n_samples));
  for (int r = 0; r < n_rays; ++r) {
    for (int k = 0; k < 3; ++k) {
      o.push_back(0.3f * u(rng));
      d.push_back(u(rng));
      p.gt.push_back(c(rng));
    }
    o.back() += 4.f;  // look from +z
    d.back() = -1.f;
    // ray-dependent sample count (packed sets of different lengths, one empty ray)
    const int k = r == 1 ? 0 : n_samples - r % 3;
    nerf::coarse_t(2.f, 6.f, k, true, seed, static_cast<uint64_t>(r), t.data());
    nerf::append_ray(p.s, &o[3 * r], &d[3 * r], t.data(), k, 2.f, 6.f, nullptr);
  }
  nerf::MatrixXf gx, gd;
  nerf::encode_samples(p.s, o.data(), d.data(), pe, gx, gd);
  p.gx = gx.cast<double>();
  p.gd = gd.cast<double>();
  return p;
}

// Tandem learning (workloads/train/snn_forward.hpp): the analytic gradient is render_loss with
// the SNN forward; the function it is the exact gradient of is the QCFS surrogate with the SNN's
// residual frozen in rate units (tandem_offsets), on the SNN's decoded inputs.
struct Tandem {
  train::SnnForwardSpec spec;
  std::vector<MatrixX<double>> offsets;
  MatrixX<double> gx_dec, gd_dec;
};

double loss_of(const Net& n, const Problem& p, double reg, Net* g, const Tandem* td = nullptr) {
  train::LossWork<double> wk;
  const double scale = 1.0 / (3.0 * p.s.n_rays);
  double l;
  if (td && g) {
    l = train::render_loss(n, p.s, p.gx, p.gd, p.gt.data(), true, scale, g, &g->alpha, wk, &td->spec);
  } else if (td) {
    wk.rate_offset = &td->offsets;
    l = train::render_loss(n, p.s, td->gx_dec, td->gd_dec, p.gt.data(), true, scale, g, static_cast<std::vector<double>*>(nullptr), wk);
  } else {
    l = train::render_loss(n, p.s, p.gx, p.gd, p.gt.data(), true, scale, g, g ? &g->alpha : nullptr, wk);
  }
  l += train::alpha_reg_loss(n.alpha, reg, g ? &g->alpha : nullptr);
  return l;
}

// levels > 0: QCFS with L = levels on the straight-through surrogate (floor → identity), whose
// exact gradient the STE backward must be; the FD runs on that surrogate.
// tandem_T > 0 (needs levels > 0): the tandem backward at the SNN of T steps against the
// finite differences of its frozen-residual surrogate.
void check_network(bool relu_feature, uint64_t seed, int levels = 0, int tandem_T = 0) {
  nerf::PEConfig pe;
  pe.lx = 3;
  pe.ld = 2;
  nerf::MlpConfig cfg;
  cfg.width = 12;
  cfg.d1 = 2;
  cfg.d2 = 2;
  cfg.view_width = 8;
  cfg.relu_feature = relu_feature;
  Net net = nerf::make_network(cfg, pe, 600.f, seed).cast<double>();
  // Push σ up so that rays are neither empty nor saturated, and pick α so that a good share
  // of activations is clipped (otherwise the TCL gradient is never exercised).
  net.sigma.b[0] = 1.5;
  const Problem p = make_problem(pe, 6, 24, seed + 7);
  for (size_t l = 0; l < net.alpha.size(); ++l) {
    // α_l ≈ the 70th percentile of layer l's positive activations, layer by layer
    nerf::MlpCache<double> c;
    nerf::mlp_forward(net, p.gx, p.gd, c);
    std::vector<double> pos;
    for (Eigen::Index i = 0; i < c.h[l].size(); ++i)
      if (c.h[l].data()[i] > 0) pos.push_back(c.h[l].data()[i]);
    ASSERT_GT(pos.size(), 4u);
    std::sort(pos.begin(), pos.end());
    const size_t k = pos.size() * 7 / 10;  // between two activations: none sits on the kink
    net.alpha[l] = 0.5 * (pos[k] + pos[k + 1]);
  }
  net.cfg.levels = levels;
  net.cfg.ste_surrogate = levels > 0;
  const double reg = 1e-3;  // small, so the loss part of dL/dα is not swamped by the regulariser

  // how many activations are clipped, passed, zero: each must occur
  {
    nerf::MlpCache<double> c;
    nerf::mlp_forward(net, p.gx, p.gd, c);
    for (size_t l = 0; l < c.h.size(); ++l) {
      const auto& h = c.h[l];
      const long clipped = (h.array() >= net.alpha[l]).count();
      const long zero = (h.array() <= 0).count();
      ASSERT_GT(clipped, 0) << "layer " << l << " never clips: the TCL gradient would be untested";
      ASSERT_LT(clipped + zero, h.size()) << "layer " << l << " has no pass-through units";
    }
  }

  std::optional<Tandem> td;
  if (tandem_T > 0) {
    td.emplace();
    td->spec.T = tandem_T;
    train::input_lambdas(pe, p.gx.cast<float>(), p.gd.cast<float>(), td->spec);
    nerf::MlpCache<double> c;
    train::snn_forward(net, p.gx, p.gd, td->spec, c, td->gx_dec, td->gd_dec);
    td->offsets = train::tandem_offsets(net, c);
    double moved = 0;  // the SNN is not the ANN: the residual is not zero
    for (const auto& o : td->offsets) moved = std::max(moved, o.cwiseAbs().maxCoeff());
    EXPECT_GT(moved, 1.0 / levels) << "the SNN equals the QCFS surrogate: the tandem path would be untested";
  }
  Net g = nerf::zeros_like(net);
  const double l0 = loss_of(net, p, reg, &g, td ? &*td : nullptr);
  // The surrogate is anchored at the SNN: at θ0 its loss is the SNN's.
  if (td) {
    EXPECT_NEAR(loss_of(net, p, reg, nullptr, &*td), l0, 1e-12 * std::max(1.0, l0));
  }

  const double eps = 1e-6;
  // Per parameter group: the norm-wise relative error ||g_fd − g|| / ||g_fd|| over the checked
  // entries must be ≤ 1e-4. Each entry must also agree to 1e-3 relative, with a floor at 1e-2
  // of the group's largest gradient (entries far below that are at the loss's float64
  // roundoff / eps ≈ 1e-11).
  struct Group {
    double diff2 = 0, num2 = 0;
    int n = 0;
  };
  std::map<std::string, Group> groups;
  double floor = 0;
  auto check = [&](double& x, double analytic, const std::string& group, const std::string& what) {
    const double x0 = x;
    x = x0 + eps;
    const double lp = loss_of(net, p, reg, nullptr, td ? &*td : nullptr);
    x = x0 - eps;
    const double lm = loss_of(net, p, reg, nullptr, td ? &*td : nullptr);
    x = x0;
    const double num = (lp - lm) / (2 * eps);
    auto& gr = groups[group];
    gr.diff2 += (num - analytic) * (num - analytic);
    gr.num2 += num * num;
    gr.n++;
    const double rel = std::abs(num - analytic) / std::max(floor, std::max(std::abs(num), std::abs(analytic)));
    EXPECT_LE(rel, 1e-3) << what << ": analytic " << analytic << " numeric " << num << " (seed " << seed << ")";
  };
  auto layers = net.layers();
  auto glayers = g.layers();
  const char* names[] = {"sigma", "feature", "view", "rgb"};
  std::mt19937_64 pick(seed);
  for (size_t li = 0; li < layers.size(); ++li) {
    const std::string name = li < net.trunk.size() ? "trunk." + std::to_string(li) : names[li - net.trunk.size()];
    auto& W = layers[li]->W;
    auto& b = layers[li]->b;
    // every bias, and 32 weights per layer (all of them for small layers)
    double gmax = 0;
    for (Eigen::Index i = 0; i < W.size(); ++i) gmax = std::max(gmax, std::abs(glayers[li]->W.data()[i]));
    for (Eigen::Index i = 0; i < b.size(); ++i) gmax = std::max(gmax, std::abs(glayers[li]->b[i]));
    EXPECT_GT(gmax, 1e-9) << name << " has an all-zero gradient";
    floor = 1e-2 * gmax;
    for (Eigen::Index i = 0; i < b.size(); ++i)
      check(b[i], glayers[li]->b[i], name + ".bias", name + ".bias[" + std::to_string(i) + "]");
    const Eigen::Index nw = std::min<Eigen::Index>(32, W.size());
    for (Eigen::Index k = 0; k < nw; ++k) {
      const Eigen::Index i = W.size() <= 32 ? k : static_cast<Eigen::Index>(pick() % static_cast<uint64_t>(W.size()));
      check(W.data()[i], glayers[li]->W.data()[i], name + ".weight", name + ".weight[" + std::to_string(i) + "]");
    }
  }
  floor = 0;
  for (size_t i = 0; i < net.alpha.size(); ++i) {
    // the TCL gradient without the regulariser must be non-zero too
    EXPECT_NE(g.alpha[i], 2 * reg * net.alpha[i]) << "alpha " << i << " gets no gradient from the loss";
    check(net.alpha[i], g.alpha[i], "alpha", "alpha[" + std::to_string(i) + "]");
  }
  const size_t n_groups = 2 * layers.size() + 1;
  EXPECT_EQ(groups.size(), n_groups);
  for (const auto& [name, gr] : groups) {
    const double rel = std::sqrt(gr.diff2 / gr.num2);
    EXPECT_LE(rel, 1e-4) << "group " << name << " (" << gr.n << " entries): norm-wise relative error " << rel;
  }
}

}  // namespace

TEST(TrainGrad, FiniteDifferencesMatchEveryParameterGroup) { check_network(false, 1); }
TEST(TrainGrad, FiniteDifferencesWithReluFeature) { check_network(true, 2); }
TEST(TrainGrad, QcfsStraightThroughMatchesFiniteDifferencesOfTheSurrogate) { check_network(false, 3, 4); }
TEST(TrainGrad, QcfsStraightThroughWithReluFeature) { check_network(true, 4, 2); }

TEST(TrainGrad, TandemBackwardMatchesFiniteDifferencesOfTheFrozenResidualSurrogate) { check_network(false, 5, 4, 8); }
TEST(TrainGrad, TandemBackwardWithReluFeature) { check_network(true, 6, 4, 8); }

TEST(TrainGrad, QcfsForwardIsTheStaircase) {
  // h = (λ/L)·clip(floor(z·L/λ + ½), 0, L) at points away from the steps: level k covers
  // z ∈ [(k − ½)λ/L, (k + ½)λ/L).
  nerf::MatrixX<double> z(1, 7);
  const double lam = 2.0;  // L = 4: steps of 0.5, edges at 0.25, 0.75, ...
  z << -1.0, 0.2, 0.3, 0.74, 1.3, 1.8, 9.0;
  nerf::MlpConfig cfg;
  cfg.levels = 4;
  nerf::act_inplace(z, lam, cfg);
  const double want[7] = {0.0, 0.0, 0.5, 0.5, 1.5, 2.0, 2.0};
  for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(z(0, i), want[i]) << "entry " << i;
}

TEST(TrainGrad, CompositeBackwardMatchesFiniteDifferencesIncludingSaturation) {
  // One ray with a huge σ in the middle: samples behind it get (numerically) zero gradient.
  const int n = 5;
  std::vector<double> sig{0.3, 2.0, 1e6, 0.7, 0.0}, col{0.1, 0.2, 0.3, 0.9, 0.8, 0.7, 0.5, 0.5, 0.5, 0.2, 0.4, 0.6, 1, 0, 0},
      dl{0.1, 0.2, 0.3, 0.4, 0.5};
  const double bg[3] = {1, 1, 1}, dC[3] = {0.3, -0.2, 0.5};
  std::vector<double> ds(n), dc(3 * n);
  nerf::composite_backward(sig.data(), col.data(), dl.data(), n, bg, dC, ds.data(), dc.data());
  auto L = [&](const std::vector<double>& s, const std::vector<double>& c) {
    double C[3];
    nerf::composite(s.data(), c.data(), dl.data(), n, bg, C, static_cast<double*>(nullptr), static_cast<double*>(nullptr));
    return dC[0] * C[0] + dC[1] * C[1] + dC[2] * C[2];
  };
  for (int i = 0; i < n; ++i) {
    if (i == 2 || sig[static_cast<size_t>(i)] == 0) continue;  // kink at σ = 0; σ = 1e6 is flat
    auto sp = sig, sm = sig;
    sp[static_cast<size_t>(i)] += 1e-6;
    sm[static_cast<size_t>(i)] -= 1e-6;
    EXPECT_NEAR(ds[static_cast<size_t>(i)], (L(sp, col) - L(sm, col)) / 2e-6, 1e-8) << "sigma " << i;
  }
  for (int i = 0; i < 3 * n; ++i) {
    auto cp = col, cm = col;
    cp[static_cast<size_t>(i)] += 1e-6;
    cm[static_cast<size_t>(i)] -= 1e-6;
    EXPECT_NEAR(dc[static_cast<size_t>(i)], (L(sig, cp) - L(sig, cm)) / 2e-6, 1e-8) << "rgb " << i;
  }
  EXPECT_EQ(ds[3], 0.0);  // behind the wall
  EXPECT_NEAR(ds[2], 0.0, 1e-12);
}
