// systemc against golden (bit for bit) and the cycle model of docs/architecture.md by hand.
#include "arch/src/spec.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/systemc/systemc_backend.hpp"
#include "sim/systemc/timing.hpp"
#include "tests/sim_systemc/hand_program.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace spikenerf;
using namespace spikenerf::sim;
using spikenerf::test::hand_program;
using spikenerf::test::one_sample;
using spikenerf::test::tiny_arch;

namespace {

BackendResult run_sc(const isa::Program& p, const arch::ArchSpec& a, const FixedBatch& b, bool skip) {
  SystemcOptions o;
  o.skip_idle = skip;
  o.check_arch_hash = false;
  SystemcBackend sc(p, a, o);
  return sc.run_fixed(b);
}

void expect_same_timing(const Counters& a, const Counters& b) {
  EXPECT_EQ(a.cycles, b.cycles);
  EXPECT_EQ(a.stalls, b.stalls);
  EXPECT_EQ(a.busy, b.busy);
}

}  // namespace

// CLR 1 + SETT 1 + ENC (1 + ceil(1/4)) + LAYER 0 (1 + T0) + LAYER 1 (1 + T1) + LOOP 1 + HALT 1.
// LAYER 0: one chunk, n_spk = 1: A = 1 + 1·wf + vm = 3; its one spike enters the FIFO in
// cycle 3, is popped in cycle 4 and leaves the router's link (H 1) in cycle 5: T0 = 5. LAYER 1 (OUT, no FIFO): A = 1 + 1 + 1 = 3. Total 16.
TEST(SystemcCycles, OneSpikeIntoOneCore) {
  const auto p = hand_program(1, 1);
  for (bool skip : {true, false}) {
    const auto r = run_sc(p, tiny_arch(), one_sample(), skip);
    ASSERT_EQ(r.counters.input_spikes, 1u);
    EXPECT_EQ(r.counters.spikes, 1u);
    EXPECT_EQ(r.counters.cycles, 16u) << "skip=" << skip;
    EXPECT_EQ(r.counters.stalls.at("spike_drain"), 2u);  // occ 1 + H 1
    EXPECT_EQ(r.counters.stalls.at("bank_conflict"), 0u);
    EXPECT_EQ(r.counters.busy.at("core0"), 5u + 3u);
    EXPECT_EQ(r.counters.busy.at("encoder"), 1u);
    EXPECT_EQ(r.counters.busy.at("controller"), 7u);
    EXPECT_EQ(r.raw[0], 3);  // σ acc = one layer-0 spike × weight 3, bias 0
  }
}

// A single-ported vmem makes the read-modify-write take vm = 2: one stall per chunk, i.e. one
// per layer step here, so 2 more cycles than OneSpikeIntoOneCore.
TEST(SystemcCycles, BankConflictAddsDocumentedStall) {
  const auto p = hand_program(1, 1);
  for (bool skip : {true, false}) {
    const auto r = run_sc(p, tiny_arch(/*ports=*/1), one_sample(), skip);
    EXPECT_EQ(r.counters.cycles, 18u);
    EXPECT_EQ(r.counters.stalls.at("bank_conflict"), 2u);
  }
}

// 16 IF neurons in 4 chunks of 4 lanes; chunks 0 and 1 fire all 4, chunks 2 and 3 none.
// A = 3. FIFO depth 4: chunk 0 writes in cycle 3 (occ 4); chunk 1: occ 4−3 = 1, 1+4 > 4 →
// 1 stall (fifo_full), writes in cycle 7 (occ 4, popped 8..11, the last leaves the link in
// cycle 12); chunks 2 and 3 end in cycle 13: T0 = 13, no drain. Depth 8: no stall, chunk 1
// writes in cycle 6 (occ 5, popped 7..11, out in 12), the chunks end in 12: T0 = 12.
// LAYER 1: n_spk = 8, A = 1 + 8 + 1 = 10.
// Total (depth 4) = 1 + 1 + 2 + (1 + 13) + (1 + 10) + 1 + 1 = 31.
TEST(SystemcCycles, FullFifoBackPressures) {
  const auto p = hand_program(16, 8);
  for (bool skip : {true, false}) {
    const auto r4 = run_sc(p, tiny_arch(2, 4), one_sample(), skip);
    EXPECT_EQ(r4.counters.spikes, 8u);
    EXPECT_EQ(r4.counters.cycles, 31u) << "skip=" << skip;
    EXPECT_EQ(r4.counters.stalls.at("fifo_full"), 1u);
    const auto r8 = run_sc(p, tiny_arch(2, 8), one_sample(), skip);
    EXPECT_EQ(r8.counters.cycles, 30u);
    EXPECT_EQ(r8.counters.stalls.at("fifo_full"), 0u);
    EXPECT_EQ(r4.raw, r8.raw);  // back-pressure changes time, never values
  }
}

TEST(SystemcCycles, CoreStepRecurrence) {
  sc::Timing tm;
  tm.lanes = 4, tm.fifo_depth = 4, tm.wf = 1, tm.vm = 1;
  // A = 3 per chunk. Chunk 0 pushes 4 in cycle 3 (pops 4..7); chunk 1 finds 1 left, waits a
  // cycle (fifo_full), pushes in cycle 7 (pops 8..11); chunks 2 and 3 end in cycle 13. The last
  // spike leaves the router (H = 1) in cycle 12, before the last chunk ends: no drain.
  const auto s = sc::core_step(1, {4, 4, 0, 0}, tm, 1);
  EXPECT_EQ(s.T, 13u);
  EXPECT_EQ(s.fifo_full, 1u);
  EXPECT_EQ(s.spike_drain, 0u);
  // With H = 3 the last spike leaves in cycle 14: one drain cycle.
  EXPECT_EQ(sc::core_step(1, {4, 4, 0, 0}, tm, 3).spike_drain, 1u);
  // Router-bound: 3 full chunks, the stalls do not change the total (the router never idles):
  // the last push is in cycle 11 with 4 left, popped 12..15, out of the link in cycle 16.
  EXPECT_EQ(sc::core_step(1, {4, 4, 4}, tm, 1).T, 16u);
  EXPECT_EQ(sc::core_step(1, {4, 4, 4}, tm, 1).fifo_full, 2u);
  // No spikes: the v1 formula chunks · (1 + n_spk·wf + vm).
  tm.wf = 3, tm.vm = 2;
  const auto q = sc::core_step(5, {0, 0}, tm, 1);
  EXPECT_EQ(q.T, 2u * (1 + 5 * 3 + 2));
  EXPECT_EQ(q.weight_fetch, 2u * 5 * 2);
  EXPECT_EQ(q.bank_conflict, 2u);
}

TEST(SystemcCycles, Mapping) {
  sc::Timing tm;
  tm.cores = 4, tm.lanes = 2;
  // n_out = 5 over 4 cores: n_c = 2 → 2, 2, 1, 0 neurons.
  EXPECT_EQ(sc::core_slice(5, 0, tm).m, 2u);
  EXPECT_EQ(sc::core_slice(5, 2, tm).m, 1u);
  EXPECT_EQ(sc::core_slice(5, 2, tm).lo, 4u);
  EXPECT_EQ(sc::core_slice(5, 3, tm).m, 0u);
  EXPECT_EQ(sc::core_slice(5, 3, tm).chunks, 0u);
  const arch::ArchSpec d = arch::load_arch_named("default");
  const sc::Timing t = sc::make_timing(d);
  EXPECT_EQ(t.wf, 1u);   // 16 lanes · 16 bit / (128 · 2)
  EXPECT_EQ(t.vm, 1u);
  EXPECT_EQ(t.hop(0), 3u);  // ring of 4
  EXPECT_EQ(t.hop(3), 3u);
  arch::ArchSpec mesh = d;
  mesh.cores = 3, mesh.router.topology = arch::Topology::MESH;  // 2x2 mesh, (1,1) empty
  const sc::Timing tmesh = sc::make_timing(mesh);
  EXPECT_EQ(tmesh.hop(0), 1u);  // (0,0): both others one hop away
  EXPECT_EQ(tmesh.hop(1), 2u);  // (1,0) to (0,1)
}

TEST(SystemcBackend, RejectsMismatchedArch) {
  auto p = hand_program(1, 1);
  p.arch_hash = 1234;
  EXPECT_THROW(SystemcBackend(p, tiny_arch()), Error);
  p.arch_hash = arch::arch_hash(tiny_arch());
  EXPECT_NO_THROW(SystemcBackend(p, tiny_arch()));
  EXPECT_THROW(SystemcBackend(p, arch::load_arch_named("ann_baseline")), Error);
}

namespace {
arch::ArchSpec random_arch(std::mt19937_64& g) {
  static const char* base[] = {"default", "small", "large"};
  arch::ArchSpec a = arch::load_arch_named(base[g() % 3]);
  auto uni = [&](uint32_t lo, uint32_t hi) { return lo + static_cast<uint32_t>(g() % (hi - lo + 1)); };
  if (g() % 2) {
    a.cores = uni(1, 9);
    a.lanes_per_core = uni(1, 12);
    a.weight_sram.width_bits = 16u << uni(0, 3);
    a.weight_sram.banks = uni(1, 3);
    a.vmem_sram.ports = uni(1, 2);
    a.spike_fifo.depth = a.lanes_per_core + uni(0, 6);
    a.router.topology = static_cast<arch::Topology>(uni(0, 2));
    a.router.hop_cycles = uni(1, 3);
    a.encoder.lanes = uni(1, 20);
    a.ets.lanes = uni(1, 3);
    a.packet.samples = uni(5, 12);  // batches of up to 3 rays of 5: often several packets
  }
  return a;
}

// The counters no dataflow changes: systemc against golden.
void expect_same_work(const Counters& x, const Counters& y) {
  EXPECT_EQ(x.ac, y.ac);
  EXPECT_EQ(x.spikes, y.spikes);
  EXPECT_EQ(x.input_spikes, y.input_spikes);
  EXPECT_EQ(x.saturations, y.saturations);
  EXPECT_EQ(x.bias_add, y.bias_add);
  EXPECT_EQ(x.sample_steps, y.sample_steps);
  EXPECT_EQ(x.rng_calls, y.rng_calls);
  EXPECT_EQ(x.ets_stopped, y.ets_stopped);
  EXPECT_EQ(x.ets_continued, y.ets_continued);
  EXPECT_EQ(x.spikes_per_layer, y.spikes_per_layer);
  EXPECT_EQ(x.ac_per_layer, y.ac_per_layer);
}

// One random case: program p on a random arch (drawn from g) with a random batch, through
// golden and systemc with idle skipping and then cycle-stepped. ok = false (with a failure)
// when a run throws.
struct Case {
  arch::ArchSpec a;
  int samples = 0;
  BackendResult want, got, ticked;
  bool ok = true;
};
// par > 1: the arch gets `window` × `batch` time batching with par parallel steps and upd
// update units (and a FIFO that holds one cycle's spikes).
Case run_case(isa::Program p, uint64_t seed, std::mt19937_64& g, uint32_t par = 1, uint32_t window = 1,
              uint32_t batch = 1, uint32_t upd = 1) {
  Case r;
  r.a = random_arch(g);
  if (par > 1) {
    r.a.dataflow = arch::Dataflow::TIME_BATCHED;
    r.a.time_batch = {window, batch, window * batch, uint64_t{1} << 30, par, upd};
    r.a.spike_fifo.depth = std::max(r.a.spike_fifo.depth, r.a.lanes_per_core * upd);
  }
  p.arch_hash = arch::arch_hash(r.a);
  const int net = static_cast<int>(g() % p.nets.size());
  const int rays = 1 + static_cast<int>(g() % 3), spr = 1 + static_cast<int>(g() % 5);
  r.samples = rays * spr;
  const SampleBatch b = random_batch(seed, p, net, rays, spr);
  GoldenBackend gold(p);
  r.want = gold.run(b);
  SystemcBackend sc(p, r.a);
  for (bool skip : {true, false}) {
    sc.set_skip_idle(skip);
    try {
      (skip ? r.got : r.ticked) = sc.run(b);
    } catch (const Error& e) {
      ADD_FAILURE() << "seed " << seed << " arch " << r.a.name << (skip ? "" : " cycle-stepped") << ": " << e.what();
      r.ok = false;
      return r;
    }
  }
  // Bit for bit against golden, in both modes.
  for (const BackendResult* x : {&r.got, &r.ticked})
    if (x->raw != r.want.raw || x->t_actual != r.want.t_actual) {
      ADD_FAILURE() << "seed " << seed << " arch " << r.a.name << (x == &r.got ? "" : " cycle-stepped")
                    << ": outputs differ from golden";
      r.ok = false;
    }
  return r;
}
}  // namespace

// Acceptance 1: ≥ 200 random (program, input, seed, arch) cases, bit for bit against golden.
// Every case also runs cycle-stepped (no idle skipping): outputs and every timing counter
// must be identical to the idle-skipping run, and the cores' per-step check of the stepped
// count against the recurrence (an error of the run) must hold.
// Signed IF layers (issue 13, docs/isa.md version 3) run the same property on programs whose IF
// layers are signed with probability ½ (fewer cases: the ISA path is the same but the sign).
namespace {
void bit_identical_cases(const isa::RandomProgramOptions& o, int want_cases) {
  int cases = 0;
  for (uint64_t seed = 1; cases < want_cases; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 g(seed * 0x9E3779B97F4A7C15ull);
    const Case k = run_case(isa::random_program(seed, o), seed, g);
    if (!k.ok) return;
    const BackendResult &want = k.want, &got = k.got, &ticked = k.ticked;
    ASSERT_EQ(got.values, want.values) << "seed " << seed;
    const Counters &x = got.counters, &y = want.counters;
    expect_same_work(x, y);
    EXPECT_EQ(x.weight_reads, y.weight_reads);
    EXPECT_EQ(x.vmem_reads, y.vmem_reads);
    EXPECT_GT(x.cycles, 0u);
    uint64_t stalls = 0;
    for (const auto& kv : x.stalls) stalls += kv.second;
    EXPECT_LE(stalls, x.cycles);
    EXPECT_EQ(ticked.raw, want.raw);
    expect_same_timing(ticked.counters, x);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "failing seed " << seed;
      return;
    }
    ++cases;
  }
  EXPECT_GE(cases, want_cases);
}
}  // namespace

TEST(SystemcProperty, BitIdenticalToGolden) { bit_identical_cases({}, 220); }

TEST(SystemcProperty, SignedLayersBitIdenticalToGolden) {
  isa::RandomProgramOptions o;
  o.signed_if = 0.5;
  bit_identical_cases(o, 60);
}

// Issue 14: random programs rescheduled with random windows W, batches B and per-layer loop
// orders (docs/isa.md, "Windows") run bit-exact to golden in both modes, the two modes
// cycle-equal (with the cores' stepped-vs-closed-form check), and, when the batch is one
// hardware packet (the reuse counts are per packet), every dataflow counter equal to golden's.
// With parallel steps (docs/architecture.md, "Parallel steps"): two thirds of the cases draw
// P in 2..W and update units Pu in 1..B (from their own generator, so the cases of P = 1 are
// those of before).
namespace {
void time_batched_cases(const isa::RandomProgramOptions& o, int want_cases) {
  int cases = 0, one_packet = 0, parallel = 0, units = 0;
  uint64_t saved = 0;
  for (uint64_t seed = 1; cases < want_cases; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 g(seed * 0x2545F4914F6CDD1Dull), gp(seed);
    const isa::Program e = isa::random_program(seed, o);
    const isa::LoopSchedule s = isa::random_schedule(g, e, 5, 4);
    const uint32_t par = s.window > 1 && gp() % 3 ? 2 + static_cast<uint32_t>(gp() % (s.window - 1)) : 1;
    const uint32_t upd = par > 1 ? 1 + static_cast<uint32_t>(gp() % s.batch) : 1;
    parallel += par > 1;
    units += upd > 1;
    const Case k = run_case(isa::reschedule(e, s), seed, g, par, s.window, s.batch, upd);
    if (!k.ok) return;
    const arch::ArchSpec& a = k.a;
    const BackendResult &want = k.want, &got = k.got, &ticked = k.ticked;
    const Counters &x = got.counters, &y = want.counters;
    expect_same_work(x, y);
    if (k.samples <= static_cast<int>(a.packet.samples)) {
      ++one_packet;
      EXPECT_EQ(x.weight_reads, y.weight_reads);
      EXPECT_EQ(x.vmem_reads, y.vmem_reads);
      EXPECT_EQ(x.vmem_writes, y.vmem_writes);
      EXPECT_EQ(x.reuse, y.reuse);
    }
    saved += x.ac > x.weight_reads ? x.ac - x.weight_reads : 0;
    EXPECT_EQ(ticked.raw, want.raw);
    expect_same_timing(ticked.counters, x);
    EXPECT_EQ(ticked.counters.reuse, x.reuse);
    EXPECT_EQ(ticked.counters.weight_reads, x.weight_reads);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "failing seed " << seed;
      return;
    }
    ++cases;
  }
  EXPECT_GE(one_packet, want_cases / 3);
  EXPECT_GE(parallel, want_cases / 3);
  EXPECT_GE(units, want_cases / 6);
  EXPECT_GT(saved, 0u);
}
}  // namespace

TEST(SystemcProperty, TimeBatchedBitIdenticalToGoldenBothModes) { time_batched_cases({}, 60); }

TEST(SystemcProperty, SignedLayersTimeBatchedBitIdenticalToGoldenBothModes) {
  isa::RandomProgramOptions o;
  o.signed_if = 0.5;
  time_batched_cases(o, 30);
}

// A hand count of one time_batched window (docs/architecture.md, "Dataflows"): the hand
// program (one input, n_if = 2 IF neurons that fire with the input, 4 OUT) with T = 2 in one
// window W = 2, one sample, on the one-core tiny arch (wf = 1, vm = 1, H = 1).
TEST(SystemcCycles, TimeBatchedWindowByHand) {
  const isa::Program p = spikenerf::test::hand_window_program();
  const FixedBatch b = one_sample();
  GoldenBackend gold(p);
  const BackendResult want = gold.run_fixed(b);
  ASSERT_EQ(want.counters.input_spikes, 2u);  // the input spikes at t = 1 and t = 2
  for (bool skip : {true, false}) {
    SCOPED_TRACE(skip ? "idle skipping" : "cycle-stepped");
    const BackendResult r = run_sc(p, tiny_arch(), b, skip);
    EXPECT_EQ(r.raw, want.raw);
    // LAYER 0 (tb): S = 1, U = 1 row, n_spk = 2. Pushes: 1 + S + (U·wf + n_spk − U) + 1 = 5
    // cycles then 2 spikes (occ 2, last pop 7); 1 cycle then 2 spikes (occ 1 + 2 = 3, last pop
    // 6 + 3 = 9); the write-back, 1 cycle: T = 7, the last spike leaves the link at 9 + H = 10.
    // LAYER 1 (tb, OUT): U = 2 rows, n_spk = 4: 1 + 1 + (2 + 4 − 2) + 1 = 7, + 1, + 1 = 9.
    // CLR 1, SETT 1, WIN 1, ENC 1 + 2 steps × 1, LAYER 0 1 + 10, LAYER 1 1 + 9, LOOP 1,
    // HALT 1 = 29.
    EXPECT_EQ(r.counters.cycles, 29u);
    EXPECT_EQ(r.counters.weight_reads, 1u * 2 + 2u * 4);  // one row for layer 0, two for layer 1
    EXPECT_EQ(r.counters.vmem_reads, 2u + 4u);             // once per neuron for the window
    EXPECT_EQ(r.counters.reuse.at("bias_reads"), 2u + 4u);
  }
}

// The same window with P = 2 parallel steps (docs/architecture.md, "Parallel steps"): one slot
// group, so a row's adds for the sample's two steps land in one cycle; the updates still take
// one cycle per step (one sample's steps depend on each other: no cycle chains two updates).
TEST(SystemcCycles, ParallelStepsWindowByHand) {
  const isa::Program p = spikenerf::test::hand_window_program();
  const FixedBatch b = one_sample();
  GoldenBackend gold(p);
  const BackendResult want = gold.run_fixed(b);
  arch::ArchSpec a = tiny_arch();
  a.dataflow = arch::Dataflow::TIME_BATCHED;
  a.time_batch = {2, 1, 2, 4096, 2, 1};
  for (bool skip : {true, false}) {
    SCOPED_TRACE(skip ? "idle skipping" : "cycle-stepped");
    const BackendResult r = run_sc(p, a, b, skip);
    EXPECT_EQ(r.raw, want.raw);
    // LAYER 0 (tb): S = 1, U = 1 row, one add cycle (both steps in one group). Pushes:
    // 1 + S + (U·wf + adds − U) + 1 = 4 cycles then step 1's 2 spikes (pops 5, 6), 1 cycle then
    // step 2's 2 (occ 1 + 2, pops 7, 8); the write-back, 1 cycle: T = 6, the last spike leaves
    // the link at 8 + H = 9. LAYER 1 (tb, OUT): U = 2 rows, 2 add cycles: 1 + 1 + (2 + 2 − 2)
    // + 1 = 5, + 1 (step 2's update), + 1 = 7.
    // CLR 1, SETT 1, WIN 1, ENC 1 + 2, LAYER 0 1 + 9, LAYER 1 1 + 7, LOOP 1, HALT 1 = 26.
    EXPECT_EQ(r.counters.cycles, 26u);
    EXPECT_EQ(r.counters.stalls.at("spike_drain"), 3u);
    EXPECT_EQ(r.counters.busy.at("core0"), 9u + 7u);
    // The accesses do not depend on P.
    EXPECT_EQ(r.counters.weight_reads, 1u * 2 + 2u * 4);
    EXPECT_EQ(r.counters.vmem_reads, 2u + 4u);
    EXPECT_EQ(r.counters.ac, want.counters.ac);
  }
}

// Two samples (B = 2) through the P = 2 window with Pu = 1 and Pu = 2 update units: the Pu
// units update different samples of one step in one cycle (docs/architecture.md, "Parallel
// steps"); the FIFO (8) holds lanes × Pu = 8 spikes.
TEST(SystemcCycles, UpdateUnitsWindowByHand) {
  const isa::Program p = spikenerf::test::hand_window_program(2);
  const FixedBatch b = spikenerf::test::two_samples();
  GoldenBackend gold(p);
  const BackendResult want = gold.run_fixed(b);
  ASSERT_EQ(want.counters.input_spikes, 4u);
  for (uint32_t pu : {1u, 2u})
    for (bool skip : {true, false}) {
      SCOPED_TRACE(std::string(skip ? "idle skipping" : "cycle-stepped") + " Pu " + std::to_string(pu));
      arch::ArchSpec a = tiny_arch();
      a.dataflow = arch::Dataflow::TIME_BATCHED;
      a.time_batch = {2, 2, 4, 4096, 2, pu};
      const BackendResult r = run_sc(p, a, b, skip);
      EXPECT_EQ(r.raw, want.raw);
      // LAYER 0: S = 2, U = 1 row, adds = 2 (one per (row, sample, group)): the first update
      // after 1 + S + (1 + 2 − 1) + 1 = 6 cycles. Pu = 2: steps 1 and 2 push 4 spikes each at
      // 6 and 7 (pops 7..10, then 11..14), T = 7 + S = 9; Pu = 1: 2 spikes at 6, 7, 8, 9 (pops
      // 7..14), T = 9 + S = 11. Either way the last spike leaves at 14 + H = 15.
      // LAYER 1 (OUT): U = 2, adds = 4: 1 + S + (2 + 4 − 2) + 1 = 8, then n · ceil(S / Pu) − 1
      // more update cycles and S write-backs: Pu = 2: 8 + 1 + 2 = 11; Pu = 1: 8 + 3 + 2 = 13.
      // CLR 1, SETT 1, WIN 1, ENC 1 + 2 steps × 2 samples, LAYER 0 1 + 15, LAYER 1 1 + 11 (13),
      // LOOP 1, HALT 1 = 38 (40).
      EXPECT_EQ(r.counters.cycles, pu == 2 ? 38u : 40u);
      EXPECT_EQ(r.counters.busy.at("core0"), pu == 2 ? 15u + 11u : 15u + 13u);
      EXPECT_EQ(r.counters.ac, want.counters.ac);
    }
}
