// IF neuron semantics (Eqs. 6–8), precise decoding (Eq. 14) and Eq. 17's convergence.
#include "compiler/isa/numerics.hpp"
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/reference/reference_backend.hpp"
#include "tests/sim_reference/helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace spikenerf;
using namespace spikenerf::testing;

namespace {

// 1 input → IF neuron (weight w, bias b) → OUT layer of 4 neurons:
//   out0 = spikes of the IF neuron (weight 1), out1 = the IF neuron's own input Σ_t I(t)
//   (weight w from the input, bias b), out2/out3 unused. With membrane decoding (no division by
//   T) out0 is the spike count N(T) and out1 − out0 is the IF residual v(T) (Eq. 9).
ir::SnnNetwork one_neuron(double w, double b) {
  ir::SnnNetwork n;
  n.n_inputs = 1;
  n.groups = {{"gx", 0, 1, 1.0}};
  auto L0 = layer("if", ir::SnnLayerKind::IF, 1, {in_seg(0, 1)});
  L0.W(0, 0) = w;
  L0.b(0) = b;
  auto L1 = layer("out", ir::SnnLayerKind::OUT, 4, {layer_seg(0, 0, 1), in_seg(0, 1)});
  L1.W(0, 0) = 1.0;  // row 0: the IF spike
  L1.W(1, 1) = w;    // row 1: the input spike
  L1.b(1) = b;
  n.layers = {L0, L1};
  n.out = {1, 0, 1, 1};
  return n;
}

struct Run {
  double spikes, input_sum;
  sim::Counters c;
};
Run run_one(double w, double b, float x, int T, const std::string& coding) {
  sim::ReferenceOptions o;
  o.decoding = sim::Decoding::MEMBRANE;
  sim::ReferenceBackend be(model_of(one_neuron(w, b), T, T, coding), o);
  const auto r = be.run(batch_of(1, {x}, {}));
  return {r.values[0], r.values[1], r.counters};
}

// The test's own IF neuron (Eqs. 6–8), fed the same spike train the encoder makes.
double hand_if(double w, double b, float x, int T, bool deterministic, uint32_t seed, uint32_t sid, double* v_end) {
  double v = 0, n = 0;
  uint32_t enc = 0;
  const auto q = num::to_rate(static_cast<double>(x));
  for (int t = 1; t <= T; ++t) {
    const int s = deterministic ? num::deterministic_spike(enc, q) : num::poisson_spike(seed, sid, 0, t, q);
    const double z = v + w * s + b;
    if (z >= 1.0) {
      v = z - 1.0;
      ++n;
    } else {
      v = z;
    }
  }
  *v_end = v;
  return n;
}

}  // namespace

TEST(IfNeuron, InputExactlyAtThresholdFires) {
  // z(t) = v + b with b = V_th exactly: z = 1 at every step, 1 ≥ V_th fires, v resets to 0.
  const auto r = run_one(0.0, 1.0, 0.f, 64, "deterministic");
  EXPECT_EQ(r.spikes, 64);
  EXPECT_EQ(r.input_sum - r.spikes, 0.0);
  // Just below threshold: the first step does not fire, then every later step does.
  const auto r2 = run_one(0.0, std::nextafter(1.0, 0.0), 0.f, 64, "deterministic");
  EXPECT_EQ(r2.spikes, 63);
  // b = 0.5: z = 0.5, 1.0 (fires), 0.5, 1.0, ... → exactly T/2 spikes.
  EXPECT_EQ(run_one(0.0, 0.5, 0.f, 64, "deterministic").spikes, 32);
}

TEST(IfNeuron, InputAboveSeveralThresholdsFiresOncePerStepResidualConserved) {
  // b = 2.5 V_th: one spike per step (never more) and the surplus stays in v: v(T) = 1.5·T.
  const int T = 100;
  const auto r = run_one(0.0, 2.5, 0.f, T, "deterministic");
  EXPECT_EQ(r.spikes, T);
  EXPECT_DOUBLE_EQ(r.input_sum, 2.5 * T);
  EXPECT_DOUBLE_EQ(r.input_sum - r.spikes, 1.5 * T);  // Eq. 9: v(T) = Σ I(t) − N(T)·V_th
  EXPECT_EQ(r.c.spikes_per_layer[0], static_cast<uint64_t>(T));
}

TEST(IfNeuron, NegativeInputResetBySubtraction) {
  // Input −0.5 (deterministic: a −1 spike at every 2nd step), weight 1, bias 0.7:
  // I(t) = 0.7 − [t even]. Compare with the test's own IF loop and with Eq. 9.
  for (const int T : {10, 101, 256}) {
    double v_end = 0;
    const double want = hand_if(1.0, 0.7, -0.5f, T, true, 0, 0, &v_end);
    const auto r = run_one(1.0, 0.7, -0.5f, T, "deterministic");
    EXPECT_EQ(r.spikes, want) << "T=" << T;
    EXPECT_NEAR(r.input_sum, 0.7 * T - T / 2, 1e-9);
    EXPECT_NEAR(r.input_sum - r.spikes, v_end, 1e-9);
    EXPECT_LT(v_end, 1.0);
    EXPECT_EQ(r.c.input_spikes, static_cast<uint64_t>(T / 2));
  }
  // Poisson with a negative input: the same spikes as the counter-based hash gives.
  const uint32_t seed = 7, sid = 1000;  // model_of's seed, batch_of's first id
  double v_end = 0;
  const double want = hand_if(-0.8, 0.3, -0.6f, 200, false, seed, sid, &v_end);
  const auto r = run_one(-0.8, 0.3, -0.6f, 200, "poisson");
  EXPECT_EQ(r.spikes, want);
  EXPECT_NEAR(r.input_sum - r.spikes, v_end, 1e-9);
}

TEST(IfNeuron, CountersFollowSpikesEq23) {
  // Every spike into a layer of width n costs n ACs; bias adds are n per layer step.
  const int T = 64;
  const auto r = run_one(1.0, 0.0, 0.25f, T, "deterministic");  // 16 input spikes
  EXPECT_EQ(r.c.input_spikes, 16u);
  EXPECT_EQ(r.spikes, 16);  // weight 1: each input spike makes z = 1 → one output spike
  // The input reaches the IF layer (1 neuron) and the OUT layer (4 neurons); the IF spike the OUT layer.
  EXPECT_EQ(r.c.ac, 16u * 1 + 16u * 4 + 16u * 4);
  EXPECT_EQ(r.c.ac_per_layer[0], 16u);
  EXPECT_EQ(r.c.ac_per_layer[1], 16u * 4 + 16u * 4);
  EXPECT_EQ(r.c.bias_add, static_cast<uint64_t>(T) * (1 + 4));
  EXPECT_EQ(r.c.sample_steps, static_cast<uint64_t>(T));
}

// Eq. 17: with precise decoding the converted SNN's z^L(T)/T approaches the ANN's f^L.
//
// Bound used (derived here, C is computed from the converted weights below). Write u for the
// ANN value of a neuron in normalised units and A(t) = Σ_{s≤t} I(s) for its cumulative input.
// - Inputs (deterministic coder): N_i(t) = floor(t·r_i) with |r_i − |x_i|/λ| ≤ 2^−31, so
//   Δ_in = sup_t |N_i(t) − t·|x_i|/λ| ≤ 1 + T·2^−31.
// - An IF neuron whose presynaptic spike counts deviate by at most Δ_j from t·(their ANN
//   value) has |A(t) − t·u| ≤ D := Σ_j |W_S,j|·Δ_j (biases enter exactly every step).
//   With reset by subtraction and at most one spike per step: if 0 ≤ u ≤ 1 then
//   −2D ≤ v(t) < 1 + 2D (after the last spike v ≥ 0 and A grows by ≥ −2D; while it fires every
//   step v grows by at most u − 1 ≤ 0 plus 2D), so |N(t) − t·u| ≤ |A − t·u| + |v| ≤ 3D + 1.
//   If u < 0 (ReLU gives 0) then N(t) ≤ A(t_last spike) ≤ D. Either way Δ = 3D + 1.
//   λ = max over the very inputs used guarantees u ≤ 1 (no saturation).
// - The OUT layer only integrates: |z^L(T)/T − f^L| = |A(T) − T·f^L|/T ≤ C/T with
//   C = Σ_j |W^L_S,j|·Δ^{L−1}_j (Eq. 15 weights, output units).
TEST(Eq17, PreciseDecodingConvergesAsCOverT) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> U(-0.6, 0.6), B(-0.1, 0.3), X(-1.0, 1.0);
  passes::AnnGraph g;
  auto& n = g.net;
  n.n_inputs = 4;
  n.groups = {{"gx", 0, 4, 1.0}};
  n.layers = {layer("h1", ir::SnnLayerKind::IF, 6, {in_seg(0, 4)}),
              layer("h2", ir::SnnLayerKind::IF, 5, {layer_seg(0, 0, 6)}),
              layer("out", ir::SnnLayerKind::OUT, 4, {layer_seg(1, 0, 5)})};
  for (auto& L : n.layers) {
    for (Eigen::Index i = 0; i < L.W.size(); ++i) L.W.data()[i] = U(rng);
    for (Eigen::Index i = 0; i < L.b.size(); ++i) L.b(i) = B(rng);
  }
  n.out = {2, 0, 2, 1};
  g.alpha = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
             std::numeric_limits<double>::infinity()};
  const int ns = 24;
  Eigen::MatrixXd x(ns, 4);
  std::vector<float> xf;
  for (int s = 0; s < ns; ++s)
    for (int i = 0; i < 4; ++i) {
      const float v = static_cast<float>(X(rng));
      x(s, i) = v;
      xf.push_back(v);
    }
  const auto f = passes::ann_forward(g, x);
  const auto cal = passes::calibrate(g, x, passes::LambdaMethod::MAX, 1024);
  const auto snn = passes::convert_network(g, cal, true);

  double prev_max_err = 1e9;
  for (const int T : {64, 256, 1024}) {
    // C from the converted weights, per output neuron.
    Eigen::VectorXd d_in = Eigen::VectorXd::Constant(4, 1.0 + T * std::ldexp(1.0, -31));
    Eigen::VectorXd d1 = 3.0 * (snn.layers[0].W.cwiseAbs().transpose() * d_in).array() + 1.0;
    Eigen::VectorXd d2 = 3.0 * (snn.layers[1].W.cwiseAbs().transpose() * d1).array() + 1.0;
    Eigen::VectorXd C = snn.layers[2].W.cwiseAbs().transpose() * d2;
    sim::ReferenceBackend be(model_of(snn, T, T, "deterministic"));
    const auto r = be.run(batch_of(4, xf, {}, ns));
    double max_err = 0;
    for (int s = 0; s < ns; ++s)
      for (int o = 0; o < 4; ++o) {
        const double err = std::fabs(r.values[static_cast<size_t>(s) * 4 + o] - f[2](s, o));
        max_err = std::max(max_err, err);
        EXPECT_LE(err, C(o) / T) << "T=" << T << " sample " << s << " output " << o << " C=" << C(o);
      }
    EXPECT_LT(max_err, prev_max_err) << "T=" << T;
    prev_max_err = max_err;
    EXPECT_EQ(r.t_actual[0], T);
  }
  EXPECT_LT(prev_max_err, 0.02);  // at T = 1024 the SNN is close, not only within the bound
}

TEST(Decoding, RateAndMembraneAreNotTheAnnValue) {
  // One OUT neuron fed a constant 0.3 per step: precise gives 0.3, membrane 0.3·T, rate 0.3
  // only because 0.3 < 1; an output of 2.0 shows the rate decoding clipping at 1.
  for (const double b : {0.3, 2.0}) {
    ir::SnnNetwork n;
    n.n_inputs = 1;
    n.groups = {{"gx", 0, 1, 1.0}};
    auto L = layer("out", ir::SnnLayerKind::OUT, 4, {in_seg(0, 1)});
    L.b.setConstant(b);
    n.layers = {L};
    n.out = {0, 0, 0, 1};
    const int T = 100;
    auto m = model_of(n, T, T, "deterministic");
    auto val = [&](sim::Decoding d) {
      sim::ReferenceOptions o;
      o.decoding = d;
      return sim::ReferenceBackend(m, o).run(batch_of(1, {0.f}, {})).values[0];
    };
    EXPECT_NEAR(val(sim::Decoding::PRECISE), b, 1e-12);
    EXPECT_NEAR(val(sim::Decoding::MEMBRANE), b * T, 1e-9);
    EXPECT_NEAR(val(sim::Decoding::RATE), std::min(b, 1.0), 0.011);
  }
}

TEST(IfNeuron, SpikesPerLayerAndStep) {
  // Input 0.25 (deterministic) fires at t = 4, 8, ...; weight 1 makes the IF neuron fire at the same steps.
  sim::ReferenceBackend be(model_of(one_neuron(1.0, 0.0), 32, 32, "deterministic"));
  sim::ReferenceStats st;
  const auto r = be.simulate(batch_of(1, {0.25f}, {}), &st);
  ASSERT_EQ(st.spikes_per_layer_step.size(), 2u);
  ASSERT_EQ(st.spikes_per_layer_step[0].size(), 32u);
  for (int t = 1; t <= 32; ++t) {
    EXPECT_EQ(st.input_spikes_per_step[t - 1], t % 4 == 0 ? 1u : 0u) << t;
    EXPECT_EQ(st.spikes_per_layer_step[0][t - 1], t % 4 == 0 ? 1u : 0u) << t;
    EXPECT_EQ(st.spikes_per_layer_step[1][t - 1], 0u);  // OUT layers do not spike
  }
  EXPECT_EQ(r.counters.spikes_per_layer[0], 8u);
  EXPECT_EQ(st.ets_stop, std::vector<uint8_t>{0});
}
