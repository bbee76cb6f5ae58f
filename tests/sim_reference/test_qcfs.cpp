// Issue 13 acceptance 1: a QCFS ANN converted without any flag (passes::convert recognises the
// model's levels: λ = the trained QCFS λ, V_th/2 start as the bias shift) and run on the float
// reference SNN with deterministic coding at T = L keeps at least 95% of every hidden layer's
// outputs within one quantisation level λ_l/L of the QCFS ANN, with a mean offset below ¼
// level (not every output: see the comment in the test).
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/reference/reference_backend.hpp"
#include "tests/sim_reference/helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <random>

using namespace spikenerf;
using namespace spikenerf::testing;

namespace {

// Inputs on the deterministic encoder's grid at T: every x/λ_g is a multiple of 1/T, so the
// input spike counts are exact and the test measures the conversion, not the input coding
// (the identity groups' λ_g = max|x| = 1.5 is reached by sample 0).
Eigen::MatrixXd grid_inputs(int n, int T, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> m(-T, T);
  Eigen::MatrixXd x(n, 18);
  for (int s = 0; s < n; ++s)
    for (int i = 0; i < 18; ++i) {
      const bool id = i % 9 < 3;  // x_id, d_id
      x(s, i) = (id ? 1.5 : 1.0) * (s == 0 ? 1.0 : static_cast<double>(m(rng)) / T);
    }
  return x;
}

struct Probe {
  double max_err_levels = 0;  // max |SNN − ANN| / (λ/L) over samples and neurons
  double frac_exact = 0;      // SNN = ANN
  double frac_within1 = 0;    // |SNN − ANN| ≤ one level
  double mean_levels = 0;     // mean (SNN − ANN) / (λ/L): the systematic part
  double max_err_below_top = 0;  // max |SNN − ANN| over outputs whose ANN value is below λ
  int n_top = 0;                 // outputs at the top level λ
  double min_top_err = 0;        // min over them of (SNN − ANN) / level (−1: one spike short)
  int n = 0;
};

// Runs `snn` with its OUT layers replaced by a probe reading the spikes of `src` (a layer, or
// the inputs a direct layer's currents are coded as) with OUT W = λ·one-hot (Eq. 15), so the
// reference's decoded outputs are λ·(spike count)/T of `count` (≤ 4) consecutive neurons from
// j0; `want` is the QCFS ANN's output of that layer.
Probe probe(const ir::SnnModel& snn, const Eigen::MatrixXd& want_k, const Eigen::MatrixXd& x, ir::SnnSegment src,
            double lambda_k, int j0, int count, int levels) {
  ir::SnnModel m = snn;
  auto& net = m.nets[0];
  auto p = layer("probe", ir::SnnLayerKind::OUT, 4, {src});
  for (int o = 0; o < count; ++o) p.W(j0 + o, o) = lambda_k;
  net.layers.push_back(p);
  const int pi = static_cast<int>(net.layers.size()) - 1;
  net.out = {pi, 0, pi, 1};
  std::vector<float> xf;
  for (Eigen::Index s = 0; s < x.rows(); ++s)
    for (Eigen::Index i = 0; i < x.cols(); ++i) xf.push_back(static_cast<float>(x(s, i)));
  sim::ReferenceBackend be(m);
  const auto r = be.run(batch_of(static_cast<int>(x.cols()), xf, {}, static_cast<int>(x.rows())));
  Probe pr;
  const double level = lambda_k / levels;
  for (Eigen::Index s = 0; s < x.rows(); ++s)
    for (int o = 0; o < count; ++o) {
      const double want = want_k(s, j0 + o);
      const double got = r.values[static_cast<size_t>(s * 4 + o)];
      const double e = std::abs(got - want) / level;
      pr.max_err_levels = std::max(pr.max_err_levels, e);
      pr.frac_exact += e < 1e-6 ? 1 : 0;
      pr.frac_within1 += e < 1 + 1e-6 ? 1 : 0;
      pr.mean_levels += (got - want) / level;
      if (want < lambda_k - 1e-9 * lambda_k) {
        pr.max_err_below_top = std::max(pr.max_err_below_top, e);
      } else {
        ++pr.n_top;
        pr.min_top_err = std::min(pr.min_top_err, (got - want) / level);
      }
      pr.n++;
    }
  pr.frac_exact /= pr.n;
  pr.frac_within1 /= pr.n;
  pr.mean_levels /= pr.n;
  return pr;
}

}  // namespace

namespace {
// Converts qcfs_small at T = L = 8 (deterministic) and probes every IF layer against the QCFS
// ANN; `names` gets the names of the IF layers probed (in order).
void check_qcfs_conversion(bool relu_feature, std::vector<std::string>& names) {
  const int L = 8, n = 128, width = 8;
  const Eigen::MatrixXd x = grid_inputs(n, L, 5);
  const nerf::Model model = qcfs_small(L, width, x, relu_feature);
  passes::ConvertSpec spec;  // the defaults (λ = max, no shift): QCFS must override both
  spec.T = L;
  spec.t_temp = L;
  spec.coding = "deterministic";
  const auto snn = passes::convert(model, {x}, spec);
  EXPECT_EQ(snn.meta.at("lambda_method"), "tcl");
  EXPECT_TRUE(snn.meta.at("bias_shift").get<bool>());
  EXPECT_EQ(snn.meta.at("qcfs").at("levels"), L);
  const auto g = passes::ann_graph(model.coarse, model.pe, "coarse");
  const auto ann = passes::ann_forward(g, x);
  // The graph's QCFS layers are the trainer's (nerf::forward, float): a wrong λ or a folded
  // layer shows here, before the SNN is compared with the graph.
  std::vector<nerf::MatrixXf> hidden;
  nerf::forward(model.coarse, x.leftCols(9).cast<float>(), x.rightCols(9).cast<float>(), &hidden);
  int checked = 0;
  size_t h = 0;
  for (size_t k = 0; k < g.net.layers.size(); ++k) {
    if (g.net.layers[k].kind != ir::SnnLayerKind::IF) continue;
    ASSERT_LT(h, hidden.size());
    const Eigen::ArrayXXd diff = (ann[k] - hidden[h++].cast<double>()).cwiseAbs().array();
    EXPECT_LE((diff > 1e-3).count(), diff.size() / 100) << g.net.layers[k].name << ": graph differs from nerf::forward";
    EXPECT_DOUBLE_EQ(snn.nets[0].layers[k].lambda, g.alpha[k]) << g.net.layers[k].name;
    for (int j0 = 0; j0 < g.net.layers[k].n_out; j0 += 4) {
      const int count = std::min(4, g.net.layers[k].n_out - j0);
      const auto pr = probe(snn, ann[k], x, layer_seg(static_cast<int>(k), 0, g.net.layers[k].n_out),
                            snn.nets[0].layers[k].lambda, j0, count, L);
      // Not every output: an IF neuron fires at most once per step, and the deterministic encoder
      // back-loads input spikes (a rate m/T input first fires at step ceil(T/m)), so a neuron
      // whose drive arrives late cannot emit all its spikes by T (Bu et al.'s "unevenness
      // error"). Measured here: 2-3 levels at worst, 66-86% exact.
      EXPECT_GE(pr.frac_within1, 0.95) << g.net.layers[k].name << " neurons " << j0 << "..: max error "
                                       << pr.max_err_levels << " levels, exact " << 100 * pr.frac_exact << "%";
      // No systematic offset: the V_th/2 start removes IF's −½-spike floor bias.
      EXPECT_LE(std::abs(pr.mean_levels), 0.25) << g.net.layers[k].name << " neurons " << j0 << "..";
      std::printf("%s neurons %d..%d: within one level %.1f%%, exact %.1f%%, max %.0f levels, mean %+.3f levels\n",
                  g.net.layers[k].name.c_str(), j0, j0 + count - 1, 100 * pr.frac_within1, 100 * pr.frac_exact,
                  pr.max_err_levels, pr.mean_levels);
      ++checked;
    }
    names.push_back(g.net.layers[k].name);
  }
  // three trunk layers of `width` (and the feature layer if unfolded), the 3-wide view layer (one probe)
  EXPECT_EQ(checked, (relu_feature ? 4 : 3) * width / 4 + 1);
}
}  // namespace

TEST(Qcfs, ConvertedSnnAtTEqualsLKeeps95PercentOfEveryHiddenLayerWithinOneLevel) {
  std::vector<std::string> names;
  check_qcfs_conversion(false, names);
  EXPECT_EQ(names.size(), 4u);
}

// The unfolded feature layer (relu_feature, `train --relu-feature`) of a QCFS model stays an IF
// layer of its own with its trained λ (not folded into the view layer), and converts like the
// trunk layers: within one level at T = L.
TEST(Qcfs, UnfoldedFeatureLayerConvertsAsAnIfLayer) {
  std::vector<std::string> names;
  check_qcfs_conversion(true, names);
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(names[3], "coarse.feature");
}

// Issue 13, --input-layer direct: the first hidden layer's current W·x + b (analog, on the host)
// drives the encoder, which is an IF neuron with constant input: with the V_th/2 shift its count
// at T = L is round(L·z/λ) clipped to [0, L], the QCFS staircase, so the first layer matches the
// QCFS ANN exactly on real-valued inputs (not on the encoder's grid), where the spiking input
// layer does not. The file keeps the direct layer (save, load, run the loaded one).
TEST(Qcfs, DirectInputLayerReproducesTheFirstLayerExactly) {
  const int L = 8, n = 128, width = 8;
  const Eigen::MatrixXd x = inputs(n, 9);
  const nerf::Model model = qcfs_small(L, width, x);
  passes::ConvertSpec spec;
  spec.T = L;
  spec.t_temp = L;
  spec.coding = "deterministic";
  const auto spiking = passes::convert(model, {x}, spec);
  spec.direct_input = true;
  const auto direct0 = passes::convert(model, {x}, spec);
  EXPECT_EQ(direct0.meta.at("input_layer"), "direct");
  const std::string path = ::testing::TempDir() + "qcfs_direct.snn.safetensors";
  ir::save_snn(path, direct0);
  const auto direct = ir::load_snn(path);
  const auto& dn = direct.nets[0];
  ASSERT_TRUE(dn.has_direct());
  EXPECT_EQ(dn.n_raw_inputs(), static_cast<int>(x.cols()));
  EXPECT_EQ(dn.n_inputs, static_cast<int>(x.cols()) + width);
  EXPECT_EQ(dn.layers.size() + 1, spiking.nets[0].layers.size());
  EXPECT_EQ(dn.direct.W, direct0.nets[0].direct.W);
  const auto g = passes::ann_graph(model.coarse, model.pe, "coarse");
  const auto ann = passes::ann_forward(g, x);
  for (int j0 = 0; j0 < width; j0 += 4) {
    const auto d = probe(direct, ann[0], x, in_seg(dn.n_raw_inputs(), width), dn.direct.lambda, j0, 4, L);
    const auto s = probe(spiking, ann[0], x, layer_seg(0, 0, width), spiking.nets[0].layers[0].lambda, j0, 4, L);
    std::printf("first layer neurons %d..%d: direct exact %.1f%% (max %.0f levels below the top level; %d at the top, "
                "worst %+.0f), spiking exact %.1f%% (max %.0f)\n",
                j0, j0 + 3, 100 * d.frac_exact, d.max_err_below_top, d.n_top, d.min_top_err, 100 * s.frac_exact,
                s.max_err_levels);
    EXPECT_LT(d.max_err_below_top, 1e-6) << "neurons " << j0 << "..";
    // The largest Rate is 1 − 2^−31, so a neuron at the top level fires T − 1 times: one level short.
    EXPECT_GE(d.min_top_err, -1 - 1e-6) << "neurons " << j0 << "..";
    EXPECT_LT(s.frac_exact, 1.0);  // the spiking input layer is not exact off the grid
  }
  // The next layer (trunk1, now layer 0 of the program) still converts: within one level.
  const auto t1 = probe(direct, ann[1], x, layer_seg(0, 0, width), dn.layers[0].lambda, 0, 4, L);
  EXPECT_GE(t1.frac_within1, 0.95);
}

TEST(Qcfs, ModelFileKeepsLevelsAndRejectsBadOnes) {
  nerf::Model m;
  m.pe = small_pe();
  m.coarse = small_nerf(false, 3);
  m.coarse.cfg.levels = 16;
  const std::string path = ::testing::TempDir() + "qcfs_levels.safetensors";
  nerf::save_model(path, m);
  EXPECT_EQ(nerf::load_model(path).coarse.cfg.levels, 16);
  m.coarse.cfg.levels = nerf::kMaxLevels + 1;
  EXPECT_THROW(nerf::validate_network(m.coarse, m.pe, "test"), std::exception);
  m.coarse.cfg.levels = 0;
  nerf::save_model(path, m);
  EXPECT_EQ(nerf::load_model(path).coarse.cfg.levels, 0);
}
