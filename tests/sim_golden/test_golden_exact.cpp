// Hand-computed tiny programs: every expected number below is worked out in the comment next
// to it from docs/isa.md and docs/numerics.md, not taken from the implementation.
#include "compiler/isa/numerics.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "sim/golden/golden_backend.hpp"
#include "tiny_programs.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace spikenerf {
namespace {

using isa::LayerKind;
using test::from;
using test::inputs;
using test::TinyLayer;

// OUT layer of 4 neurons reading IF layer 0 neurons 0..1 with an identity block.
TinyLayer out4_from_layer0(uint32_t n_src) {
  TinyLayer o;
  o.kind = LayerKind::OUT;
  o.n_out = 4;
  o.src = {from(0, 0, n_src)};
  o.W.assign(n_src * 4, 0);
  for (uint32_t j = 0; j < n_src && j < 4; ++j) o.W[j * 4 + j] = 1;
  o.b.assign(4, 0);
  return o;
}

TEST(GoldenExact, NeuronAtExactThreshold) {
  // IF layer F=2 (V_th=4), no input spikes. Neuron 0 bias 4 = V_th: z = 4 ≥ 4 every step, so
  // it fires at steps 1..4 and v returns to 0. Neuron 1 bias 3: z = 3 (no), 6 (fire, v=2),
  // 5 (fire, v=1), 4 (fire, v=0): 3 spikes, v = 0.
  TinyLayer h{LayerKind::IF, 2, 2, {inputs(0, 1)}, {0, 0}, {4, 3}};
  auto p = test::tiny_program(1, {h, out4_from_layer0(2)}, 4, 4, 1, 1, 1);
  sim::GoldenBackend g(p);
  auto r = g.run_fixed(test::fixed_batch(1, 1, 1, {0}, {0}));
  EXPECT_EQ(r.raw[0], 4);  // σ = acc neuron 0 = its 4 spikes
  EXPECT_EQ(r.raw[1], 3);
  EXPECT_EQ(r.raw[2], 0);
  EXPECT_DOUBLE_EQ(r.values[0], 1.0);   // 4 / (t_act 4 · 2^0)
  EXPECT_DOUBLE_EQ(r.values[1], 0.75);  // 3 / 4
  EXPECT_EQ(r.t_actual[0], 4);
  const auto& c = r.counters;
  EXPECT_EQ(c.spikes, 7u);
  EXPECT_EQ(c.spikes_per_layer[0], 7u);
  EXPECT_EQ(c.ac, 7u * 4);  // each hidden spike reaches the 4 OUT neurons (Eq. 23)
  EXPECT_EQ(c.ac_per_layer[1], 28u);
  EXPECT_EQ(c.weight_reads, 28u);
  EXPECT_EQ(c.bias_add, 4u * (2 + 4));  // 4 steps × (2 + 4) neurons
  EXPECT_EQ(c.vmem_reads, 24u);
  EXPECT_EQ(c.vmem_writes, 24u);
  EXPECT_EQ(c.sample_steps, 4u);
  EXPECT_EQ(c.input_spikes, 0u);
  EXPECT_EQ(c.rng_calls, 0u);
  EXPECT_EQ(c.saturations, 0u);
}

TEST(GoldenExact, SeveralThresholdsInOneStepFireOnce) {
  // F=1 (V_th=2), bias 5: z = 5 → fire, v = 3; z = 8 → fire, v = 6; z = 11 → fire, v = 9.
  // A neuron fires at most once per step; the excess stays in v.
  TinyLayer h{LayerKind::IF, 1, 1, {inputs(0, 1)}, {0}, {5}};
  auto p = test::tiny_program(1, {h, out4_from_layer0(1)}, 3, 3, 1, 1);
  sim::GoldenCore core(p.nets[0]);
  sim::Counters c;
  core.run(test::fixed_batch(1, 1, 1, {0}, {0}), c);
  EXPECT_EQ(core.state().v[0][0], 9);
  EXPECT_EQ(core.state().acc[1][0], 3);
  EXPECT_EQ(c.spikes, 3u);
}

TEST(GoldenExact, SignedNeuronTakesBackASpikeOnlyWhileItsCountIsPositive) {
  // docs/isa.md, LAYER, signed IF. Two inputs at rates 2^30 and −2^29 (deterministic coding):
  // input 0 fires +1 at t = 2, 4, 6, 8, input 1 fires −1 at t = 4, 8. Layer h: F = 2 (V_th 4),
  // W = (4, 10), b = 0, so its drive is +4 at t = 2, 6 and 4 − 10 = −6 at t = 4, 8.
  //   IF:     t2 z 4 fire, v 0; t4 v −6; t6 v −2; t8 v −8: 1 spike, count 1, v −8.
  //   signed: t2 z 4 fire +1, v 0, c 1; t4 z −6 < 0, c 1: fire −1, v −6 + 4 = −2, c 0;
  //           t6 z 2, v 2; t8 z −4 < 0 but c 0: no spike, v −4. 2 spikes, net 0.
  // OUT (W = 1 on its 4 neurons) integrates the net count, ±1 per spike.
  for (const bool sgn : {false, true}) {
    SCOPED_TRACE(sgn ? "signed" : "IF");
    TinyLayer h{LayerKind::IF, 1, 2, {inputs(0, 2)}, {4, 10}, {0}, sgn};
    TinyLayer o{LayerKind::OUT, 4, 0, {from(0, 0, 1)}, {1, 1, 1, 1}, {0, 0, 0, 0}};
    auto p = test::tiny_program(2, {h, o}, 8, 8, 1, 1, 1);
    sim::GoldenCore core(p.nets[0]);
    sim::Counters c;
    core.run(test::fixed_batch(1, 1, 2, {int32_t{1} << 30, -(int32_t{1} << 29)}, {0}), c);
    EXPECT_EQ(c.input_spikes, 6u);
    EXPECT_EQ(core.state().v[0][0], sgn ? -4 : -8);
    EXPECT_EQ(core.state().acc[1][0], sgn ? 0 : 1);
    EXPECT_EQ(c.spikes_per_layer[0], sgn ? 2u : 1u);
    EXPECT_EQ(c.ac_per_layer[1], sgn ? 8u : 4u);  // a −1 spike costs its fan-out like a +1
    EXPECT_EQ(core.state().cnt[0].size(), sgn ? 1u : 0u);
    if (sgn) {
      EXPECT_EQ(core.state().cnt[0][0], 0u);
    }
  }
}

TEST(GoldenExact, SignedCountWrapsAt13Bits) {
  // tiny_programs.hpp, signed_count_wrap_program: 8192 spikes wrap the count to 0, so the
  // negative drive after them fires no −1.
  const isa::Program p = test::signed_count_wrap_program();
  sim::GoldenCore core(p.nets[0]);
  sim::Counters c;
  core.run(test::fixed_batch(1, 1, 1, {-2147483647}, {0}), c);
  EXPECT_EQ(c.input_spikes, 1u);
  EXPECT_EQ(c.spikes_per_layer[0], 8192u);
  EXPECT_EQ(core.state().cnt[0][0], 0u);
  EXPECT_EQ(core.state().v[0][0], -8);
  EXPECT_EQ(core.state().acc[1][0], 4096);
}

TEST(GoldenExact, VmemSaturatesAtBothRailsAndIsCounted) {
  // vmem_bits = 8: Vmem ∈ [−128, 127]; F = 6 (V_th = 64).
  // Neuron 0 bias +100: z = 100 → fire, v = 36; z = 136 → 127 (sat) → fire, v = 63;
  //   z = 163 → 127 (sat) → fire, v = 63.
  // Neuron 1 bias −100: z = −100; z = −200 → −128 (sat); z = −228 → −128 (sat).
  TinyLayer h{LayerKind::IF, 2, 6, {inputs(0, 1)}, {0, 0}, {100, -100}};
  auto p = test::tiny_program(1, {h, out4_from_layer0(2)}, 3, 3, 1, 1, 0, isa::Coding::DETERMINISTIC, 0, 8);
  sim::GoldenCore core(p.nets[0]);
  sim::Counters c;
  core.run(test::fixed_batch(1, 1, 1, {0}, {0}), c);
  EXPECT_EQ(core.state().v[0][0], 63);
  EXPECT_EQ(core.state().v[0][1], -128);
  EXPECT_EQ(c.saturations, 4u);
  EXPECT_EQ(c.spikes, 3u);
}

TEST(GoldenExact, AccSaturatesAtBothRails) {
  // One OUT layer with biases 2^31−1 and −2^31, run 9 times per step for 8191 steps
  // (73719 layer steps). k·(2^31−1) first exceeds 2^47−1 at k = 65537 and k·2^31 first goes
  // below −2^47 at k = 65537, so each neuron saturates on 73719 − 65536 = 8183 steps.
  isa::Program p = test::tiny_program(1, {TinyLayer{LayerKind::OUT, 4, 0, {inputs(0, 1)}, {0, 0, 0, 0},
                                                    {INT32_MAX, INT32_MIN, 0, 0}}},
                                      1, 1, 0, 0);
  auto& code = p.nets[0].code;
  code = {{isa::Op::CLR, 0, 0}, {isa::Op::SETT, 1, 8191}, {isa::Op::ENC, 0, 0}};
  for (int k = 0; k < 9; ++k) code.push_back({isa::Op::LAYER, 0, 0});
  code.push_back({isa::Op::LOOP, 2, 0});
  code.push_back({isa::Op::HALT, 0, 0});
  sim::GoldenCore core(p.nets[0]);
  sim::Counters c;
  core.run(test::fixed_batch(1, 1, 1, {0}, {0}), c);
  EXPECT_EQ(core.state().acc[0][0], num::kAccMax);
  EXPECT_EQ(core.state().acc[0][1], num::kAccMin);
  EXPECT_EQ(c.saturations, 2u * 8183);
  EXPECT_EQ(core.state().t_act[0], 8191);
}

// ETS on one ray of 3 samples, T_temp = 1, T = 2. σ neuron: bias 10, weight −20 from input 0.
// Sample 1 gets an input spike (Poisson, q = 2^31−1), so σq = max(10 − 20, 0) = 0 → stopped.
// δq = 3, 5, 7: L = 0 at sample 0, 30 after it, still 30 after sample 1 (σq = 0), so sample 2
// compares L = 30 with tau.
static sim::BackendResult ets_case(uint64_t tau) {
  TinyLayer o{LayerKind::OUT, 4, 0, {inputs(0, 1)}, {-20, 0, 0, 0}, {10, 1, 1, 1}};
  auto p = test::tiny_program(1, {o}, 2, 1, 0, 0, 1, isa::Coding::POISSON, tau);
  sim::GoldenBackend g(p);
  return g.run_fixed(test::fixed_batch(1, 3, 1, {0, num::kRateMax, 0}, {3, 5, 7}));
}

TEST(GoldenExact, EtsCutCrossedWithinOneLsb) {
  // Precondition of the case: the hash lets sample 1 (id 101) fire at step 1.
  ASSERT_LT(num::hash(1, 101, 0, 1) >> 1, static_cast<uint32_t>(num::kRateMax));
  {
    auto r = ets_case(31);  // L = 30 < 31: sample 2 continues
    EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{2, 1, 2}));
    EXPECT_EQ(r.raw[0], 20);  // two steps of bias 10
    EXPECT_EQ(r.raw[4], -10);
    EXPECT_EQ(r.raw[8], 20);
    EXPECT_EQ(r.counters.ets_stopped, 1u);
    EXPECT_EQ(r.counters.ets_continued, 2u);
    EXPECT_EQ(r.counters.sample_steps, 5u);
  }
  {
    auto r = ets_case(30);  // L = 30 ≥ 30: sample 2 stops
    EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{2, 1, 1}));
    EXPECT_EQ(r.raw[8], 10);
    EXPECT_EQ(r.counters.ets_stopped, 2u);
    EXPECT_EQ(r.counters.ets_continued, 1u);
    EXPECT_DOUBLE_EQ(r.values[8], 10.0);  // acc / (t_act 1 · 2^0)
  }
  {
    auto r = ets_case(0);  // L = 0 ≥ 0: everything stops after phase 1
    EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{1, 1, 1}));
    EXPECT_EQ(r.counters.ets_stopped, 3u);
  }
}

// An independent copy of the numerics.md hash, to catch a wiring error (seed, s, i, t order).
uint32_t ref_mix(uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

TEST(GoldenExact, PoissonEncoderSpikesFollowTheHash) {
  // OUT neuron σ counts input 0's signed spikes, neuron 1 input 1's.
  const uint32_t seed = 0xC0FFEE, T = 50;
  TinyLayer o{LayerKind::OUT, 4, 0, {inputs(0, 2)}, {1, 0, 0, 0, 0, 1, 0, 0}, {0, 0, 0, 0}};
  auto p = test::tiny_program(2, {o}, T, T, 0, 0, 1, isa::Coding::POISSON, 0, 32, 16, seed);
  const std::vector<num::Rate> q = {1 << 29, -(3 << 28), 0, num::kRateMax};
  sim::GoldenBackend g(p);
  auto r = g.run_fixed(test::fixed_batch(1, 2, 2, q, {0, 0}));
  for (uint32_t s = 0; s < 2; ++s)
    for (uint32_t i = 0; i < 2; ++i) {
      int64_t expect = 0;
      const num::Rate qi = q[s * 2 + i];
      const uint32_t mag = static_cast<uint32_t>(std::llabs(qi));
      for (uint32_t t = 1; t <= T; ++t) {
        const uint32_t h = ref_mix(ref_mix(ref_mix(ref_mix(seed) ^ (100 + s)) ^ i) ^ t);
        if ((h >> 1) < mag) expect += qi < 0 ? -1 : 1;
      }
      EXPECT_EQ(r.raw[s * 4 + i], expect) << "sample " << s << " input " << i;
    }
  EXPECT_EQ(r.counters.rng_calls, 2u * 2 * T);
  // rate 1/4 and 3/8 over 50 steps: counts are near 12.5 and −18.75, not 0 or saturated
  EXPECT_GT(r.raw[0], 4);
  EXPECT_LT(r.raw[1], -8);
  EXPECT_EQ(r.raw[5], 50);  // q = 2^31−1 fires unless the hash is 2^32−1 or 2^32−2
}

TEST(GoldenExact, DeterministicEncoderCountsFloorTq) {
  // numerics.md: spike count after T steps is floor(T·|q|/2^31), signed.
  // q = 2^30 (rate 1/2), T = 7 → 3; q = −2^30 → −3; q = 3·2^29 (3/4) → 5.
  TinyLayer o{LayerKind::OUT, 4, 0, {inputs(0, 3)}, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, {0, 0, 0, 0}};
  auto p = test::tiny_program(3, {o}, 7, 7, 0, 0, 1, isa::Coding::DETERMINISTIC);
  sim::GoldenBackend g(p);
  auto r = g.run_fixed(test::fixed_batch(1, 1, 3, {1 << 30, -(1 << 30), 3 << 29}, {0}));
  EXPECT_EQ(r.raw[0], 3);
  EXPECT_EQ(r.raw[1], -3);
  EXPECT_EQ(r.raw[2], 5);
  EXPECT_EQ(r.counters.input_spikes, 11u);
  EXPECT_EQ(r.counters.rng_calls, 0u);
}

// One ray of one sample with these float inputs, δ = 0.5, id 7.
sim::SampleBatch one_sample(std::vector<float> x) {
  sim::SampleBatch b;
  b.n_rays = 1;
  b.samples_per_ray = 1;
  b.n_inputs = static_cast<int>(x.size());
  b.inputs = std::move(x);
  b.delta = {0.5f};
  b.sample_id = {7};
  return b;
}

TEST(GoldenExact, QuantizeInputsUsesLambdaPerGroup) {
  // λ = 2 for input 0: x = 1.0 → rate 1/2 → q = 2^30. Input 1 in no group: λ = 1, x = −0.25 → −2^29.
  TinyLayer o{LayerKind::OUT, 4, 0, {inputs(0, 2)}, {1, 0, 0, 0, 0, 1, 0, 0}, {0, 0, 0, 0}};
  auto p = test::tiny_program(2, {o}, 8, 8, 0, 0, 1);
  p.meta["nets"][0]["groups"] = {{{"name", "g"}, {"begin", 0}, {"n", 1}, {"lambda", 2.0}}};
  sim::SampleBatch b = one_sample({1.0f, -0.25f});
  auto f = sim::quantize_inputs(b, p);
  EXPECT_EQ(f.in[0], 1 << 30);
  EXPECT_EQ(f.in[1], -(1 << 29));
  EXPECT_EQ(f.delta[0], 2048);  // 0.5 · 2^12
  sim::GoldenBackend g(p);
  auto r = g.run(b);
  EXPECT_EQ(r.raw[0], 4);   // floor(8 · 1/2)
  EXPECT_EQ(r.raw[1], -2);  // floor(8 · 1/4), negative
  EXPECT_DOUBLE_EQ(r.values[0], 0.5);
  b.inputs[0] = NAN;
  EXPECT_THROW(sim::quantize_inputs(b, p), Error);
}

TEST(GoldenExact, DirectInputLayerRatesByHand) {
  // Issue 13, --input-layer direct: 2 raw inputs, a host layer of 3 neurons at F = 4 (W, b in
  // units of 2^-4), whose currents become inputs 2..4. Raw q = (2^30, −2^29) (x = 0.5, −0.25).
  //   o0: W = (8, 0),  b = 0   → 8·2^30 / 2^4 = 2^29 (rate 1/4)
  //   o1: W = (0, 16), b = 1   → (−16·2^29 + 2^31) / 2^4 = −2^29 + 2^27 < 0 → 0 (no spikes)
  //   o2: W = (16, 0), b = 16  → (16·2^30 + 16·2^31) / 2^4 = 3·2^30 > rate 1 → kRateMax
  // The OUT layer reads o0 and o2: deterministic counts at T = 8 are floor(8/4) = 2 and 7.
  TinyLayer o{LayerKind::OUT, 4, 0, {inputs(2, 3)}, {1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0}, {0, 0, 0, 0}};
  auto p = test::tiny_program(5, {o}, 8, 8, 0, 0, 1);
  p.meta["nets"][0]["direct"] = {{"name", "d"}, {"n_out", 3}, {"F", 4}, {"src", {{0, 2}}},
                                 {"W", {8, 0, 16, 0, 16, 0}}, {"b", {0, 1, 16}}};
  EXPECT_EQ(isa::raw_inputs(p, 0), 2u);
  sim::SampleBatch b = one_sample({0.5f, -0.25f});
  const auto f = sim::quantize_inputs(b, p);
  ASSERT_EQ(f.n_inputs, 5);
  EXPECT_EQ(f.in[2], 1 << 29);
  EXPECT_EQ(f.in[3], 0);
  EXPECT_EQ(f.in[4], num::kRateMax);
  // Round half away from zero: W = (1, 0), q = 2^30 + 2^3 (x/λ slightly above ½), F = 4: 2^26 + ½ → 2^26 + 1.
  isa::DirectLayer d;
  d.n_out = 1;
  d.F = 4;
  d.src = {{0, 1}};
  d.W = {1};
  d.b = {0};
  const num::Rate q[1] = {(1 << 30) + 8};
  num::Rate out[1] = {0};
  sim::direct_rates(d, q, out);
  EXPECT_EQ(out[0], (1 << 26) + 1);
  sim::GoldenBackend g(p);
  const auto r = g.run(b);
  EXPECT_EQ(r.raw[0], 2);
  EXPECT_EQ(r.raw[1], 7);
  EXPECT_EQ(r.counters.input_spikes, 2u + 7u + 4u + 2u);  // o0, o2, x0 (rate ½), x1 (−¼)
  b.n_inputs = 5;  // the full encoder width is not what the host gives
  b.inputs = {0, 0, 0, 0, 0};
  EXPECT_THROW(sim::quantize_inputs(b, p), Error);
  p.meta["nets"][0]["direct"]["W"] = {8, 0, 16};  // wrong size: one clear error
  b.n_inputs = 2;
  b.inputs = {0.5f, -0.25f};
  EXPECT_THROW(sim::quantize_inputs(b, p), Error);
}

}  // namespace
}  // namespace spikenerf
