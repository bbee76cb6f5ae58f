// Numerical hard cases on the fixed-point backends (issue 9, cases 1, 3, 4, 7, 8, 10, 11):
// golden, and systemc and rtl when they are built (robust::fixed_backends). Each case checks
// exact numbers from an independent model written here, and that every backend agrees bit for
// bit. The float reference runs the same network (robust::snn_of) where it applies.
#include "compiler/passes/calibrate.hpp"
#include "sim/common/decode_output.hpp"
#include "sim/reference/reference_backend.hpp"
#include "tests/robustness/helpers.hpp"
#include "workloads/nerf/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace spikenerf;
using isa::LayerKind;
using robust::from;
using robust::inputs;

namespace {

// Runs `b` on every fixed backend and checks they agree (raw outputs, t_act and the counters
// every backend must count identically); returns golden's result.
sim::BackendResult run_all(const isa::Program& p, const sim::FixedBatch& b, bool with_rtl = true) {
  const auto backends = robust::fixed_backends(p, with_rtl);
  sim::BackendResult ref;
  for (size_t k = 0; k < backends.size(); ++k) {
    sim::BackendResult r = backends[k].run(b);
    if (k == 0) {
      ref = r;
      continue;
    }
    const std::string& n = backends[k].name;
    EXPECT_EQ(r.raw, ref.raw) << n << " differs from golden";
    EXPECT_EQ(r.t_actual, ref.t_actual) << n << " differs from golden";
    EXPECT_EQ(r.counters.saturations, ref.counters.saturations) << n;
    EXPECT_EQ(r.counters.spikes, ref.counters.spikes) << n;
    EXPECT_EQ(r.counters.input_spikes, ref.counters.input_spikes) << n;
    EXPECT_EQ(r.counters.ets_stopped, ref.counters.ets_stopped) << n;
    EXPECT_EQ(r.counters.ets_continued, ref.counters.ets_continued) << n;
  }
  return ref;
}

sim::SampleBatch float_batch(const sim::FixedBatch& f, const std::vector<double>& delta) {
  sim::SampleBatch b;
  b.n_rays = f.n_rays;
  b.samples_per_ray = f.samples_per_ray;
  b.n_inputs = f.n_inputs;
  for (auto q : f.in) b.inputs.push_back(static_cast<float>(std::ldexp(static_cast<double>(q), -31)));
  for (double d : delta) b.delta.push_back(static_cast<float>(d));
  b.sample_id = f.sample_id;
  return b;
}

// OUT layer `n_out` = 4 counting spikes of `src` one to one (weight 1, F = 0).
robust::Layer counter_out(isa::Segment src) {
  robust::Layer L{LayerKind::OUT, 4, 0, {src}, std::vector<int16_t>(src.n * 4, 0), {0, 0, 0, 0}};
  for (uint32_t j = 0; j < src.n && j < 4; ++j) L.W[j * 4 + j] = 1;
  return L;
}

}  // namespace

// ---- case 8: IF edge cases ----
// Layer 0 (V_th = 2^10 = 1024), one input that spikes only at step 4 (deterministic rate 1/4,
// T = 7), neuron by neuron:
//   n0  bias exactly V_th: z = V_th fires every step and resets to exactly 0;
//   n1  one input of 3.5·V_th in a single step: one spike per step (never more), the residual
//       drains 2560 → 1536 → 512 and 0.5·V_th stays;
//   n2  bias −700 and a −V_th input: never fires, v = 7·(−700) − 1024 exactly (no reset);
//   n3  fires on its bias, then a −2·V_th input pushes it to −V_th: reset by subtraction keeps
//       the negative residual, it recovers and fires again.
// Conservation: Σ input = spikes·V_th + v_T for every neuron.
TEST(HardCases, C08_IfThresholdOvershootAndNegativeResidual) {
  const robust::Layer l0{LayerKind::IF, 4, 10, {inputs(0, 1)}, {0, 3584, -1024, -2048}, {1024, 0, -700, 1024}};
  robust::NetOptions o;
  o.T = o.t_temp = 7;
  o.sigma_layer = o.rgb_layer = 1;
  o.rgb_neuron = 1;
  const isa::Program p = robust::program(1, {l0, counter_out(from(0, 0, 4))}, o);
  const sim::FixedBatch b = robust::fixed_batch(1, 1, 1, {1 << 29}, {0});
  const sim::BackendResult r = run_all(p, b);
  EXPECT_EQ(r.raw, (std::vector<int64_t>{7, 3, 0, 5}));
  EXPECT_EQ(r.t_actual, (std::vector<uint16_t>{7}));

  // The membrane potentials after step 7 (golden exposes the state).
  sim::GoldenBackend g(p);
  const sim::GoldenCore* core = nullptr;
  g.run_fixed(b, &core);
  EXPECT_EQ(core->state().v[0], (std::vector<num::Vmem>{0, 512, -5924, 0}));
  const int64_t in[4] = {7 * 1024, 3584, 7 * -700 - 1024, 7 * 1024 - 2048};
  for (int o2 = 0; o2 < 4; ++o2)
    EXPECT_EQ(in[o2], r.raw[static_cast<size_t>(o2)] * 1024 + core->state().v[0][static_cast<size_t>(o2)]) << "neuron " << o2;
  EXPECT_EQ(r.counters.saturations, 0u);

  // The float reference (V_th = 1) gives the same spike counts.
  sim::ReferenceBackend ref(robust::snn_of(p));
  const sim::BackendResult rf = ref.run(float_batch(b, {0}));
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(rf.values[static_cast<size_t>(k)], r.values[static_cast<size_t>(k)]) << k;
}

// ---- case 7: accumulator saturation at maximum fan-in ----
// 65535 inputs at the largest rate (Poisson: each fires unless its hash is 2^31−1), weights
// ±(2^15) and biases ±2^31: every step drives IF n0 above and n1 below the 32-bit range. The
// clamp fires (and is counted) at every step, v never wraps. The OUT accumulator at the same
// fan-in cannot saturate within T ≤ 8191 steps (below), so it must stay exact.
TEST(HardCases, C07_SaturationAtMaxFanInIsCountedNeverWrapped) {
  constexpr uint32_t N = num::kMaxFanIn;
  constexpr uint32_t T = 4;
  robust::Layer l0{LayerKind::IF, 2, 30, {inputs(0, N)}, {}, {std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min()}};
  for (uint32_t j = 0; j < N; ++j) l0.W.insert(l0.W.end(), {32767, -32768});
  robust::Layer l1 = counter_out(from(0, 0, 2));
  robust::Layer l2{LayerKind::OUT, 4, 0, {inputs(0, N)}, {}, {std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min(), 0, 0}};
  for (uint32_t j = 0; j < N; ++j) l2.W.insert(l2.W.end(), {32767, -32768, 0, 0});
  robust::NetOptions o;
  o.T = o.t_temp = T;
  o.sigma_layer = 1;
  o.rgb_layer = 2;
  o.coding = isa::Coding::POISSON;
  o.seed = 0xC0FFEE;
  const isa::Program p = robust::program(N, {l0, l1, l2}, o);
  const int P = 2;
  const sim::FixedBatch b = robust::fixed_batch(1, P, static_cast<int>(N), std::vector<num::Rate>(size_t{P} * N, num::kRateMax), {0, 0});

  // Independent model: exact int64 sums, one clamp per neuron per step.
  const int64_t hi = num::vmem_max(32), lo = num::vmem_min(32), thr = int64_t{1} << 30;
  uint64_t sats = 0;
  std::vector<int64_t> raw;
  for (int s = 0; s < P; ++s) {
    int64_t v0 = 0, v1 = 0, spikes0 = 0, acc0 = 0, acc1 = 0;
    for (uint32_t t = 1; t <= T; ++t) {
      int64_t n_t = 0;
      for (uint32_t i = 0; i < N; ++i) n_t += num::poisson_spike(o.seed, b.sample_id[s], i, t, num::kRateMax);
      ASSERT_GT(n_t, 60000);
      int64_t z0 = v0 + std::numeric_limits<int32_t>::max() + 32767 * n_t;
      int64_t z1 = v1 + std::numeric_limits<int32_t>::min() - 32768 * n_t;
      sats += (z0 > hi) + (z1 < lo);
      z0 = std::min(z0, hi);
      z1 = std::max(z1, lo);
      if (z0 >= thr) ++spikes0, z0 -= thr;
      ASSERT_LT(z1, thr);
      v0 = z0;
      v1 = z1;
      acc0 += std::numeric_limits<int32_t>::max() + 32767 * n_t;
      acc1 += std::numeric_limits<int32_t>::min() - 32768 * n_t;
    }
    EXPECT_EQ(v0, (int64_t{1} << 30) - 1);  // pinned at the top, never wrapped negative
    EXPECT_EQ(v1, lo);
    raw.insert(raw.end(), {spikes0, acc0, acc1, 0});
  }
  EXPECT_EQ(sats, uint64_t{2} * T * P);  // every neuron-step clamps

  // rtl's compiled-in MaxIn (128) cannot hold 65535 inputs: it is left out by name here, and
  // must refuse the program with an error rather than run it.
  const sim::BackendResult r = run_all(p, b, /*with_rtl=*/false);
#ifdef SPIKENERF_ROBUST_RTL
  {
    isa::Program pr = p;
    const arch::ArchSpec a = arch::load_arch_named(rtl::rtl_limits().arch);
    pr.arch_hash = arch::arch_hash(a);
    EXPECT_FALSE(robust::error_of([&] { const rtl::RtlBackend rb(pr, a); }).empty());
  }
#endif
  EXPECT_EQ(r.counters.saturations, sats);
  EXPECT_EQ(r.raw, raw);
  sim::GoldenBackend g(p);
  const sim::GoldenCore* core = nullptr;
  g.run_fixed(b, &core);
  EXPECT_EQ(core->state().v[0], (std::vector<num::Vmem>{(1 << 30) - 1, std::numeric_limits<int32_t>::min(),
                                                        (1 << 30) - 1, std::numeric_limits<int32_t>::min()}));

  // Why the OUT accumulator is exact here: its per-step increment is bounded by
  // |bias| + fan_in·2^15 < 2^32, and T ≤ 8191 < 2^13 steps, so |acc| < 2^45 < 2^47 = Acc range.
  const int64_t per_step = (int64_t{1} << 31) + int64_t{num::kMaxFanIn} * 32768;
  EXPECT_LT(per_step * int64_t{isa::kMaxStep}, num::kAccMax);
}

// ---- case 1: σ·δ at its maximum: the log-transmittance saturates, never wraps ----
// σ layer bias 2^31−1 every step for T_temp = 8190 steps gives σq = 8190·(2^31−1), and
// δ = 0xFFFF (the largest Q4.12) each sample: σq·δ ≈ 1.15e18 per sample. With tau = 2^63−1
// (the largest the loader accepts), L saturates at exactly 2^63−1 = tau after the 8th sample,
// so every later sample stops; a wrapping u64 would come back below tau at the 17th and let it
// continue.
TEST(HardCases, C01_LogTransmittanceSaturatesAtMaxSigmaDelta) {
  constexpr uint32_t T = isa::kMaxStep, Tt = isa::kMaxStep - 1;
  const robust::Layer sig{LayerKind::OUT, 4, 0, {inputs(0, 1)}, {0, 0, 0, 0}, {std::numeric_limits<int32_t>::max(), 0, 0, 0}};
  robust::NetOptions o;
  o.T = T;
  o.t_temp = Tt;
  o.tau = num::kLogTMax;
  const isa::Program p = robust::program(1, {sig}, o);
  const int S = 24;
  const sim::FixedBatch b = robust::fixed_batch(1, S, 1, std::vector<num::Rate>(S, 0), std::vector<num::Delta>(S, 0xFFFF));

  const unsigned __int128 c = static_cast<unsigned __int128>(uint64_t{Tt} * 2147483647u) * 0xFFFF;
  int kstar = 0;
  while (static_cast<unsigned __int128>(kstar) * c < num::kLogTMax) ++kstar;
  ASSERT_EQ(kstar, 9);
  ASSERT_LT(static_cast<unsigned __int128>(17) * c % (static_cast<unsigned __int128>(1) << 64), num::kLogTMax);

  const sim::BackendResult r = run_all(p, b);
  for (int k = 0; k < S; ++k) EXPECT_EQ(r.t_actual[static_cast<size_t>(k)], k < kstar ? T : Tt) << "sample " << k;
  EXPECT_EQ(r.counters.ets_continued, static_cast<uint64_t>(kstar));
  EXPECT_EQ(r.counters.ets_stopped, static_cast<uint64_t>(S - kstar));
  EXPECT_EQ(r.raw[0], int64_t{T} * 2147483647);  // continuing samples integrate to T
  EXPECT_EQ(r.raw[4 * kstar], int64_t{Tt} * 2147483647);

  // The primitive itself: saturating, including the largest σq·δq from the largest L.
  EXPECT_EQ(num::logt_add(num::kLogTMax, num::kAccMax, 0xFFFF), num::kLogTMax);
  EXPECT_EQ(num::logt_add(num::kLogTMax - 1, 1, 1), num::kLogTMax);
  EXPECT_EQ(num::logt_add(num::kLogTMax - 2, 1, 1), num::kLogTMax - 1);
  EXPECT_EQ(num::logt_add(0, num::kAccMax, 0xFFFF), static_cast<uint64_t>(num::kAccMax) * 0xFFFF);
  // The decoded σ of the largest accumulator stays finite.
  EXPECT_TRUE(std::isfinite(sim::decode_output(num::kAccMax, 1, 0)));
}

// tau = 0: L ≥ 0 always, so every sample stops at T_temp, the first included.
TEST(HardCases, C01_TauZeroStopsEverySample) {
  const robust::Layer sig{LayerKind::OUT, 4, 0, {inputs(0, 1)}, {0, 0, 0, 0}, {5, 0, 0, 0}};
  robust::NetOptions o;
  o.T = 6;
  o.t_temp = 3;
  o.tau = 0;
  const isa::Program p = robust::program(1, {sig}, o);
  const sim::BackendResult r = run_all(p, robust::fixed_batch(2, 3, 1, std::vector<num::Rate>(6, 0), std::vector<num::Delta>(6, 4096)));
  EXPECT_EQ(r.t_actual, std::vector<uint16_t>(6, 3));
  EXPECT_EQ(r.counters.ets_stopped, 6u);
}

// ---- case 3: 1024 steps at zero density: T stays exactly 1 ----
// 1023 samples with σ = 0 (they stop themselves, σq = 0) add nothing to L, so the 1024th, the
// only dense one, still sees L = 0 < tau = 1 (the smallest cut) and continues.
TEST(HardCases, C03_ThousandZeroDensitySamplesKeepTransmittanceOne) {
  const int S = 1024;
  robust::NetOptions o;
  o.T = 4;
  o.t_temp = 2;
  o.tau = 1;
  const isa::Program p = robust::program(1, {counter_out(inputs(0, 1))}, o);
  std::vector<num::Rate> in(S, 0);
  in[S - 1] = num::kRateMax;  // deterministic: fires from step 2 on, σq = 1 at T_temp
  const sim::BackendResult r = run_all(p, robust::fixed_batch(1, S, 1, in, std::vector<num::Delta>(S, 0xFFFF)));
  EXPECT_EQ(r.counters.ets_stopped, uint64_t{S - 1});
  EXPECT_EQ(r.counters.ets_continued, 1u);
  EXPECT_EQ(r.t_actual[S - 1], 4);
  EXPECT_EQ(r.t_actual[0], 2);
  EXPECT_EQ(r.raw[4 * (S - 1)], 3);  // spikes at steps 2, 3, 4
}

// ---- case 4: the cut crossed within one LSB ----
// σq = 6 for every sample, δq = {1024, 2048, 512, 4096}: L = 0, 6144, 18432, 21504 before
// samples 0..3. tau = 18431 and 18432 stop sample 2; tau = 18433 lets it through and stops 3.
// The float reference in its hardware form (Σσδ ≥ τ) moves at the same ulp: τ = 2.25 and the
// float just below stop sample 2, the float just above stops sample 3.
TEST(HardCases, C04_TransmittanceCutWithinOneLsb) {
  const robust::Layer sig{LayerKind::OUT, 4, 0, {inputs(0, 1)}, {0, 0, 0, 0}, {3, 0, 0, 0}};
  const std::vector<num::Delta> dq = {1024, 2048, 512, 4096};
  const std::vector<double> df = {0.25, 0.5, 0.125, 1.0};
  for (const auto& [tau, stop_at] : std::vector<std::pair<uint64_t, int>>{{18431, 2}, {18432, 2}, {18433, 3}}) {
    robust::NetOptions o;
    o.T = 3;
    o.t_temp = 2;
    o.tau = tau;
    const isa::Program p = robust::program(1, {sig}, o);
    const sim::FixedBatch b = robust::fixed_batch(1, 4, 1, {0, 0, 0, 0}, dq);
    const sim::BackendResult r = run_all(p, b);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(r.t_actual[static_cast<size_t>(k)], k < stop_at ? 3 : 2) << "tau " << tau << " sample " << k;
  }
  robust::NetOptions o;
  o.T = 3;
  o.t_temp = 2;
  o.tau = 18432;
  const ir::SnnModel m = robust::snn_of(robust::program(1, {sig}, o));
  ASSERT_EQ(m.tau, 2.25);
  const sim::FixedBatch fb = robust::fixed_batch(1, 4, 1, {0, 0, 0, 0}, dq);
  for (const auto& [tau, stop_at] : std::vector<std::pair<double, int>>{
           {std::nextafter(2.25, 0.0), 2}, {2.25, 2}, {std::nextafter(2.25, 3.0), 3}}) {
    sim::ReferenceOptions ro;
    ro.ets = sim::EtsForm::TAU;
    ro.tau = tau;
    sim::ReferenceBackend ref(m, ro);
    const sim::BackendResult r = ref.run(float_batch(fb, df));
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(r.t_actual[static_cast<size_t>(k)], k < stop_at ? 3 : 2) << "reference tau " << tau << " sample " << k;
  }
}

// ---- case 10: the encoders ----
namespace {
isa::Program encoder_program(isa::Coding c, uint32_t T) {
  robust::NetOptions o;
  o.T = o.t_temp = T;
  o.coding = c;
  o.seed = 0x5EED1234;
  o.rgb_neuron = 1;
  // out0 counts input 0, out1..3 count inputs 1..3: the signed spike count of every input.
  robust::Layer out{LayerKind::OUT, 4, 0, {inputs(0, 4)}, std::vector<int16_t>(16, 0), {0, 0, 0, 0}};
  for (int j = 0; j < 4; ++j) out.W[static_cast<size_t>(j * 4 + j)] = 1;
  return robust::program(4, {out}, o);
}
// Inputs x/λ with the edge values first (0, the smallest rate, ±1 which clamps to ±(2^31−1),
// ±1/2, a value that rounds), then deterministic pseudo-random ones in [−1, 1].
std::vector<float> edge_inputs(int n) {
  std::vector<float> x = {0.f, 0x1p-31f, -0x1p-31f, 1.f, -1.f, 0.5f, -0.5f, 0.5f + 0x1p-24f, 0x1.8p-30f, -0.999f};
  uint32_t h = 99;
  while (static_cast<int>(x.size()) < n) {
    h = num::mix(h + 1);
    x.push_back(static_cast<float>(h) / 2147483648.f - 1.f);
  }
  x.resize(static_cast<size_t>(n));
  return x;
}
// The host path every fixed backend uses: floats → quantize_inputs → FixedBatch.
sim::SampleBatch make_batch(int R, int S, int n_in, std::vector<float> x, float delta, uint32_t first_id) {
  sim::SampleBatch b;
  b.n_rays = R;
  b.samples_per_ray = S;
  b.n_inputs = n_in;
  b.inputs = std::move(x);
  b.delta.assign(static_cast<size_t>(R * S), delta);
  for (int i = 0; i < R * S; ++i) b.sample_id.push_back(first_id + static_cast<uint32_t>(i));
  return b;
}
}  // namespace

// Poisson with a fixed seed: every backend produces exactly the spikes of the hash
// (docs/numerics.md) — the same count per input as the spec formula evaluated here.
TEST(HardCases, C10_PoissonEncoderIdenticalOnEveryBackend) {
  constexpr uint32_t T = 64;
  const isa::Program p = encoder_program(isa::Coding::POISSON, T);
  const int R = 4, S = 8, P = R * S;
  const sim::SampleBatch fb = make_batch(R, S, 4, edge_inputs(P * 4), 0.025f, 7000);
  const sim::FixedBatch b = sim::quantize_inputs(fb, p);
  ASSERT_EQ(b.in[3], num::kRateMax);
  const sim::BackendResult r = run_all(p, b);
  uint64_t spikes = 0;
  for (int s = 0; s < P; ++s)
    for (uint32_t i = 0; i < 4; ++i) {
      int64_t cnt = 0;
      for (uint32_t t = 1; t <= T; ++t) {
        const int sp = num::poisson_spike(0x5EED1234, b.sample_id[static_cast<size_t>(s)], i, t, b.in[static_cast<size_t>(s) * 4 + i]);
        cnt += sp;
        spikes += sp != 0;
      }
      EXPECT_EQ(r.raw[static_cast<size_t>(s) * 4 + i], cnt) << "sample " << s << " input " << i;
    }
  EXPECT_EQ(r.counters.input_spikes, spikes);
  // The float reference draws the same spikes.
  sim::ReferenceBackend ref(robust::snn_of(p));
  const sim::BackendResult rf = ref.run(fb);
  EXPECT_EQ(rf.counters.input_spikes, spikes);
  for (size_t k = 0; k < rf.values.size(); ++k) EXPECT_DOUBLE_EQ(rf.values[k], r.values[k]) << k;
}

// The deterministic encoder: floor(T·|q|/2^31) spikes signed like q, so the rate error is < 1/T.
TEST(HardCases, C10_DeterministicEncoderRateErrorBelowOneOverT) {
  for (uint32_t T : {1u, 7u, 64u, 255u}) {
    const isa::Program p = encoder_program(isa::Coding::DETERMINISTIC, T);
    const int P = 16;
    const sim::SampleBatch fb = make_batch(1, P, 4, edge_inputs(P * 4), 0.f, 1);
    const sim::FixedBatch b = sim::quantize_inputs(fb, p);
    const sim::BackendResult r = run_all(p, b);
    for (size_t k = 0; k < b.in.size(); ++k) {
      const int64_t q = b.in[k], mag = q < 0 ? -q : q;
      const int64_t cnt = static_cast<int64_t>((uint64_t{T} * static_cast<uint64_t>(mag)) >> 31) * (q < 0 ? -1 : 1);
      EXPECT_EQ(r.raw[k], cnt) << "T " << T << " q " << q;
      EXPECT_LT(std::fabs(static_cast<double>(r.raw[k]) / T - std::ldexp(static_cast<double>(q), -31)), 1.0 / T);
    }
    sim::ReferenceBackend ref(robust::snn_of(p));
    const sim::BackendResult rf = ref.run(fb);
    for (size_t k = 0; k < rf.values.size(); ++k) EXPECT_DOUBLE_EQ(rf.values[k], r.values[k]) << "T " << T << " " << k;
  }
}

// ---- case 11: no state leaks from one packet into the next ----
// A packet that stops samples at ETS, saturates and leaves residuals, then a different packet
// on the same backend object: the second result equals a fresh backend's, field by field.
TEST(HardCases, C11_NoStateLeaksIntoTheNextPacket) {
  robust::Layer l0{LayerKind::IF, 2, 4, {inputs(0, 2)}, {30000, -30000, 7, 9}, {1000, -1000}};
  robust::Layer sig = counter_out(from(0, 0, 2));
  sig.b = {1, 0, 0, 0};
  robust::NetOptions o;
  o.T = 9;
  o.t_temp = 4;
  o.tau = 40;
  o.vmem_bits = 12;
  o.sigma_layer = o.rgb_layer = 1;
  o.rgb_neuron = 1;
  o.coding = isa::Coding::POISSON;
  const isa::Program p = robust::program(2, {l0, sig}, o);
  const sim::FixedBatch a = sim::quantize_inputs(make_batch(3, 5, 2, edge_inputs(30), 2.2f, 1), p);
  std::vector<num::Rate> qb(2 * 2 * 4, num::kRateMax / 3);
  const sim::FixedBatch bb = robust::fixed_batch(2, 4, 2, qb, std::vector<num::Delta>(8, 3), 500);

  // rtl included: two RtlBackend instances alive at once (used and fresh) once hung on teardown
  // (issue 7, fixed in rtl/tb/verilated_model.hpp; tests/rtl/test_rtl_instances.cpp).
  auto used = robust::fixed_backends(p);
  for (auto& be : used) {
    const sim::BackendResult ra = be.run(a);
    EXPECT_GT(ra.counters.saturations, 0u) << be.name;  // the first packet leaves extreme state
    EXPECT_GT(ra.counters.ets_stopped, 0u) << be.name;
    const sim::BackendResult second = be.run(bb);
    const sim::BackendResult fresh = robust::fixed_backends(p).at(&be - used.data()).run(bb);
    EXPECT_EQ(second.raw, fresh.raw) << be.name;
    EXPECT_EQ(second.t_actual, fresh.t_actual) << be.name;
    EXPECT_EQ(second.counters.spikes, fresh.counters.spikes) << be.name;
    EXPECT_EQ(second.counters.saturations, fresh.counters.saturations) << be.name;
    EXPECT_EQ(second.counters.ets_stopped, fresh.counters.ets_stopped) << be.name;
    EXPECT_EQ(second.counters.samples, 8u) << be.name;  // counters are per run, not carried over
  }
}

// Counters over a 4K frame, from real counts. The vanilla network's graph (trunk with its skip
// input, σ, view and rgb heads) with every weight +1 and every bias at the threshold, inputs at
// the maximum deterministic rate: every input and every neuron spikes at every step, the most
// any counter can grow. Every backend runs one sample at T = 2 and T = 3; the difference is one
// step's worth of each counter, measured. Rendering 3840×2160 rays × (64 + 128) samples at the
// largest T (8191), each counter still fits its own type in sim::Counters, which the host
// accumulates over packets (Counters::add); and a sample really runs to t_act = 8191.
namespace {
struct CounterRow {
  std::string name;
  uint64_t at2, at3;
  unsigned __int128 max;  // of the field's own type
};

std::vector<CounterRow> counter_rows(const sim::Counters& a, const sim::Counters& b) {
  std::vector<CounterRow> v;
#define SPIKENERF_ROW(f) v.push_back({#f, a.f, b.f, std::numeric_limits<decltype(sim::Counters::f)>::max()})
  SPIKENERF_ROW(samples);
  SPIKENERF_ROW(sample_steps);
  SPIKENERF_ROW(input_spikes);
  SPIKENERF_ROW(spikes);
  SPIKENERF_ROW(ac);
  SPIKENERF_ROW(bias_add);
  SPIKENERF_ROW(saturations);
  SPIKENERF_ROW(ets_stopped);
  SPIKENERF_ROW(ets_continued);
  SPIKENERF_ROW(weight_reads);
  SPIKENERF_ROW(vmem_reads);
  SPIKENERF_ROW(vmem_writes);
  SPIKENERF_ROW(rng_calls);
  SPIKENERF_ROW(cycles);
#undef SPIKENERF_ROW
  const auto vmax = std::numeric_limits<decltype(sim::Counters::ac_per_layer)::value_type>::max();
  for (size_t l = 0; l < b.ac_per_layer.size(); ++l)
    v.push_back({fmt::format("ac_per_layer[{}]", l), a.ac_per_layer.at(l), b.ac_per_layer[l], vmax});
  for (size_t l = 0; l < b.spikes_per_layer.size(); ++l)
    v.push_back({fmt::format("spikes_per_layer[{}]", l), a.spikes_per_layer.at(l), b.spikes_per_layer[l], vmax});
  for (const auto& [k, n] : b.busy) v.push_back({"busy." + k, a.busy.count(k) ? a.busy.at(k) : 0, n, vmax});
  for (const auto& [k, n] : b.stalls) v.push_back({"stalls." + k, a.stalls.count(k) ? a.stalls.at(k) : 0, n, vmax});
  return v;
}
}  // namespace

TEST(HardCases, C11_CountersDoNotOverflowOverA4kFrame) {
  const nerf::PEConfig pe;
  const passes::AnnGraph g = passes::ann_graph(nerf::make_network(nerf::preset("vanilla"), pe, 600.f, 1), pe, "coarse");
  std::vector<robust::Layer> layers;
  uint64_t hidden = 0;
  for (const auto& L : g.net.layers) {
    robust::Layer r;
    r.kind = L.kind == ir::SnnLayerKind::IF ? LayerKind::IF : LayerKind::OUT;
    r.n_out = static_cast<uint32_t>(L.n_out);
    for (const auto& sg : L.src)
      r.src.push_back(sg.src == ir::SegSource::INPUT ? inputs(sg.begin, sg.n) : from(sg.layer, sg.begin, sg.n));
    r.W.assign(static_cast<size_t>(L.fan_in()) * r.n_out, 1);
    r.b.assign(r.n_out, 1);  // V_th = 2^0 = 1: fires at every step
    if (r.kind == LayerKind::IF) hidden += r.n_out;
    layers.push_back(r);
  }
  const uint32_t n_in = static_cast<uint32_t>(g.net.n_inputs);
  auto run = [&](uint32_t T) {
    robust::NetOptions o;
    o.T = T;
    o.t_temp = 1;
    o.tau = uint64_t{1} << 62;  // no sample stops: every one runs all T steps
    o.sigma_layer = static_cast<uint32_t>(g.net.out.sigma_layer);
    o.rgb_layer = static_cast<uint32_t>(g.net.out.rgb_layer);
    o.rgb_neuron = static_cast<uint32_t>(g.net.out.rgb_neuron);
    const isa::Program p = robust::program(n_in, layers, o);
    const auto b = robust::fixed_batch(1, 1, static_cast<int>(n_in), std::vector<num::Rate>(n_in, num::kRateMax), {1});
    std::vector<std::pair<std::string, sim::Counters>> out;
    for (auto& be : robust::fixed_backends(p)) {
      const sim::BackendResult r = be.run(b);
      EXPECT_EQ(r.t_actual, std::vector<uint16_t>{static_cast<uint16_t>(T)}) << be.name;
      out.emplace_back(be.name, r.counters);
    }
    return out;
  };
  const auto r2 = run(2), r3 = run(3);
  ASSERT_EQ(r2.size(), r3.size());
  const unsigned __int128 frame = static_cast<unsigned __int128>(3840) * 2160 * (64 + 128);
  for (size_t k = 0; k < r3.size(); ++k) {
    const std::string& name = r3[k].first;
    const sim::Counters& a = r2[k].second;
    const sim::Counters& b = r3[k].second;
    // The worst case is reached: one step is every synapse once, every neuron and input once.
    EXPECT_EQ(b.ac - a.ac, passes::graph_macs_per_sample(g.net)) << name;
    EXPECT_EQ(b.spikes - a.spikes, hidden) << name;
    EXPECT_EQ(b.input_spikes - a.input_spikes, n_in) << name;
    for (const auto& row : counter_rows(a, b)) {
      ASSERT_GE(row.at3, row.at2) << name << " " << row.name;
      const unsigned __int128 per_sample = row.at3 + static_cast<unsigned __int128>(isa::kMaxStep - 3) * (row.at3 - row.at2);
      EXPECT_LT(frame * per_sample, row.max) << name << " " << row.name << " over a 4K frame: "
                                               << static_cast<double>(frame * per_sample);
    }
  }
  // t_act of a sample that runs the largest T (one IF layer, one OUT layer).
  robust::Layer l0{LayerKind::IF, 4, 0, {inputs(0, 2)}, std::vector<int16_t>(8, 1), std::vector<int32_t>(4, 1)};
  robust::NetOptions o;
  o.T = isa::kMaxStep;
  o.t_temp = isa::kMaxStep;
  o.sigma_layer = o.rgb_layer = 1;
  o.rgb_neuron = 1;
  const isa::Program p = robust::program(2, {l0, counter_out(from(0, 0, 4))}, o);
  const auto b = robust::fixed_batch(1, 1, 2, std::vector<num::Rate>(2, num::kRateMax), {1});
  for (auto& be : robust::fixed_backends(p)) {
    const sim::BackendResult r = be.run(b);
    EXPECT_EQ(r.t_actual, std::vector<uint16_t>{isa::kMaxStep}) << be.name;
    EXPECT_EQ(r.counters.sample_steps, isa::kMaxStep) << be.name;
  }
}

#ifdef SPIKENERF_ROBUST_SYSTEMC
// A stall in the middle of a ray: on the small architecture (one core, an 8-deep spike FIFO)
// a wide spiking layer back-pressures the pipeline mid-packet. The stalled packet's results
// equal golden's, and the packet after it equals a fresh run: stalls leave no state behind.
TEST(HardCases, C11_StallMidRayLeavesNoState) {
  robust::Layer l0{LayerKind::IF, 24, 2, {inputs(0, 8)}, {}, std::vector<int32_t>(24, 3)};
  for (int j = 0; j < 8 * 24; ++j) l0.W.push_back(static_cast<int16_t>(1 + j % 5));
  robust::Layer l1{LayerKind::IF, 24, 3, {from(0, 0, 24)}, std::vector<int16_t>(24 * 24, 2), std::vector<int32_t>(24, 1)};
  robust::Layer out = counter_out(from(1, 0, 4));
  robust::NetOptions o;
  o.T = 10;
  o.t_temp = 5;
  o.tau = 1000;
  o.sigma_layer = o.rgb_layer = 2;
  o.rgb_neuron = 1;
  isa::Program p = robust::program(8, {l0, l1, out}, o);
  const arch::ArchSpec a = arch::load_arch_named("small");
  p.arch_hash = arch::arch_hash(a);
  const sim::FixedBatch pa = sim::quantize_inputs(make_batch(4, 6, 8, edge_inputs(4 * 6 * 8), 0.05f, 10), p);
  const sim::FixedBatch pb = sim::quantize_inputs(make_batch(2, 3, 8, edge_inputs(2 * 3 * 8), 0.01f, 900), p);
  sim::SystemcBackend sc(p, a);
  const sim::BackendResult ra = sc.run_fixed(pa);
  uint64_t stalls = 0;
  for (const auto& [cause, n] : ra.counters.stalls) stalls += n;
  EXPECT_GT(stalls, 0u) << "the small architecture should stall on this packet";
  sim::GoldenBackend g(p);
  EXPECT_EQ(ra.raw, g.run_fixed(pa).raw);
  const sim::BackendResult rb = sc.run_fixed(pb);
  sim::SystemcBackend fresh(p, a);
  const sim::BackendResult fb = fresh.run_fixed(pb);
  EXPECT_EQ(rb.raw, fb.raw);
  EXPECT_EQ(rb.t_actual, fb.t_actual);
  EXPECT_EQ(rb.counters.cycles, fb.counters.cycles);
  EXPECT_EQ(rb.counters.stalls, fb.counters.stalls);
}
#endif
