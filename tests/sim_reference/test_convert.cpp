// Calibration and conversion (Eqs. 13, 15, 18, 19, 20 generalised to λ_g), the feature-layer
// fold, and the SNN file.
#include "compiler/ir/snn.hpp"
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/reference/reference_backend.hpp"
#include "tests/sim_reference/helpers.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/safetensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <filesystem>
#include <limits>
#include <random>

#include <unistd.h>

using namespace spikenerf;
using namespace spikenerf::testing;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The test's own forward of the unfolded NeRF (nerf-pytorch order), float64.
Eigen::MatrixXd direct_forward(const nerf::Network& n, const Eigen::MatrixXd& in) {
  auto lin = [](const nerf::Dense& d, const Eigen::MatrixXd& x) {
    Eigen::MatrixXd y = x * d.W.cast<double>().transpose();
    y.rowwise() += d.b.cast<double>().transpose();
    return y;
  };
  auto act = [](Eigen::MatrixXd y, double a) { return Eigen::MatrixXd(y.array().max(0.0).min(a)); };
  const Eigen::MatrixXd gx = in.leftCols(9), gd = in.rightCols(9);
  Eigen::MatrixXd h = act(lin(n.trunk[0], gx), n.alpha[0]);
  h = act(lin(n.trunk[1], h), n.alpha[1]);
  Eigen::MatrixXd cat(in.rows(), 13);
  cat << gx, h;
  h = act(lin(n.trunk[2], cat), n.alpha[2]);
  Eigen::MatrixXd out(in.rows(), 4);
  out.col(0) = lin(n.sigma, h).col(0);
  Eigen::MatrixXd f = lin(n.feature, h);
  if (n.cfg.relu_feature) f = act(f, n.alpha[3]);
  Eigen::MatrixXd cv(in.rows(), 13);
  cv << f, gd;
  const Eigen::MatrixXd v = act(lin(n.view, cv), n.alpha.back());
  out.rightCols(3) = lin(n.rgb, v);
  return out;
}

Eigen::MatrixXd graph_out(const passes::AnnGraph& g, const Eigen::MatrixXd& in) {
  const auto a = passes::ann_forward(g, in);
  Eigen::MatrixXd out(in.rows(), 4);
  out.col(0) = a[static_cast<size_t>(g.net.out.sigma_layer)].col(g.net.out.sigma_neuron);
  out.rightCols(3) = a[static_cast<size_t>(g.net.out.rgb_layer)].middleCols(g.net.out.rgb_neuron, 3);
  return out;
}

}  // namespace

TEST(AnnGraph, FoldOfTheFeatureLayerIsExact) {
  const auto net = small_nerf(false, 1);
  const auto g = passes::ann_graph(net, small_pe(), "coarse");
  EXPECT_TRUE(g.folded_feature);
  ASSERT_EQ(g.net.layers.size(), 6u);  // trunk0..2, sigma, view (folded), rgb
  EXPECT_EQ(g.net.layers[4].name, "coarse.view");
  EXPECT_EQ(g.net.layers[4].fan_in(), 4 + 9);  // top trunk layer + γ(d): the feature layer is gone
  const auto x = inputs(64, 2);
  EXPECT_LT((graph_out(g, x) - direct_forward(net, x)).cwiseAbs().maxCoeff(), 1e-9);
  // Op counts: the fold removes W×W MACs and adds nothing (view_width × W block is reused).
  EXPECT_EQ(passes::ann_macs_per_sample(net), 36u + 16 + 52 + 4 + 16 + 39 + 9);
  EXPECT_EQ(passes::graph_macs_per_sample(g.net), 36u + 16 + 52 + 4 + 12 + 27 + 9);
}

TEST(AnnGraph, ReluFeatureIsAnOrdinaryLayer) {
  const auto net = small_nerf(true, 3);
  const auto g = passes::ann_graph(net, small_pe(), "fine");
  EXPECT_FALSE(g.folded_feature);
  ASSERT_EQ(g.net.layers.size(), 7u);
  EXPECT_EQ(g.net.layers[4].name, "fine.feature");
  EXPECT_EQ(g.net.layers[4].kind, ir::SnnLayerKind::IF);
  const auto x = inputs(64, 4);
  EXPECT_LT((graph_out(g, x) - direct_forward(net, x)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Convert, EveryBlockGetsItsRule) {
  const auto net = small_nerf(false, 5);
  const auto g = passes::ann_graph(net, small_pe(), "coarse");
  const auto x = inputs(200, 6);
  const auto cal = passes::calibrate(g, x, passes::LambdaMethod::MAX, 256);
  // λ_g: identity groups take max |x| (x_id exceeds 1), sin/cos groups exactly 1.
  ASSERT_EQ(cal.groups.size(), 4u);
  EXPECT_EQ(cal.groups[0].name, "x_id");
  EXPECT_GT(cal.groups[0].lambda, 1.0);
  EXPECT_DOUBLE_EQ(cal.groups[0].lambda, x.leftCols(3).cwiseAbs().maxCoeff());
  EXPECT_DOUBLE_EQ(cal.groups[1].lambda, 1.0);
  EXPECT_DOUBLE_EQ(cal.groups[2].lambda, x.middleCols(9, 3).cwiseAbs().maxCoeff());
  EXPECT_DOUBLE_EQ(cal.groups[3].lambda, 1.0);
  // λ_l = max activation.
  const auto act = passes::ann_forward(g, x);
  for (size_t l : {0u, 1u, 2u, 4u}) EXPECT_DOUBLE_EQ(cal.layers[l].lambda, act[l].maxCoeff()) << l;

  for (const bool custom : {true, false}) {
    const auto s = passes::convert_network(g, cal, custom);
    const double l0 = s.layers[0].lambda, l1 = s.layers[1].lambda, l2 = s.layers[2].lambda, lv = s.layers[4].lambda;
    const double gxi = s.groups[0].lambda, gdi = s.groups[2].lambda;
    // Expected scale of every block, layer by layer, in segment order.
    const std::vector<std::vector<double>> want = {
        {gxi / l0, 1 / l0},                                    // trunk0 ← x_id, x_pe: Eq. 18
        {l0 / l1},                                             // trunk1 ← trunk0: Eq. 13
        {custom ? gxi / l2 : l1 / l2, custom ? 1 / l2 : l1 / l2, l1 / l2},  // trunk2: Eq. 20, 20, 19
        {l2},                                                  // sigma ← trunk2: Eq. 15
        {l2 / lv, custom ? gdi / lv : l2 / lv, custom ? 1 / lv : l2 / lv},  // view: Eq. 19, 20, 20
        {lv}};                                                 // rgb ← view: Eq. 15
    const std::vector<std::vector<std::string>> eq = {{"Eq.18", "Eq.18"}, {"Eq.13"},
                                                      {custom ? "Eq.20" : "no-custom-norm", custom ? "Eq.20" : "no-custom-norm", "Eq.19"},
                                                      {"Eq.15"},
                                                      {"Eq.19", custom ? "Eq.20" : "no-custom-norm", custom ? "Eq.20" : "no-custom-norm"},
                                                      {"Eq.15"}};
    for (size_t l = 0; l < s.layers.size(); ++l) {
      const auto& S = s.layers[l];
      const auto& A = g.net.layers[l];
      ASSERT_EQ(S.src.size(), want[l].size()) << l;
      int row = 0;
      for (size_t k = 0; k < S.src.size(); ++k) {
        const auto n = S.src[k].n;
        EXPECT_LT((S.W.middleRows(row, n) - A.W.middleRows(row, n) * want[l][k]).cwiseAbs().maxCoeff(), 1e-12)
            << S.name << " segment " << k;
        EXPECT_EQ(S.src[k].rule.rfind(eq[l][k], 0), 0u) << S.name << " segment " << k << ": " << S.src[k].rule;
        row += n;
      }
      const double bs = S.kind == ir::SnnLayerKind::IF ? 1 / S.lambda : 1.0;  // b/λ_l; Eq. 15: b unchanged
      EXPECT_LT((S.b - A.b * bs).cwiseAbs().maxCoeff(), 1e-12) << S.name;
    }
  }
}

TEST(Convert, ConvertedNerfMatchesTheAnnAndTheAblationDoesNot) {
  // The whole Fig. 2 structure through the reference SNN (deterministic coding, T = 2048):
  // with the customised normalisation the outputs follow the ANN; without it the inserted γ(x)
  // and γ(d) are mis-scaled and the error is far larger.
  const auto net = small_nerf(false, 7);
  const auto g = passes::ann_graph(net, small_pe(), "coarse");
  const auto x = inputs(32, 8);
  const auto cal = passes::calibrate(g, x, passes::LambdaMethod::MAX, 2048);
  const auto f = graph_out(g, x);
  std::vector<float> xf;
  for (int s = 0; s < x.rows(); ++s)
    for (int i = 0; i < 18; ++i) xf.push_back(static_cast<float>(x(s, i)));
  double err[2] = {0, 0};
  for (const bool custom : {true, false}) {
    sim::ReferenceBackend be(model_of(passes::convert_network(g, cal, custom), 2048, 2048, "deterministic"));
    const auto r = be.run(batch_of(18, xf, {}, 32));
    for (int s = 0; s < 32; ++s)
      for (int o = 0; o < 4; ++o)
        err[custom ? 0 : 1] = std::max(err[custom ? 0 : 1], std::fabs(r.values[static_cast<size_t>(s * 4 + o)] - f(s, o)));
  }
  EXPECT_LT(err[0], 0.05);
  EXPECT_GT(err[1], 5 * err[0]);
}

TEST(Calibrate, ActivationAboveLambdaSaturatesAtRateOne) {
  // 1 input → IF (W = 1) → OUT (W = 1), λ = max over x ∈ [0, 0.5] = 0.5.
  const auto g = one_if_neuron();
  Eigen::MatrixXd x(51, 1);
  for (int i = 0; i <= 50; ++i) x(i, 0) = 0.01 * i;
  const auto cal = passes::calibrate(g, x, passes::LambdaMethod::MAX, 256);
  EXPECT_DOUBLE_EQ(cal.layers[0].lambda, 0.5);
  EXPECT_EQ(cal.layers[0].frac_saturated, 0.0);
  const auto s = passes::convert_network(g, cal, true);
  // x = 0.9 > λ: the neuron gets 1.8 V_th per step on average, fires at most once per step, so
  // the output is λ·rate ≤ λ = 0.5 instead of the ANN's 0.9.
  const int T = 256;
  sim::ReferenceBackend be(model_of(s, T, T, "deterministic"));
  const auto r = be.run(batch_of(1, {0.9f, 0.25f}, {}, 2));
  EXPECT_LE(r.values[0], 0.5);
  EXPECT_GE(r.values[0], 0.5 * (T - 2) / T);
  EXPECT_NEAR(r.values[4], 0.25, 2.0 / T);  // below λ it is exact to O(1/T)
  // p99.9 on data with one outlier puts λ below the outlier and reports it as saturated.
  Eigen::MatrixXd y = Eigen::MatrixXd::Constant(2000, 1, 0.2);
  y(0, 0) = 1.0;
  const auto c2 = passes::calibrate(g, y, passes::LambdaMethod::P99_9, 256);
  EXPECT_DOUBLE_EQ(c2.layers[0].lambda, 0.2);
  EXPECT_DOUBLE_EQ(c2.layers[0].frac_saturated, 1.0 / 2000);
  EXPECT_DOUBLE_EQ(c2.layers[0].max, 1.0);
}

TEST(Calibrate, DeepLayerBelowOneOverTFiresNothingAndIsReported) {
  // TCL λ = α = 1000 on a layer whose activations are ≤ 0.5: f/λ ≤ 5e−4 < 1/256.
  passes::AnnGraph g;
  g.net.n_inputs = 1;
  g.net.groups = {{"gx", 0, 1, 1.0}};
  auto h1 = layer("h1", ir::SnnLayerKind::IF, 1, {in_seg(0, 1)});
  h1.W(0, 0) = 1;
  auto h2 = layer("h2", ir::SnnLayerKind::IF, 1, {layer_seg(0, 0, 1)});
  h2.W(0, 0) = 0.5;
  auto o = layer("out", ir::SnnLayerKind::OUT, 4, {layer_seg(1, 0, 1)});
  o.W.setOnes();
  g.net.layers = {h1, h2, o};
  g.net.out = {2, 0, 2, 1};
  g.alpha = {1.0, 1000.0, kInf};
  Eigen::MatrixXd x(11, 1);
  for (int i = 0; i <= 10; ++i) x(i, 0) = 0.1 * i;
  const auto cal = passes::calibrate(g, x, passes::LambdaMethod::TCL, 256);
  EXPECT_FALSE(cal.layers[0].silent_at_T);
  EXPECT_TRUE(cal.layers[1].silent_at_T);
  EXPECT_DOUBLE_EQ(cal.layers[1].lambda, 1000.0);
  EXPECT_GT(cal.layers[1].frac_sub_step, 0.8);
  const auto j = passes::to_json(cal);
  EXPECT_TRUE(j["layers"][1]["silent_at_T"].get<bool>());
  sim::ReferenceBackend be(model_of(passes::convert_network(g, cal, true), 256, 256, "deterministic"));
  std::vector<float> xf;
  for (int i = 0; i <= 10; ++i) xf.push_back(static_cast<float>(x(i, 0)));
  const auto r = be.run(batch_of(1, xf, {}, 11));
  EXPECT_GT(r.counters.spikes_per_layer[0], 0u);
  EXPECT_EQ(r.counters.spikes_per_layer[1], 0u);
  EXPECT_EQ(r.values[4 * 10], 0.0);  // the ANN says 0.5
}

namespace {
struct TempDir {
  std::filesystem::path p;
  TempDir() {
    p = std::filesystem::temp_directory_path() / ("snn_test_" + std::to_string(::getpid()) + "_" +
                                                  std::to_string(reinterpret_cast<uintptr_t>(this)));
    std::filesystem::create_directories(p);
  }
  ~TempDir() { std::filesystem::remove_all(p); }
  std::string file(const std::string& n) const { return (p / n).string(); }
};

ir::SnnModel small_model() {
  const auto net = small_nerf(false, 9);
  nerf::Model m;
  m.preset = "test";
  m.pe = small_pe();
  m.coarse = net;
  m.fine = small_nerf(true, 10);
  m.n_fine = 8;
  passes::ConvertSpec spec;
  spec.T = 128;
  spec.t_temp = 40;
  spec.coding = "deterministic";
  spec.seed = 99;
  const auto x = inputs(50, 11);
  return passes::convert(m, {x, x}, spec);
}

void expect_throws_with(const std::function<void()>& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "expected an Error containing '" << what << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(SnnFile, RoundTrip) {
  TempDir d;
  const auto m = small_model();
  ir::save_snn(d.file("m.snn"), m);
  const auto r = ir::load_snn(d.file("m.snn"));
  EXPECT_EQ(r.T, 128);
  EXPECT_EQ(r.t_temp, 40);
  EXPECT_EQ(r.coding, "deterministic");
  EXPECT_EQ(r.seed, 99u);
  EXPECT_EQ(r.tau, m.tau);
  EXPECT_EQ(r.meta, m.meta);
  ASSERT_EQ(r.nets.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const auto &a = m.nets[k], &b = r.nets[k];
    ASSERT_EQ(a.layers.size(), b.layers.size());
    EXPECT_EQ(a.n_inputs, b.n_inputs);
    for (size_t g = 0; g < a.groups.size(); ++g) EXPECT_EQ(a.groups[g].lambda, b.groups[g].lambda);
    for (size_t l = 0; l < a.layers.size(); ++l) {
      EXPECT_EQ(a.layers[l].name, b.layers[l].name);
      EXPECT_EQ(a.layers[l].lambda, b.layers[l].lambda);
      EXPECT_EQ(a.layers[l].W, b.layers[l].W);
      EXPECT_EQ(a.layers[l].b, b.layers[l].b);
      for (size_t s = 0; s < a.layers[l].src.size(); ++s) EXPECT_EQ(a.layers[l].src[s].rule, b.layers[l].src[s].rule);
    }
  }
  EXPECT_EQ(r.meta["calibration"][0]["method"], "max");
  EXPECT_EQ(r.meta["relu_feature"], false);
}

TEST(SnnFile, RejectsNanAndBadShapes) {
  TempDir d;
  const auto m = small_model();
  ir::save_snn(d.file("m.snn"), m);
  const auto good = safetensors::read(d.file("m.snn"));

  auto nan = good;
  auto& W = nan.tensors.at("net0.layer1.W");
  const double q = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(W.data.data() + 8 * 3, &q, 8);
  safetensors::write(d.file("nan.snn"), nan);
  expect_throws_with([&] { ir::load_snn(d.file("nan.snn")); }, "net0.layer1.W: element 3 is not finite");

  auto shape = good;
  shape.tensors["net0.layer2.b"] = safetensors::Tensor::from_f64({3}, {1, 2, 3});
  safetensors::write(d.file("shape.snn"), shape);
  expect_throws_with([&] { ir::load_snn(d.file("shape.snn")); }, "net0.layer2.b: shape [3]");

  auto meta = good;
  auto j = nlohmann::json::parse(meta.metadata.at("snn"));
  j["nets"][0]["layers"][1]["n_out"] = 5;
  meta.metadata["snn"] = j.dump();
  safetensors::write(d.file("meta.snn"), meta);
  expect_throws_with([&] { ir::load_snn(d.file("meta.snn")); }, "shape");

  auto ver = good;
  ver.metadata["version"] = "2";
  safetensors::write(d.file("ver.snn"), ver);
  expect_throws_with([&] { ir::load_snn(d.file("ver.snn")); }, "version");

  auto tt = good;
  auto j2 = nlohmann::json::parse(tt.metadata.at("snn"));
  j2["t_temp"] = 500;
  tt.metadata["snn"] = j2.dump();
  safetensors::write(d.file("tt.snn"), tt);
  expect_throws_with([&] { ir::load_snn(d.file("tt.snn")); }, "t_temp = 500");

  auto bad = m;
  bad.nets[0].layers[0].b(0) = q;
  expect_throws_with([&] { ir::save_snn(d.file("x.snn"), bad); }, "b has a non-finite entry");
  EXPECT_FALSE(std::filesystem::exists(d.file("x.snn")));
  auto seg = m;
  seg.nets[0].layers[1].src[0].layer = 3;  // a later layer
  expect_throws_with([&] { ir::verify(seg.nets[0], "t"); }, "expected an earlier layer");
}

TEST(AnnGraph, MatchesNerfForwardOfTheTrainer) {
  // The IR layout (segment order, fold, TCL clip) must compute exactly what nerf::forward does.
  for (const bool relu_feature : {false, true}) {
    auto cfg = nerf::preset("tiny");
    cfg.relu_feature = relu_feature;
    const nerf::PEConfig pe;
    const auto net = nerf::make_network(cfg, pe, 0.8f, 11);  // α = 0.8: the clip is active
    const int n = 40;
    nerf::MatrixXf gx(n, pe.n_x()), gd(n, pe.n_d());
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(-1.5f, 1.5f);
    for (int s = 0; s < n; ++s) {
      float x[3] = {U(rng), U(rng), U(rng)}, d[3] = {U(rng), U(rng), U(rng)};
      const float dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (float& v : d) v /= dn;
      nerf::encode(x, pe.lx, pe.identity, gx.row(s).data());
      nerf::encode(d, pe.ld, pe.identity, gd.row(s).data());
    }
    std::vector<nerf::MatrixXf> hidden;
    const nerf::MatrixXf want = nerf::forward(net, gx, gd, &hidden);
    Eigen::MatrixXd in(n, pe.n_x() + pe.n_d());
    in << gx.cast<double>(), gd.cast<double>();
    const auto g = passes::ann_graph(net, pe, "coarse");
    const auto act = passes::ann_forward(g, in);
    const Eigen::MatrixXd got = graph_out(g, in);
    EXPECT_LT((got - want.cast<double>()).cwiseAbs().maxCoeff(), 1e-4) << "relu_feature " << relu_feature;
    // The clipped activations the calibration sees are the trainer's `hidden`, in α order.
    size_t h = 0;
    for (size_t l = 0; l < g.net.layers.size(); ++l) {
      if (g.net.layers[l].kind != ir::SnnLayerKind::IF) continue;
      ASSERT_LT(h, hidden.size());
      EXPECT_LT((act[l] - hidden[h].cast<double>()).cwiseAbs().maxCoeff(), 1e-4) << g.net.layers[l].name;
      EXPECT_DOUBLE_EQ(g.alpha[l], static_cast<double>(net.alpha[h]));
      ++h;
    }
    EXPECT_EQ(h, hidden.size());
    EXPECT_EQ(passes::ann_macs_per_sample(net), nerf::macs_per_sample(net));
  }
}
