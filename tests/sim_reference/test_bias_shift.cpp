// The optional conversion bias shift (ConvertSpec::bias_shift, `convert --bias-shift`): every IF
// bias gets + V_th/(2T), so an integrate-and-fire neuron's spike count over T steps rounds
// Σz/V_th instead of flooring it.
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/reference/reference_backend.hpp"
#include "tests/sim_reference/helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace spikenerf;
using namespace spikenerf::testing;

TEST(BiasShift, SpikeCountRoundsInsteadOfFloors) {
  const auto g = one_if_neuron();
  Eigen::MatrixXd x(2, 1);
  x << 0.0, 1.0;  // λ = 1, so the hidden neuron receives exactly x·V_th per step
  const auto cal = passes::calibrate(g, x, passes::LambdaMethod::MAX, 16);
  ASSERT_DOUBLE_EQ(cal.layers[0].lambda, 1.0);
  const int T = 16;
  // Zero input and a hand-set bias b = 0.3 V_th per step: over T = 16 steps the neuron
  // integrates 4.8 V_th. Plain IF fires floor(4.8) = 4 times; with the shift it integrates
  // 4.8 + 0.5 and fires 5 = round(4.8). The output is λ·count/T with λ = 1.
  for (const bool shift : {false, true}) {
    auto s = passes::convert_network(g, cal, true);
    if (shift) passes::shift_biases(s, T);
    EXPECT_NEAR(s.layers[0].b(0), shift ? 0.5 / T : 0.0, 1e-15);
    s.layers[0].b(0) += 0.3;
    sim::ReferenceBackend be(model_of(s, T, T, "deterministic"));
    const auto r = be.run(batch_of(1, {0.0f}, {}, 1));
    EXPECT_DOUBLE_EQ(r.values[0], (shift ? 5.0 : 4.0) / T) << (shift ? "shifted" : "plain");
  }
}

TEST(BiasShift, ConvertedNerfErrorShrinks) {
  // The whole Fig. 2 structure at a small T (deterministic coding): the floor bias of every
  // hidden layer adds up, the shift removes most of it. Measured RMS errors are in the message.
  const auto net = small_nerf(false, 7);
  const auto g = passes::ann_graph(net, small_pe(), "coarse");
  const int n = 256, T = 32;
  const auto x = inputs(n, 8);
  const auto cal = passes::calibrate(g, x, passes::LambdaMethod::MAX, T);
  const auto a = passes::ann_forward(g, x);
  std::vector<float> xf;
  for (int s = 0; s < n; ++s)
    for (int i = 0; i < 18; ++i) xf.push_back(static_cast<float>(x(s, i)));
  double rms[2] = {0, 0};
  for (const bool shift : {false, true}) {
    auto snn = passes::convert_network(g, cal, true);
    if (shift) passes::shift_biases(snn, T);
    sim::ReferenceBackend be(model_of(snn, T, T, "deterministic"));
    const auto r = be.run(batch_of(18, xf, {}, n));
    double se = 0;
    for (int s = 0; s < n; ++s) {
      const double want[4] = {a[static_cast<size_t>(g.net.out.sigma_layer)](s, g.net.out.sigma_neuron),
                              a[static_cast<size_t>(g.net.out.rgb_layer)](s, g.net.out.rgb_neuron),
                              a[static_cast<size_t>(g.net.out.rgb_layer)](s, g.net.out.rgb_neuron + 1),
                              a[static_cast<size_t>(g.net.out.rgb_layer)](s, g.net.out.rgb_neuron + 2)};
      for (int o = 0; o < 4; ++o) se += std::pow(r.values[static_cast<size_t>(s * 4 + o)] - want[o], 2);
    }
    rms[shift ? 1 : 0] = std::sqrt(se / (4.0 * n));
  }
  EXPECT_LT(rms[1], 0.8 * rms[0]) << "RMS error plain " << rms[0] << ", shifted " << rms[1];
}
