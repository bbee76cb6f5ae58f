// Per-module benches of rtl/src against the numerics contract (docs/numerics.md, docs/isa.md),
// with every hard case: a potential exactly at threshold, several threshold-widths in one
// step, saturation at both rails, the ETS cut crossed within one LSB; the spike FIFO's
// admission rule; and whole-machine cases through the rtl backend against golden, with a
// hand-counted cycle total.
#include "compiler/isa/numerics.hpp"
#include "compiler/isa/random_program.hpp"
#include "rtl/tb/rtl_backend.hpp"
#include "rtl/tb/unit_benches.hpp"
#include "sim/golden/golden_backend.hpp"
#include "tests/rtl/rtl_cases.hpp"
#include "sim/systemc/systemc_backend.hpp"
#include "tests/sim_golden/tiny_programs.hpp"
#include "tests/sim_systemc/hand_program.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <random>

namespace spikenerf::test {
namespace {

using rtl::NeuronIo;

// docs/isa.md, LAYER, written directly: one saturation, fire on z >= 2^F, reset by subtraction;
// a signed IF neuron also fires -1 when z < 0 while its count is positive (v = z + 2^F).
NeuronIo neuron_ref(NeuronIo io) {
  const int64_t sum = io.state + io.bias + io.psum;
  const int64_t lo = io.is_out ? num::kAccMin : num::vmem_min(io.vmem_bits);
  const int64_t hi = io.is_out ? num::kAccMax : num::vmem_max(io.vmem_bits);
  bool sat = false;
  const int64_t z = num::sat(sum, lo, hi, sat);
  const int64_t thr = io.thr_exp < 63 ? int64_t{1} << io.thr_exp : 0;
  io.sat = sat;
  io.fire = !io.is_out && io.thr_exp < 63 && z >= thr;
  io.neg = false;
  io.state_out = io.fire ? z - thr : z;
  io.count_out = io.sgn ? io.count + (io.fire ? 1 : 0) : 0;
  if (io.sgn && !io.fire && z < 0 && io.count > 0) {
    io.fire = io.neg = true;
    io.state_out = z + thr;
    io.count_out = io.count - 1;
  }
  return io;
}

void expect_neuron(NeuronIo io, const char* what) {
  const NeuronIo want = neuron_ref(io);
  rtl::eval_neuron(io);
  EXPECT_EQ(io.state_out, want.state_out) << what;
  EXPECT_EQ(io.fire, want.fire) << what;
  EXPECT_EQ(io.neg, want.neg) << what;
  EXPECT_EQ(io.count_out, want.count_out) << what;
  EXPECT_EQ(io.sat, want.sat) << what;
}

TEST(RtlNeuron, PotentialExactlyAtThreshold) {
  NeuronIo io;
  io.thr_exp = 10;
  io.state = 1000;
  io.bias = 24;  // z = 1024 = 2^10: fires, v = 0
  rtl::eval_neuron(io);
  EXPECT_TRUE(io.fire);
  EXPECT_EQ(io.state_out, 0);
  EXPECT_FALSE(io.sat);
  io.bias = 23;  // one LSB below: no spike, v = 1023
  rtl::eval_neuron(io);
  EXPECT_FALSE(io.fire);
  EXPECT_EQ(io.state_out, 1023);
}

TEST(RtlNeuron, SeveralThresholdWidthsFireOnceAndSubtractOnce) {
  NeuronIo io;
  io.thr_exp = 8;
  io.state = 100;
  io.psum = 3 * 256 + 50;  // z = 918 = 3.58 V_th: one spike, v = 662
  rtl::eval_neuron(io);
  EXPECT_TRUE(io.fire);
  EXPECT_EQ(io.state_out, 918 - 256);
}

TEST(RtlNeuron, SaturatesAtBothRailsOncePerStep) {
  NeuronIo io;
  io.vmem_bits = 8;
  io.thr_exp = 7;  // V_th = 128 above vmax = 127: never fires
  io.state = 100;
  io.bias = 100;
  rtl::eval_neuron(io);
  EXPECT_TRUE(io.sat);
  EXPECT_FALSE(io.fire);
  EXPECT_EQ(io.state_out, 127);
  io.state = -100;
  io.bias = -100;
  rtl::eval_neuron(io);
  EXPECT_TRUE(io.sat);
  EXPECT_EQ(io.state_out, -128);
  io.state = -100;
  io.bias = -28;  // exactly the rail: no saturation
  rtl::eval_neuron(io);
  EXPECT_FALSE(io.sat);
  EXPECT_EQ(io.state_out, -128);
  // Saturate first, then fire on the clamped value (vmem 8 bit, V_th = 64).
  io.thr_exp = 6;
  io.state = 120;
  io.bias = 50;
  rtl::eval_neuron(io);
  EXPECT_TRUE(io.sat);
  EXPECT_TRUE(io.fire);
  EXPECT_EQ(io.state_out, 127 - 64);
  // Acc rails (48 bit) of an OUT layer.
  NeuronIo a;
  a.is_out = true;
  a.state = num::kAccMax;
  a.bias = 1;
  rtl::eval_neuron(a);
  EXPECT_TRUE(a.sat);
  EXPECT_EQ(a.state_out, num::kAccMax);
  a.state = num::kAccMin;
  a.bias = -1;
  a.psum = -5;
  rtl::eval_neuron(a);
  EXPECT_TRUE(a.sat);
  EXPECT_EQ(a.state_out, num::kAccMin);
  a.state = num::kAccMax - 10;
  a.bias = 10;
  a.psum = 0;
  rtl::eval_neuron(a);
  EXPECT_FALSE(a.sat);
  EXPECT_EQ(a.state_out, num::kAccMax);
}

TEST(RtlNeuron, RandomAgainstTheContract) {
  std::mt19937_64 g(7);
  for (int k = 0; k < 20000; ++k) {
    NeuronIo io;
    io.is_out = g() % 4 == 0;
    io.vmem_bits = 8 + static_cast<int>(g() % 25);
    io.thr_exp = static_cast<int>(g() % 40);
    if (io.is_out) {
      io.state = static_cast<int64_t>(g() % (uint64_t{1} << 48)) + num::kAccMin;
    } else {
      const int64_t span = num::vmem_max(io.vmem_bits) - num::vmem_min(io.vmem_bits) + 1;
      io.state = num::vmem_min(io.vmem_bits) + static_cast<int64_t>(g() % static_cast<uint64_t>(span));
    }
    io.bias = static_cast<int32_t>(g());
    io.psum = static_cast<int32_t>(g()) >> (g() % 32);
    expect_neuron(io, "random");
  }
}

// docs/isa.md, "Signed IF layers", neuron by neuron (F = 2, V_th = 4): +1 at z >= 4 (c + 1), -1
// at z < 0 only while c > 0 (v = z + 4, c - 1), else v = z; the word keeps {c, v}.
TEST(RtlNeuron, SignedTakesBackASpikeOnlyWhileItsCountIsPositive) {
  struct Row {
    const char* what;
    int vmem_bits;
    int64_t v;
    uint32_t c;
    int32_t psum;
    bool fire, neg, sat;
    int64_t v_out;
    uint32_t c_out;
  };
  const Row rows[] = {
      {"t2 of the golden trace: z 4, +1", 32, 0, 0, 4, true, false, false, 0, 1},
      {"t4: z -6 < 0 with c 1: -1, v -6 + 4", 32, 0, 1, -6, true, true, false, -2, 0},
      {"t8: z -4 < 0 but c 0: no spike", 32, 2, 0, -6, false, false, false, -4, 0},
      {"z 0 is not < 0: no spike, c kept", 32, 0, 5, 0, false, false, false, 0, 5},
      {"one LSB below 0: -1, v 3", 32, 0, 5, -1, true, true, false, 3, 4},
      {"the count's 13 bits in full: 8190 -> 8191", 32, 0, 8190, 4, true, false, false, 0, 8191},
      {"vmem 8 bit: z = sat(-200) = -128, then -1", 8, -100, 8191, -100, true, true, true, -124, 8190},
  };
  for (const Row& w : rows) {
    NeuronIo io;
    io.sgn = true;
    io.thr_exp = 2;
    io.vmem_bits = w.vmem_bits;
    io.state = w.v;
    io.count = w.c;
    io.psum = w.psum;
    rtl::eval_neuron(io);
    EXPECT_EQ(io.fire, w.fire) << w.what;
    EXPECT_EQ(io.neg, w.neg) << w.what;
    EXPECT_EQ(io.sat, w.sat) << w.what;
    EXPECT_EQ(io.state_out, w.v_out) << w.what;
    EXPECT_EQ(io.count_out, w.c_out) << w.what;
  }
  // An unsigned IF neuron never fires -1.
  NeuronIo u;
  u.thr_exp = 2;
  u.state = -3;
  u.psum = -1;
  rtl::eval_neuron(u);
  EXPECT_FALSE(u.fire);
  EXPECT_FALSE(u.neg);
  EXPECT_EQ(u.state_out, -4);
}

TEST(RtlNeuron, SignedRandomAgainstTheContract) {
  std::mt19937_64 g(11);
  for (int k = 0; k < 5000; ++k) {
    NeuronIo io;
    io.sgn = true;
    io.vmem_bits = 8 + static_cast<int>(g() % 25);
    io.thr_exp = static_cast<int>(g() % static_cast<uint64_t>(io.vmem_bits - 1));  // F <= vmem_bits - 2
    const int64_t span = num::vmem_max(io.vmem_bits) - num::vmem_min(io.vmem_bits) + 1;
    io.state = num::vmem_min(io.vmem_bits) + static_cast<int64_t>(g() % static_cast<uint64_t>(span));
    io.count = g() % 3 == 0 ? 0 : static_cast<uint32_t>(g() % 8191);
    io.bias = static_cast<int32_t>(g()) >> (g() % 32);
    io.psum = static_cast<int32_t>(g()) >> (g() % 32);
    expect_neuron(io, "signed random");
  }
}

TEST(RtlEncoder, PoissonAndDeterministicMatchNumerics) {
  std::mt19937_64 g(11);
  for (int k = 0; k < 5000; ++k) {
    rtl::EncoderIo io;
    io.deterministic = g() % 2;
    io.seed = static_cast<uint32_t>(g());
    io.sample_id = static_cast<uint32_t>(g());
    io.t = static_cast<uint32_t>(g() % 8192);
    io.i0 = static_cast<uint32_t>(g() % 120);
    for (int e = 0; e < rtl::kEncoderBenchLanes; ++e) {
      const int mode = static_cast<int>(g() % 4);
      io.rate[e] = mode == 0 ? num::kRateMax : mode == 1 ? -num::kRateMax : static_cast<int32_t>(g() % 2147483647u) * (g() % 2 ? 1 : -1);
      io.enc[e] = static_cast<uint32_t>(g() % num::kRateOne);
    }
    rtl::EncoderIo want = io;
    rtl::eval_encoder(io);
    for (int e = 0; e < rtl::kEncoderBenchLanes; ++e) {
      int s;
      uint32_t enc = want.enc[e];
      if (want.deterministic)
        s = num::deterministic_spike(enc, want.rate[e]);
      else
        s = num::poisson_spike(want.seed, want.sample_id, want.i0 + static_cast<uint32_t>(e), want.t, want.rate[e]);
      ASSERT_EQ(io.fire[e], s != 0) << "case " << k << " lane " << e;
      if (s != 0) {
        ASSERT_EQ(io.neg[e], s < 0);
      }
      if (want.deterministic) {
        ASSERT_EQ(io.enc_out[e], enc);
      }
    }
  }
  // The Poisson compare is strict: (hash >> 1) == |q| does not fire.
  rtl::EncoderIo io;
  io.seed = 3;
  io.sample_id = 4;
  io.t = 5;
  const uint32_t h = num::hash(3, 4, 0, 5) >> 1;
  io.rate[0] = static_cast<int32_t>(h);
  io.rate[1] = -static_cast<int32_t>(num::hash(3, 4, 1, 5) >> 1) - 1;
  rtl::eval_encoder(io);
  EXPECT_FALSE(io.fire[0]);
  EXPECT_TRUE(io.fire[1]);
  EXPECT_TRUE(io.neg[1]);
}

TEST(RtlEts, CutCrossedWithinOneLsb) {
  rtl::EtsBench e;
  const uint64_t tau = 1000;
  // Sample 0: σq = 1, δ = 999 → L = 999 = tau − 1 after it.
  EXPECT_FALSE(e.step(true, true, 1, 999, tau));
  EXPECT_EQ(e.logt(), 999u);
  // Sample 1: L = tau − 1 < tau: continues; σq·δ = 1 → L = tau.
  EXPECT_FALSE(e.step(false, true, 1, 1, tau));
  EXPECT_EQ(e.logt(), 1000u);
  // Sample 2: L = tau: stops (L ≥ tau), L still accumulates.
  EXPECT_TRUE(e.step(false, true, 5, 2, tau));
  EXPECT_EQ(e.logt(), 1010u);
  // An inactive sample leaves L unchanged.
  e.step(false, false, 1000, 1000, tau);
  EXPECT_EQ(e.logt(), 1010u);
  // σq = 0 and negative acc stop; a new ray starts from L = 0.
  EXPECT_TRUE(e.step(true, true, 0, 7, tau));
  EXPECT_EQ(e.logt(), 0u);
  EXPECT_TRUE(e.step(false, true, -5, 7, tau));
  EXPECT_EQ(e.logt(), 0u);
  // L saturates at 2^63 − 1.
  EXPECT_FALSE(e.step(true, true, num::kAccMax, 0xFFFF, ~uint64_t{0}));
  for (int k = 0; k < 3000; ++k) e.step(false, true, num::kAccMax, 0xFFFF, ~uint64_t{0});
  EXPECT_EQ(e.logt(), num::kLogTMax);
}

TEST(RtlEts, RandomRaysMatchNumerics) {
  std::mt19937_64 g(3);
  rtl::EtsBench e;
  for (int ray = 0; ray < 300; ++ray) {
    const uint64_t tau = g() % 2 ? g() % 100000 : g() >> (g() % 64);
    uint64_t L = 0;
    const int S = 1 + static_cast<int>(g() % 16);
    for (int k = 0; k < S; ++k) {
      const bool act = g() % 5 != 0;
      const int64_t acc = static_cast<int64_t>(g() % 20000) - 2000;
      const uint16_t d = static_cast<uint16_t>(g());
      const bool stop = e.step(k == 0, act, acc, d, tau);
      if (!act) continue;
      const int64_t sq = std::max<int64_t>(acc, 0);
      ASSERT_EQ(stop, sq == 0 || L >= tau) << "ray " << ray << " sample " << k;
      L = num::logt_add(L, sq, d);
      ASSERT_EQ(e.logt(), L);
    }
  }
}

TEST(RtlSpikeFifo, AdmitsIffCountMinusPopPlusSpikesFitsTheDepth) {
  rtl::FifoBench f;
  const uint16_t idx[4] = {10, 11, 12, 13};
  // Depth 5: push 4 (fits, empty), then 4 more: 4 − 1 (pop) + 4 = 7 > 5 → no; then 2: fits.
  auto c = f.cycle(5, 0xF, idx, true);
  EXPECT_TRUE(c.fits);
  EXPECT_FALSE(c.popped);
  EXPECT_EQ(f.count(), 4);
  c = f.cycle(5, 0xF, idx, true);
  EXPECT_FALSE(c.fits);
  EXPECT_TRUE(c.popped);
  EXPECT_EQ(c.head, 10);
  EXPECT_EQ(f.count(), 3);
  c = f.cycle(5, 0x5, idx, true);  // 3 − 1 + 2 = 4 ≤ 5
  EXPECT_TRUE(c.fits);
  EXPECT_EQ(c.head, 11);
  EXPECT_EQ(f.count(), 4);
  // Drains in order: 12, 13, then the pushed 10, 12.
  const uint16_t want[4] = {12, 13, 10, 12};
  for (uint16_t w : want) {
    c = f.cycle(5, 0, idx, false);
    EXPECT_TRUE(c.popped);
    EXPECT_EQ(c.head, w);
  }
  EXPECT_EQ(f.count(), 0);
  // Exactly full: depth 4, push 4 into an empty FIFO fits; 1 more with a pop: 4 − 1 + 1 = 4.
  EXPECT_TRUE(f.cycle(4, 0xF, idx, true).fits);
  EXPECT_TRUE(f.cycle(4, 0x1, idx, true).fits);
  EXPECT_FALSE(f.cycle(4, 0x3, idx, true).fits);  // 4 − 1 + 2 = 5 > 4
}

// A -1 spike of a signed IF layer is an entry like a +1, with its sign beside the id.
TEST(RtlSpikeFifo, SignsTravelWithTheirIds) {
  rtl::FifoBench f;
  const uint16_t idx[4] = {20, 21, 22, 23};
  EXPECT_TRUE(f.cycle(8, 0xD, idx, true, 0x5).fits);  // lanes 0, 2, 3: signs -, -, +
  EXPECT_EQ(f.count(), 3);
  const uint16_t want[3] = {20, 22, 23};
  const bool neg[3] = {true, true, false};
  for (int k = 0; k < 3; ++k) {
    const auto c = f.cycle(8, 0, idx, false);
    EXPECT_TRUE(c.popped);
    EXPECT_EQ(c.head, want[k]);
    EXPECT_EQ(c.head_neg, neg[k]) << k;
  }
}

// ---------------------------------------------------------------- whole machine, hard cases

arch::ArchSpec small_arch() { return arch::load_arch_named("small"); }

rtl::RtlOptions no_hash() {
  rtl::RtlOptions o;
  o.check_arch_hash = false;
  return o;
}

void expect_same_as_golden(const isa::Program& p, const sim::FixedBatch& b, const arch::ArchSpec& a,
                           rtl::RtlBackend* keep = nullptr) {
  sim::GoldenBackend g(p);
  const sim::GoldenCore* core = nullptr;
  const sim::BackendResult gr = g.run_fixed(b, &core);
  rtl::RtlBackend own(p, a, no_hash());
  rtl::RtlBackend& r = keep ? *keep : own;
  const sim::BackendResult rr = r.run_fixed(b);
  EXPECT_EQ(gr.raw, rr.raw);
  EXPECT_EQ(gr.t_actual, rr.t_actual);
  EXPECT_EQ(diff_functional_counters(gr.counters, rr.counters), "");
  // Architectural state of every layer, sample by sample.
  const auto& st = core->state();
  for (uint32_t l = 0; l < p.nets[0].layers.size(); ++l) {
    const uint32_t n = p.nets[0].layers[l].n_out;
    for (uint32_t q = 0; q < static_cast<uint32_t>(b.n_samples()); ++q)
      for (uint32_t o = 0; o < n; ++o) {
        const int64_t want = st.v[l].empty() ? st.acc[l][q * n + o] : st.v[l][q * n + o];
        EXPECT_EQ(r.state(l, o, q), want) << "layer " << l << " neuron " << o << " sample " << q;
        const uint32_t c = st.cnt[l].empty() ? 0u : st.cnt[l][q * n + o];  // signed IF: the net count
        EXPECT_EQ(r.count(l, o, q), c) << "count of layer " << l << " neuron " << o << " sample " << q;
      }
    for (uint32_t q = 0; q < static_cast<uint32_t>(b.n_samples()); ++q) EXPECT_EQ(r.active(q), st.active[q] != 0);
  }
}

TEST(RtlMachine, ThresholdExactlyAndHandCountedCycles) {
  // IF neuron: one input spike of weight 2^4 = V_th exactly → fires every step, v = 0.
  TinyLayer h{isa::LayerKind::IF, 1, 4, {inputs(0, 1)}, {16}, {0}};
  TinyLayer o{isa::LayerKind::OUT, 4, 0, {from(0, 0, 1)}, {1, 2, 3, 4}, {0, 0, 0, 0}};
  const isa::Program p = tiny_program(1, {h, o}, 1, 1, 1, 1, 1, isa::Coding::POISSON);
  const sim::FixedBatch b = fixed_batch(1, 1, 1, {num::kRateMax}, {0});
  sim::GoldenBackend g(p);
  const sim::BackendResult gr = g.run_fixed(b);
  ASSERT_EQ(gr.counters.input_spikes, 1u);  // (hash >> 1) < 2^31 − 1 for this sample
  ASSERT_EQ(gr.counters.spikes, 1u);
  expect_same_as_golden(p, b, small_arch());
  // small: N = 8, wf = ceil(8·16/64) = 2, vm = 2 (1 port), D = 8, crossbar H = 1.
  // CLR 1, SETT 1, ENC 1+1, LAYER 0: 1 + (1 + 1·2 + 2) + drain 1 + H 1, LAYER 1: 1 + 5,
  // LOOP 1, HALT 1 = 20.
  rtl::RtlBackend r(p, small_arch(), no_hash());
  const sim::BackendResult rr = r.run_fixed(b);
  EXPECT_EQ(rr.counters.cycles, 20u);
  EXPECT_EQ(rr.counters.stalls.at("weight_fetch"), 2u);  // one fetch per layer, wf − 1 = 1
  EXPECT_EQ(rr.counters.stalls.at("bank_conflict"), 2u);
  EXPECT_EQ(rr.counters.stalls.at("spike_drain"), 2u);
  EXPECT_EQ(rr.counters.stalls.at("fifo_full"), 0u);
  EXPECT_EQ(rr.raw[0], 1);  // σ = acc of OUT neuron 0 = one spike × weight 1
}

// docs/isa.md, "Signed IF layers": the hand trace of GoldenExact.SignedNeuronTakesBackASpikeOnly
// WhileItsCountIsPositive on the RTL. Inputs at 2^30 and −2^29 (deterministic): +1 at t = 2, 4,
// 6, 8 and −1 at t = 4, 8; layer h (F = 2, W = (4, 10)) is driven +4 at t = 2, 6 and −6 at t = 4, 8.
// Signed: t2 +1 (v 0, c 1), t4 −1 (v −2, c 0), t6 none (v 2), t8 none though z = −4 (c 0): v −4,
// 2 spikes, the OUT layer (W = 1) integrates +1 − 1 = 0 and adds 8 ACs. Unsigned: v −8, 1 spike,
// acc 1, 4 ACs. The event model, and the windowed one (W = 8, B = 1) in both loop orders: the −1
// of t4 reaches the OUT layer through the window's slot 3 with its sign.
TEST(RtlMachine, SignedNeuronTakesBackASpikeOnlyWhileItsCountIsPositive) {
  for (const bool sgn : {false, true}) {
    TinyLayer h{isa::LayerKind::IF, 1, 2, {inputs(0, 2)}, {4, 10}, {0}, sgn};
    TinyLayer o{isa::LayerKind::OUT, 4, 0, {from(0, 0, 1)}, {1, 1, 1, 1}, {0, 0, 0, 0}};
    const isa::Program ev = tiny_program(2, {h, o}, 8, 8, 1, 1, 1);
    const sim::FixedBatch b = fixed_batch(1, 1, 2, {int32_t{1} << 30, -(int32_t{1} << 29)}, {0});
    for (int order = 0; order < 3; ++order) {  // event program, windowed event order, time_batched
      SCOPED_TRACE(std::string(sgn ? "signed" : "IF") + ", schedule " + std::to_string(order));
      isa::Program p = ev;
      if (order > 0) {
        isa::LoopSchedule s;
        s.window = 8;
        s.batch = 1;
        s.order.assign(2, order == 1 ? isa::LoopOrder::EVENT : isa::LoopOrder::TIME_BATCHED);
        p = isa::reschedule(ev, s);
      }
      rtl::RtlBackend r(p, small_arch(), no_hash());
      EXPECT_EQ(r.model(), order == 0 ? rtl::RtlModel::EVENT : rtl::RtlModel::WINDOWED);
      expect_same_as_golden(p, b, small_arch(), &r);
      const sim::BackendResult rr = r.run_fixed(b);
      EXPECT_EQ(rr.counters.input_spikes, 6u);
      EXPECT_EQ(r.state(0, 0, 0), sgn ? -4 : -8);
      EXPECT_EQ(r.count(0, 0, 0), 0u);
      EXPECT_EQ(r.state(1, 0, 0), sgn ? 0 : 1);
      EXPECT_EQ(rr.counters.spikes_per_layer[0], sgn ? 2u : 1u);
      EXPECT_EQ(rr.counters.ac_per_layer[1], sgn ? 8u : 4u);  // a −1 spike costs its fan-out like a +1
      EXPECT_EQ(rr.raw[0], sgn ? 0 : 1);
      // SystemC refuses signed programs until sim/systemc runs them (kSystemcRunsSigned,
      // tests/rtl/rtl_cases.hpp): then a −1 spike must cost the cycles of a +1.
      if (!sgn || kSystemcRunsSigned) {
        sim::SystemcOptions so;
        so.check_arch_hash = false;
        sim::SystemcBackend sc(p, small_arch(), so);
        EXPECT_EQ(diff_timing_counters(sc.run_fixed(b).counters, rr.counters), "");
      }
    }
  }
}

// docs/isa.md, "Signed IF layers": the 13-bit count wraps alike in golden, rtl and systemc
// (tests/sim_golden/tiny_programs.hpp, signed_count_wrap_program: 8192 spikes, then a negative
// drive that finds c = 0 and fires no −1).
TEST(RtlMachine, SignedCountWrapsAt13Bits) {
  const isa::Program p = test::signed_count_wrap_program();
  const sim::FixedBatch b = fixed_batch(1, 1, 1, {-2147483647}, {0});
  test::CaseResult res;
  compare_backends(p, small_arch(), b, true, res);
  EXPECT_TRUE(res.mismatches.empty()) << res.mismatches.front();
  rtl::RtlBackend r(p, small_arch(), no_hash());
  const sim::BackendResult rr = r.run_fixed(b);
  EXPECT_EQ(r.count(0, 0, 0), 0u);
  EXPECT_EQ(r.state(0, 0, 0), -8);
  EXPECT_EQ(rr.raw[0], 4096);
  EXPECT_EQ(rr.counters.spikes_per_layer[0], 8192u);
}

// Issue 14: the hand count of one time_batched window (SystemcCycles.TimeBatchedWindowByHand,
// docs/architecture.md "Dataflows"): the hand program with T = 2 in one window W = 2, B = 1, one
// sample, on the one-core tiny arch (wf = 1, vm = 1, H = 1). LAYER 0: TbBias 1, TbLoad 1 (with
// the row's beat), two adds, two updates (a push each), TbWb 1, drain to cycle 10; LAYER 1 (OUT,
// two rows of two adds): 1 + 1 + 4 + 2 + 1 = 9. 29 cycles with the issue cycles.
TEST(RtlMachine, TimeBatchedWindowByHand) {
  const isa::Program p = test::hand_window_program();
  const sim::FixedBatch b = test::one_sample();
  sim::GoldenBackend g(p);
  const sim::BackendResult want = g.run_fixed(b);
  ASSERT_EQ(want.counters.input_spikes, 2u);
  expect_same_as_golden(p, b, test::tiny_arch());
  rtl::RtlBackend r(p, test::tiny_arch(), no_hash());
  const sim::BackendResult got = r.run_fixed(b);
  EXPECT_EQ(got.counters.cycles, 29u);
  EXPECT_EQ(got.counters.stalls.at("spike_drain"), 3u);  // cycles 8..10 of LAYER 0
  EXPECT_EQ(got.counters.stalls.at("bank_conflict"), 0u);
  EXPECT_EQ(got.counters.weight_reads, 1u * 2 + 2u * 4);
  EXPECT_EQ(got.counters.vmem_reads, 2u + 4u);
  EXPECT_EQ(got.counters.reuse.at("bias_reads"), 2u + 4u);
  EXPECT_EQ(got.counters.reuse.at("weight_reg_reads"), 2u * 2 + 4u * 4);  // every add reads the row
}

// docs/architecture.md, "Parallel steps": the hand counts of SystemcCycles.ParallelStepsWindowByHand
// and UpdateUnitsWindowByHand on the RTL. The window with P = 2: LAYER 0's row adds both steps
// in one cycle (T = 6, the last spike leaves at 9), LAYER 1's two rows one cycle each (7): 26
// cycles. Two samples with P = 2 and Pu = 1 / 2 (the FIFO, 8, holds lanes x Pu spikes): LAYER 0
// 15, LAYER 1 13 / 11 (n · ceil(S / Pu) update cycles): 40 / 38 cycles.
TEST(RtlMachine, ParallelStepsAndUpdateUnitsWindowByHand) {
  arch::ArchSpec a = test::tiny_arch();
  a.dataflow = arch::Dataflow::TIME_BATCHED;
  a.time_batch = {2, 1, 2, 4096, 2, 1};
  {
    const isa::Program p = test::hand_window_program();
    const sim::FixedBatch b = test::one_sample();
    expect_same_as_golden(p, b, a);
    rtl::RtlBackend r(p, a, no_hash());
    const sim::BackendResult got = r.run_fixed(b);
    EXPECT_EQ(got.counters.cycles, 26u);
    EXPECT_EQ(got.counters.stalls.at("spike_drain"), 3u);
    EXPECT_EQ(got.counters.busy.at("core0"), 9u + 7u);
    EXPECT_EQ(got.counters.weight_reads, 1u * 2 + 2u * 4);  // the accesses do not depend on P
    EXPECT_EQ(got.counters.reuse.at("weight_reg_reads"), 2u * 2 + 4u * 4);
  }
  const isa::Program p = test::hand_window_program(2);
  const sim::FixedBatch b = test::two_samples();
  for (uint32_t pu : {1u, 2u}) {
    SCOPED_TRACE("Pu " + std::to_string(pu));
    a.time_batch = {2, 2, 4, 4096, 2, pu};
    expect_same_as_golden(p, b, a);
    rtl::RtlBackend r(p, a, no_hash());
    const sim::BackendResult got = r.run_fixed(b);
    EXPECT_EQ(got.counters.cycles, pu == 2 ? 38u : 40u);
    EXPECT_EQ(got.counters.busy.at("core0"), pu == 2 ? 15u + 11u : 15u + 13u);
  }
}

// A window larger than the verilated model's spike-buffer slots is refused with one line.
TEST(RtlMachine, RefusesAWindowAboveTheModelsSlots) {
  isa::LoopSchedule s;
  s.window = static_cast<uint32_t>(rtl::rtl_limits().max_window) + 1;
  s.batch = 1;
  isa::RandomProgramOptions one;
  one.nets = 1;
  const isa::Program ev = isa::random_program(3, one);
  s.order.assign(ev.nets[0].layers.size(), isa::LoopOrder::EVENT);
  const isa::Program p = isa::reschedule(ev, s);
  try {
    rtl::RtlBackend r(p, small_arch(), no_hash());
    ADD_FAILURE() << "a window of " << s.window << " steps was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("WIN window"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  s.window = static_cast<uint32_t>(rtl::rtl_limits().max_window);
  EXPECT_NO_THROW(rtl::RtlBackend(isa::reschedule(ev, s), small_arch(), no_hash()));
}

// A batch of more samples than the windowed model's membrane file (max_batch, SMax) and a
// window x batch beyond its psum file (max_psum, BMax) are refused, each in one line naming the
// field; the largest of each that fits runs.
TEST(RtlMachine, RefusesABatchAboveTheModelsSamplesAndPsums) {
  const rtl::RtlLimits L = rtl::rtl_limits(rtl::RtlModel::WINDOWED);
  isa::RandomProgramOptions one;
  one.nets = 1;
  const isa::Program ev = isa::random_program(3, one);
  const auto refused = [&](uint32_t window, uint32_t batch) -> std::string {
    isa::LoopSchedule s;
    s.window = window;
    s.batch = batch;
    try {
      rtl::RtlBackend r(isa::reschedule(ev, s), small_arch(), no_hash());
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      return m;
    }
    return "";
  };
  ASSERT_GE(small_arch().packet.samples, static_cast<uint32_t>(L.max_batch) + 1);
  const uint32_t smax = static_cast<uint32_t>(L.max_batch);
  std::string m = refused(1, smax + 1);
  EXPECT_NE(m.find("WIN batch min(B, packet.samples) (code word "), std::string::npos) << m;
  EXPECT_NE(m.find(") = " + std::to_string(smax + 1) + " exceeds the verilated model's " + std::to_string(smax)),
            std::string::npos)
      << "a batch of " << smax + 1 << " samples: '" << m << "'";
  EXPECT_EQ(refused(1, smax), "");
  const uint32_t w = static_cast<uint32_t>(L.max_psum) / smax;  // W · S = max_psum
  EXPECT_EQ(refused(w, smax), "");
  m = refused(w + 1, smax);
  EXPECT_NE(m.find("WIN window x min(B, packet.samples) (code word "), std::string::npos) << m;
  EXPECT_NE(m.find(") = " + std::to_string((w + 1) * smax) + " exceeds the verilated model's " +
                   std::to_string(L.max_psum)),
            std::string::npos)
      << "a window of " << w + 1 << " x " << smax << " samples: '" << m << "'";
}

// docs/architecture.md, "Parallel steps": the windowed model runs any P and up to its
// max_update_units update units per lane; one more is refused in one line naming the field,
// and the same program on the same arch with one unit fewer runs. A program without WIN runs
// on the event model whatever Pu (it has no time_batched step).
TEST(RtlMachine, RefusesMoreUpdateUnitsThanTheModelHas) {
  const uint32_t units = static_cast<uint32_t>(rtl::rtl_limits(rtl::RtlModel::WINDOWED).max_update_units);
  EXPECT_EQ(rtl::rtl_limits(rtl::RtlModel::EVENT).max_update_units, 1);
  isa::LoopSchedule s;
  s.window = 2;
  s.batch = units + 1;
  isa::RandomProgramOptions one;
  one.nets = 1;
  const isa::Program ev = isa::random_program(3, one);
  const isa::Program p = isa::reschedule(ev, s);
  arch::ArchSpec a = small_arch();
  // The FIFO takes lanes · Pu ids and fits both models' rings (the program without WIN runs on the event model).
  a.lanes_per_core = std::min<uint32_t>(a.lanes_per_core,
                                        static_cast<uint32_t>(rtl::rtl_limits(rtl::RtlModel::EVENT).fifo_ring) / (units + 1));
  a.dataflow = arch::Dataflow::TIME_BATCHED;
  a.time_batch = {2, units + 1, 2 * (units + 1), uint64_t{1} << 20, 2, units + 1};
  a.spike_fifo.depth = std::max(a.spike_fifo.depth, (units + 1) * a.lanes_per_core);
  try {
    rtl::RtlBackend r(p, a, no_hash());
    ADD_FAILURE() << units + 1 << " update units were accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("time_batch.update_units = " + std::to_string(units + 1)), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_NO_THROW(rtl::RtlBackend(ev, a, no_hash()));  // no WIN: the event model
  a.time_batch.update_units = units;
  EXPECT_NO_THROW(rtl::RtlBackend(p, a, no_hash()));
}

// docs/architecture.md, "Two verilated models": rtl_model_for runs a program with a WIN on the
// windowed model and every other program on the event model (no window slots, no lane files).
// One-step windows of batch 1 would fit the event model's single slot, so they show that the
// choice follows the WIN and not the sizes; each case is golden- and systemc-exact on the model
// it ran on. The event model refuses a WIN outright (a wrong choice is an error, not a run
// without the window's loop order).
TEST(RtlMachine, ProgramsWithWinRunOnTheWindowedModelOthersOnTheEventModel) {
  EXPECT_EQ(rtl::rtl_limits(rtl::RtlModel::EVENT).max_window, 1);
  EXPECT_EQ(rtl::rtl_limits(rtl::RtlModel::EVENT).max_batch, 1);
  EXPECT_GT(rtl::rtl_limits(rtl::RtlModel::WINDOWED).max_window, 1);
  isa::RandomProgramOptions one;
  one.nets = 1;
  const isa::Program ev = isa::random_program(5, one);
  const sim::FixedBatch b = sim::quantize_inputs(sim::random_batch(5, ev, 0, 2, 3), ev);
  isa::LoopSchedule s;
  s.window = 1;
  s.batch = 1;
  const size_t L = ev.nets[0].layers.size();
  s.order.assign(L, isa::LoopOrder::EVENT);
  const isa::Program w_ev = isa::reschedule(ev, s);
  s.order.assign(L, isa::LoopOrder::TIME_BATCHED);
  const isa::Program w_tb = isa::reschedule(ev, s);
  const std::pair<const isa::Program*, rtl::RtlModel> cases[] = {
      {&ev, rtl::RtlModel::EVENT}, {&w_ev, rtl::RtlModel::WINDOWED}, {&w_tb, rtl::RtlModel::WINDOWED}};
  for (const auto& [p, want] : cases) {
    SCOPED_TRACE(rtl::to_string(want));
    EXPECT_STREQ(rtl::to_string(rtl::rtl_model_for(*p)), rtl::to_string(want));
    CaseResult res;
    compare_backends(*p, small_arch(), b, true, res);
    EXPECT_STREQ(rtl::to_string(res.rtl_model), rtl::to_string(want));
    for (const auto& m : res.mismatches) ADD_FAILURE() << m;
  }
}

TEST(RtlMachine, SeveralWidthsSaturationAndEtsCutInOneLsb) {
  // 8-bit vmem: bias 120 + 3 V_th of input each step saturates; a negative-bias neuron hits
  // the low rail; σ's acc walks so that L crosses tau within one LSB at the second sample.
  TinyLayer h{isa::LayerKind::IF, 3, 5, {inputs(0, 2)}, {96, -100, 0, 96, -100, 0}, {120, -120, 40}};
  TinyLayer o{isa::LayerKind::OUT, 4, 0, {from(0, 0, 3)}, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, {1, 0, 0, 0}};
  for (uint64_t tau : {uint64_t{0}, uint64_t{1}, uint64_t{5 * 4096 - 1}, uint64_t{5 * 4096}, uint64_t{5 * 4096 + 1}}) {
    const isa::Program p = tiny_program(2, {h, o}, 6, 3, 1, 1, 1, isa::Coding::DETERMINISTIC, tau, 8, 16);
    const sim::FixedBatch b = fixed_batch(2, 3, 2, {num::kRateMax, num::kRateMax, 1 << 30, -(1 << 30),
                                                    num::kRateMax, 0, 0, num::kRateMax, 1 << 29, 1 << 29, 0, 0},
                                          {4096, 4096, 4096, 1, 2, 3});
    SCOPED_TRACE(testing::Message() << "tau " << tau);
    sim::GoldenBackend g(p);
    const sim::BackendResult gr = g.run_fixed(b);
    EXPECT_GT(gr.counters.saturations, 0u);
    expect_same_as_golden(p, b, small_arch());
    expect_same_as_golden(p, b, arch::load_arch_named("default"));
  }
}

// 40 IF neurons that all fire every step, then 4 OUT neurons; one ray of 2 samples.
isa::Program all_fire_program() {
  std::vector<int16_t> w(2 * 40, 64);
  std::vector<int32_t> bias(40, 64);
  TinyLayer h{isa::LayerKind::IF, 40, 6, {inputs(0, 2)}, w, bias};
  std::vector<int16_t> wo(40 * 4, 1);
  TinyLayer o{isa::LayerKind::OUT, 4, 0, {from(0, 0, 40)}, wo, {0, 0, 0, 0}};
  return tiny_program(2, {h, o}, 4, 4, 1, 1, 0, isa::Coding::DETERMINISTIC);
}
sim::FixedBatch all_fire_batch() { return fixed_batch(1, 2, 2, {num::kRateMax, num::kRateMax, 0, 0}, {1, 1}); }

TEST(RtlMachine, FifoBackPressureAndManyCores) {
  // 40 IF neurons that all fire every step on 1 lane-wide FIFO pressure: fifo_full stalls.
  const isa::Program p = all_fire_program();
  const sim::FixedBatch b = all_fire_batch();
  arch::ArchSpec a = arch::load_arch_named("default");
  a.spike_fifo.depth = a.lanes_per_core;  // D = N: full after one chunk
  a.cores = 2;
  expect_same_as_golden(p, b, a);
  rtl::RtlBackend r(p, a, no_hash());
  EXPECT_GT(r.run_fixed(b).counters.stalls.at("fifo_full"), 0u);
}

// Code the canonical schedule never emits, and inputs at the model's limit (found by
// scripts/rtl_coverage): a NOP; a second ETS after phase 2, where the samples the first one
// stopped are inactive and keep their L (docs/isa.md, ETS); 128 = MaxIn inputs on 12 encoder
// lanes, so the last ENC group reaches past MaxIn (i0 = 120, lanes 8..15 masked).
TEST(RtlMachine, NopSecondEtsAndInputsAtTheModelLimit) {
  const uint32_t n_in = static_cast<uint32_t>(rtl::rtl_limits().max_inputs);
  std::vector<int16_t> w(2 * n_in);
  for (size_t i = 0; i < w.size(); ++i) w[i] = static_cast<int16_t>((i * 37) % 29) - 9;
  TinyLayer h{isa::LayerKind::IF, 2, 4, {inputs(0, n_in)}, w, {3, -2}};
  TinyLayer o{isa::LayerKind::OUT, 4, 0, {from(0, 0, 2)}, {40, 1, 2, 3, 30, 4, 5, 6}, {100, 0, 0, 0}};
  isa::Program p = tiny_program(n_in, {h, o}, 6, 3, 1, 1, 1, isa::Coding::POISSON, 3000);
  auto& code = p.nets[0].code;
  code.insert(code.end() - 1, {isa::Instr{isa::Op::NOP, 0, 0}, isa::Instr{isa::Op::ETS, 1, 0}});
  isa::validate_program(p, "NopSecondEts");
  std::vector<num::Rate> in;
  std::vector<num::Delta> d;
  for (uint32_t q = 0; q < 6; ++q) {
    for (uint32_t i = 0; i < n_in; ++i) in.push_back(static_cast<num::Rate>((q * 131 + i * 977) % 2000000) * 1000);
    d.push_back(static_cast<num::Delta>(q < 3 ? 0 : 4096));  // ray 0 continues, ray 1 stops
  }
  const sim::FixedBatch b = fixed_batch(2, 3, static_cast<int>(n_in), in, d);
  sim::GoldenBackend g(p);
  const sim::BackendResult gr = g.run_fixed(b);
  ASSERT_GT(gr.counters.ets_stopped, 0u);
  ASSERT_GT(gr.counters.ets_continued, 0u);
  arch::ArchSpec a = arch::load_arch_named("default");
  a.encoder.lanes = 12;
  expect_same_as_golden(p, b, a);
  rtl::RtlBackend r(p, a, no_hash());
  sim::SystemcOptions so;
  so.check_arch_hash = false;
  sim::SystemcBackend sc(p, a, so);
  EXPECT_EQ(diff_timing_counters(sc.run_fixed(b).counters, r.run_fixed(b).counters), "");
}

// docs/architecture.md, "Packets": a batch above the packet memory (packet.samples) runs as
// several hardware packets of whole rays, split the same way by rtl and systemc: outputs stay
// bit-identical to golden, every timing counter of rtl equals systemc's, and the split costs
// cycles (each packet issues the program again).
TEST(RtlMachine, BatchLargerThanThePacketMemoryRunsAsEqualPacketsInBothSimulators) {
  TinyLayer h{isa::LayerKind::IF, 2, 3, {inputs(0, 1)}, {5, -3}, {2, 1}};
  TinyLayer o{isa::LayerKind::OUT, 4, 0, {from(0, 0, 2)}, {1, 2, 3, 4, 5, 6, 7, 8}, {0, 1, 2, 3}};
  const isa::Program p = tiny_program(1, {h, o}, 2, 2, 1, 1, 0, isa::Coding::POISSON);
  const int rays = 11, spr = 2;  // packets of 2 rays: 6 packets, the last of one ray
  std::vector<num::Rate> in;
  std::vector<num::Delta> d;
  for (int i = 0; i < rays * spr; ++i) {
    in.push_back(static_cast<num::Rate>((i * 7919) % 2000000000));
    d.push_back(1);
  }
  const sim::FixedBatch b = fixed_batch(rays, spr, 1, in, d);
  arch::ArchSpec split = small_arch(), whole = small_arch();
  split.packet.samples = 5;
  whole.packet.samples = static_cast<uint32_t>(rays * spr);
  sim::GoldenBackend g(p);
  const sim::BackendResult gr = g.run_fixed(b);
  sim::SystemcOptions so;
  so.check_arch_hash = false;
  sim::BackendResult rr[2], sr[2];
  for (int k = 0; k < 2; ++k) {
    const arch::ArchSpec& a = k ? whole : split;
    rtl::RtlBackend r(p, a, no_hash());
    rr[k] = r.run_fixed(b);
    sim::SystemcBackend sc(p, a, so);
    sr[k] = sc.run_fixed(b);
    EXPECT_EQ(rr[k].raw, gr.raw) << k;
    EXPECT_EQ(sr[k].raw, gr.raw) << k;
    EXPECT_EQ(rr[k].t_actual, gr.t_actual) << k;
    EXPECT_EQ(diff_functional_counters(gr.counters, rr[k].counters), "") << k;
    EXPECT_EQ(diff_timing_counters(sr[k].counters, rr[k].counters), "") << k;
  }
  EXPECT_GT(rr[0].counters.cycles, rr[1].counters.cycles);
  EXPECT_GT(rr[0].counters.busy.at("controller"), rr[1].counters.busy.at("controller"));
  // A ray that does not fit is an error naming the field, in both simulators.
  split.packet.samples = 1;
  EXPECT_THROW(
      {
        rtl::RtlBackend r(p, split, no_hash());
        r.run_fixed(b);
      },
      Error);
  sim::SystemcBackend sc(p, split, so);
  EXPECT_THROW(sc.run_fixed(b), Error);
}

// Cycles follow from the structure (docs/architecture.md, "Cycle model contract"): the same
// program on the default spec and on specs that change only the weight macro's banks or width
// or the router's topology or link registers. The rtl cycles move with each change exactly as
// systemc's (both modes), every stall and busy counter equal, the outputs those of golden.
TEST(RtlMachine, BanksWidthAndTopologySetTheCyclesInBothSimulators) {
  // 40 IF neurons, all firing every step: 10 per core in one chunk of 16 lanes, so each step
  // ends with 10 spikes in the FIFO and the router path of the core decides the last cycle.
  const isa::Program p = all_fire_program();
  const sim::FixedBatch b = all_fire_batch();
  const arch::ArchSpec base = arch::load_arch_named("default");  // 128 x 2 bank bits, ring of 4
  struct Variant {
    const char* what;
    arch::ArchSpec a;
  };
  std::vector<Variant> vs = {{"default", base}};
  const auto add = [&](const char* what, auto&& edit) {
    arch::ArchSpec a = base;
    edit(a);
    vs.push_back({what, a});
  };
  add("banks 1", [](arch::ArchSpec& a) { a.weight_sram.banks = 1; });          // 2 beats per row
  add("width 32", [](arch::ArchSpec& a) { a.weight_sram.width_bits = 32; });   // 4 beats per row
  add("crossbar", [](arch::ArchSpec& a) { a.router.topology = arch::Topology::CROSSBAR; });  // 1 hop
  add("mesh", [](arch::ArchSpec& a) { a.router.topology = arch::Topology::MESH; });          // 2 hops
  add("hop 2", [](arch::ArchSpec& a) { a.router.hop_cycles = 2; });             // 6 link registers
  sim::GoldenBackend g(p);
  const sim::BackendResult gr = g.run_fixed(b);
  std::vector<uint64_t> cycles;
  for (const Variant& v : vs) {
    rtl::RtlBackend r(p, v.a, no_hash());
    const sim::BackendResult rr = r.run_fixed(b);
    EXPECT_EQ(rr.raw, gr.raw) << v.what;
    EXPECT_EQ(diff_functional_counters(gr.counters, rr.counters), "") << v.what;
    for (bool skip : {true, false}) {
      sim::SystemcOptions so;
      so.check_arch_hash = false;
      so.skip_idle = skip;
      sim::SystemcBackend sc(p, v.a, so);
      const sim::BackendResult sr = sc.run_fixed(b);
      EXPECT_EQ(sr.raw, gr.raw) << v.what << " skip=" << skip;
      EXPECT_EQ(diff_timing_counters(sr.counters, rr.counters), "") << v.what << " skip=" << skip;
    }
    cycles.push_back(rr.counters.cycles);
  }
  // Each change moves the cycles, the way the structure says: more beats or longer paths cost.
  EXPECT_LT(cycles[0], cycles[1]) << "one bank";
  EXPECT_LT(cycles[1], cycles[2]) << "32-bit words";
  EXPECT_GT(cycles[0], cycles[3]) << "crossbar";
  EXPECT_GT(cycles[0], cycles[4]) << "mesh";
  EXPECT_GT(cycles[4], cycles[3]) << "mesh vs crossbar";
  EXPECT_LT(cycles[0], cycles[5]) << "two registers per hop";
}

}  // namespace
}  // namespace spikenerf::test
