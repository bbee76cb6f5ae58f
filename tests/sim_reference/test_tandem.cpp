// The tandem trainer's SNN forward (workloads/train/snn_forward) is the converted network: a
// QCFS model converted by the real `passes::convert` and run on the float reference backend
// gives, layer by layer (probe OUT layers, sim::snn_layer_outputs), the trainer's decoded
// outputs λ_l·count/T and OUT decodings z(T)/T, for the folded and the unfolded feature layer,
// spiking and direct input layer, T = L and T = 2L. This is what makes the tandem training
// honest: the loss it minimises is the SNN's.
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/reference/layer_probe.hpp"
#include "tests/sim_reference/helpers.hpp"
#include "workloads/train/snn_forward.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace spikenerf;
using namespace spikenerf::testing;

namespace {

void check_tandem_forward(bool relu_feature, bool direct, int L, int T, bool sgn = false) {
  const int n = 96, width = 8;
  // Real-valued inputs (not on the encoder's grid), rounded to float as the renderer passes them.
  const Eigen::MatrixXd x = inputs(n, 21).cast<float>().cast<double>();
  const nerf::Model model = qcfs_small(L, width, x, relu_feature);
  passes::ConvertSpec spec;
  spec.T = T;
  spec.t_temp = T;
  spec.coding = "deterministic";
  spec.direct_input = direct;
  spec.signed_spikes = sgn;
  const auto snn = passes::convert(model, {x}, spec);
  const auto want = sim::snn_layer_outputs(snn, x);

  train::SnnForwardSpec fs;
  fs.T = T;
  fs.direct_input = direct;
  fs.signed_spikes = sgn;
  fs.lambda_x.assign(9, 0.0);
  fs.lambda_d.assign(9, 0.0);
  for (const auto& g : snn.nets[0].groups)
    for (int i = g.begin; i < g.begin + g.n; ++i) {
      if (g.name == "direct") continue;
      (i < 9 ? fs.lambda_x[static_cast<size_t>(i)] : fs.lambda_d[static_cast<size_t>(i - 9)]) = g.lambda;
    }
  const auto net = model.coarse.cast<double>();
  const nerf::MatrixX<double> gx = x.leftCols(9), gd = x.rightCols(9);
  nerf::MlpCache<double> c;
  nerf::MatrixX<double> gx_dec, gd_dec;
  train::snn_forward(net, gx, gd, fs, c, gx_dec, gd_dec);

  // The graph's layer order: trunk0..2, sigma, [feature], view, rgb.
  const auto g = passes::ann_graph(model.coarse, model.pe, "coarse");
  const auto ann = passes::ann_forward(g, x);
  ASSERT_EQ(want.size(), g.net.layers.size());
  size_t h = 0;
  double differs_from_ann = 0;
  for (size_t k = 0; k < g.net.layers.size(); ++k) {
    const auto& name = g.net.layers[k].name;
    Eigen::MatrixXd got;
    double unit;
    if (g.net.layers[k].kind == ir::SnnLayerKind::IF) {
      got = c.h[h++];
      unit = g.alpha[k] / T;  // one spike
    } else {
      got = name == "coarse.sigma" ? Eigen::MatrixXd(c.out.leftCols(1)) : Eigen::MatrixXd(c.out.rightCols(3));
      unit = 1.0;
    }
    ASSERT_EQ(got.rows(), want[k].rows()) << name;
    ASSERT_EQ(got.cols(), want[k].cols()) << name;
    const double err = ((got - want[k]).array().abs() / unit).maxCoeff();
    // IF: the same spike count for every neuron of every sample (1e-9 of a spike is float64
    // rounding of λ·count/T); OUT: the decoded value to float64 rounding of the sums.
    EXPECT_LE(err, 1e-9) << name << (direct ? " direct" : " spiking") << " T " << T << ": max |trainer − reference| "
                         << err << (unit == 1.0 ? "" : " spikes");
    const double d = ((got - ann[k]).array().abs() > 1e-6 * std::max(1.0, unit)).cast<double>().mean();
    differs_from_ann = std::max(differs_from_ann, d);
    std::printf("%s: max |trainer - reference| %.2g %s, differs from the QCFS ANN in %.1f%%\n", name.c_str(), err,
                unit == 1.0 ? "" : "spikes", 100 * d);
  }
  EXPECT_EQ(h, c.h.size());
  // The SNN is not the ANN (IF timing, input coding): the forward reproduces the SNN's errors.
  EXPECT_GT(differs_from_ann, 0.05);
}

}  // namespace

TEST(Tandem, SnnForwardEqualsTheConvertedNetworkFolded) { check_tandem_forward(false, false, 8, 8); }
TEST(Tandem, SnnForwardEqualsTheConvertedNetworkUnfoldedFeature) { check_tandem_forward(true, false, 8, 16); }
TEST(Tandem, SnnForwardEqualsTheConvertedNetworkDirectInput) { check_tandem_forward(false, true, 8, 8); }
TEST(Tandem, SnnForwardEqualsTheConvertedNetworkDirectInputUnfolded) { check_tandem_forward(true, true, 4, 16); }
// Signed neurons (convert --neuron signed, train --neuron signed): the same equality.
TEST(Tandem, SnnForwardEqualsTheConvertedNetworkSigned) { check_tandem_forward(false, false, 8, 8, true); }
TEST(Tandem, SnnForwardEqualsTheConvertedNetworkSignedDirectUnfolded) { check_tandem_forward(true, true, 8, 16, true); }
