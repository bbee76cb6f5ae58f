// ETS (Eq. 21) on a hand-made packet, in the paper's form and the hardware form.
#include "sim/reference/reference_backend.hpp"
#include "tests/sim_reference/helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace spikenerf;
using namespace spikenerf::testing;

namespace {

// σ = 10·x (deterministic coding of x), rgb = 0.5 per step: after T_temp = 8 steps with
// x ∈ {0, 0.5, 0.75, 0.25} the σ estimates are exactly {0, 5, 7.5, 2.5}. (x = 1 would give
// 7 spikes in 8 steps: the largest Rate is 1 − 2^−31.)
ir::SnnNetwork sigma_net() {
  ir::SnnNetwork n;
  n.n_inputs = 1;
  n.groups = {{"gx", 0, 1, 1.0}};
  auto s = layer("sigma", ir::SnnLayerKind::OUT, 1, {in_seg(0, 1)});
  s.W(0, 0) = 10.0;
  auto c = layer("rgb", ir::SnnLayerKind::OUT, 3, {in_seg(0, 1)});
  c.b.setConstant(0.5);
  n.layers = {s, c};
  n.out = {0, 0, 1, 0};
  return n;
}

const std::vector<float> kX = {0.f, 0.5f, 0.75f, 0.25f};

sim::BackendResult run(sim::EtsForm form, std::vector<float> delta, int t_temp, double eps = 0, int T = 64) {
  sim::ReferenceOptions o;
  o.ets = form;
  o.epsilon = eps;
  auto m = model_of(sigma_net(), T, t_temp, "deterministic");
  m.tau = std::log(1e4);
  return sim::ReferenceBackend(m, o).run(batch_of(1, kX, std::move(delta)));
}

}  // namespace

TEST(Ets, PaperFormStopsZeroWeightSamplesOnly) {
  // δ = 1: w = {0, 1−e^−5, (1−e^−7.5)e^−5, (1−e^−2.5)e^−12.5}: only sample 0 has w = 0.
  const auto r = run(sim::EtsForm::EPSILON, {1, 1, 1, 1}, 8);
  EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{8, 64, 64, 64}));
  EXPECT_EQ(r.counters.ets_stopped, 1u);
  EXPECT_EQ(r.counters.ets_continued, 3u);
  // A stopped sample outputs z(T_temp)/T_temp, a continued one z(T)/T.
  EXPECT_DOUBLE_EQ(r.values[0], 0.0);
  EXPECT_DOUBLE_EQ(r.values[4 * 1], 10.0 * 32 / 64);
  EXPECT_DOUBLE_EQ(r.values[4 * 3 + 1], 0.5);
}

TEST(Ets, PaperFormStopsOnFloat64Underflow) {
  // δ_1 = 200: Σσδ = 1000 after sample 1, exp(−1000) underflows to 0 in float64, so w_2 = w_3 = 0.
  const auto r = run(sim::EtsForm::EPSILON, {1, 200, 1, 1}, 8);
  EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{8, 64, 8, 8}));
  // Σσδ = 5·100 = 500 < 745: exp(−500) ≈ 7e−218 is still > 0, so ε = 0 keeps them.
  const auto r2 = run(sim::EtsForm::EPSILON, {1, 100, 1, 1}, 8);
  EXPECT_EQ(r2.t_actual, (std::vector<uint16_t>{8, 64, 64, 64}));
  // ε > 0 cuts them: w_2 = (1−e^−7.5)e^−500 ≤ 1e−12.
  const auto r3 = run(sim::EtsForm::EPSILON, {1, 100, 1, 1}, 8, 1e-12);
  EXPECT_EQ(r3.t_actual, (std::vector<uint16_t>{8, 64, 8, 8}));
}

TEST(Ets, HardwareFormUsesTheLogTransmittanceCut) {
  // τ = ln 1e4 ≈ 9.21, δ = 1: L before each sample = {0, 0, 5, 12.5}: sample 0 stops (σ = 0),
  // samples 1 and 2 go on (L < τ), sample 3 stops (L = 12.5 ≥ τ) although its w > 0.
  const auto r = run(sim::EtsForm::TAU, {1, 1, 1, 1}, 8);
  EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{8, 64, 64, 8}));
  EXPECT_EQ(r.counters.ets_stopped, 2u);
  EXPECT_EQ(r.counters.ets_continued, 2u);
}

TEST(Ets, LowersWorkAndTTempEqualTMeansNoEts) {
  const auto with = run(sim::EtsForm::TAU, {1, 1, 1, 1}, 8);
  const auto without = run(sim::EtsForm::TAU, {1, 1, 1, 1}, 64);
  EXPECT_EQ(without.counters.ets_stopped + without.counters.ets_continued, 0u);
  EXPECT_EQ(without.t_actual, (std::vector<uint16_t>{64, 64, 64, 64}));
  EXPECT_LT(with.counters.ac, without.counters.ac);
  EXPECT_LT(with.counters.bias_add, without.counters.bias_add);
  EXPECT_EQ(with.counters.sample_steps, 8u + 64 + 64 + 8);
  // Continued samples are bit-identical with and without ETS: phase 2 resumes the saved state.
  for (int k : {1, 2})
    for (int o = 0; o < 4; ++o) EXPECT_EQ(with.values[4 * k + o], without.values[4 * k + o]);
}

TEST(Ets, RaysAreIndependentInAPacket) {
  // Two rays: the second ray's transmittance starts from 1 again.
  sim::ReferenceOptions o;
  o.ets = sim::EtsForm::TAU;
  auto m = model_of(sigma_net(), 64, 8, "deterministic");
  m.tau = std::log(1e4);
  std::vector<float> x = kX;
  x.insert(x.end(), kX.begin(), kX.end());
  const auto r = sim::ReferenceBackend(m, o).run(batch_of(1, x, std::vector<float>(8, 1.f), 2));
  EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{8, 64, 64, 8, 8, 64, 64, 8}));
}
