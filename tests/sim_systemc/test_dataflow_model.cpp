// The dataflow model's `event` counts, built from golden's spike trace, against the counters
// systemc measures on the same random programs; and the time_batched counts' invariants.
#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/common/dataflow_model.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/systemc/systemc_backend.hpp"
#include "tests/sim_systemc/hand_program.hpp"

#include <gtest/gtest.h>

#include <memory>

using namespace spikenerf;
using namespace spikenerf::sim;

namespace {
// Random program `seed` built for `a`, one batch of 3 × 4 samples, golden's event run of it
// with its spike trace tallied over grid `g`.
struct Traced {
  isa::Program p;
  int net = 0;
  SampleBatch b;
  std::unique_ptr<DataflowTally> tally;
  BackendResult ev;
};
std::unique_ptr<Traced> traced(uint64_t seed, const arch::ArchSpec& a, const DataflowGrid& g) {
  auto r = std::make_unique<Traced>();
  r->p = isa::random_program(seed);
  r->p.arch_hash = arch::arch_hash(a);
  r->net = static_cast<int>(seed % r->p.nets.size());
  r->b = random_batch(seed, r->p, r->net, 3, 4);
  r->tally = std::make_unique<DataflowTally>(r->p, g);
  GoldenBackend gold(r->p);
  gold.set_dataflow_tally(r->tally.get());
  r->ev = gold.run(r->b);
  return r;
}
}  // namespace

TEST(DataflowModel, EventCountsEqualSystemcCounters) {
  const arch::ArchSpec a = arch::load_arch_named("default");
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    DataflowGrid g;
    g.windows = {1, 2, 5};
    g.batches = {1, 3};
    const auto tr = traced(seed, a, g);
    const isa::Program& p = tr->p;
    const int net = tr->net;
    const SampleBatch& b = tr->b;
    const DataflowTally& tally = *tr->tally;
    const BackendResult& want = tr->ev;
    SystemcBackend sc(p, a);
    const BackendResult got = sc.run(b);
    ASSERT_EQ(got.raw, want.raw);
    const Counters& c = got.counters;
    const auto& L = tally.layers()[static_cast<size_t>(net)];
    const auto& layers = p.nets[static_cast<size_t>(net)].layers;
    uint64_t wr = 0, vr = 0;
    for (size_t l = 0; l < layers.size(); ++l) {
      EXPECT_EQ(layers[l].n_out * L[l].spike_events, c.ac_per_layer[l]) << "layer " << l;
      wr += layers[l].n_out * L[l].spike_events;
      vr += layers[l].n_out * L[l].layer_steps;
      // W = 1, B = 1 reuses nothing: one weight row per spike. Windows and batches only merge.
      EXPECT_EQ(L[l].unique_rows[0], L[l].spike_events) << "layer " << l;
      EXPECT_EQ(L[l].sample_windows[0], L[l].layer_steps);
      for (size_t k = 1; k < g.size(); ++k) EXPECT_LE(L[l].unique_rows[k], L[l].unique_rows[0]);
      EXPECT_LE(L[l].unique_rows[2 * 2 + 1], L[l].unique_rows[2 * 2]);  // W = 5: B = 3 ≤ B = 1
    }
    EXPECT_EQ(wr, c.weight_reads);
    EXPECT_EQ(vr, c.vmem_reads);
    EXPECT_EQ(vr, c.vmem_writes);
    // Priced, the event model's memory terms equal those of the measured counters.
    const ArchEnergy m = snn_price(dataflow_accesses(tally, 0, Dataflow::EVENT, c, p, a), p, a, t);
    const ArchEnergy e = snn_price(snn_event_accesses(c, p, a), p, a, t);
    for (const char* k : {"weight_sram", "vmem_sram", "bias_sram", "registers", "spike_buffer", "ac_lanes"})
      EXPECT_DOUBLE_EQ(m.per_component.at(k), e.per_component.at(k)) << k;
  }
}

// Issue 14: the time_batched counts the model derives from the event run's trace equal the
// counters systemc measures running the program rescheduled for that window and batch; priced,
// the memory and register terms agree.
// With parallel steps (P = 1 + seed mod W, Pu = 1 + seed mod B on the arch, "Parallel steps")
// the counts are the same.
TEST(DataflowModel, TimeBatchedCountsEqualSystemcCounters) {
  const arch::ArchSpec a0 = arch::load_arch_named("default");
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  uint64_t saved = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    isa::LoopSchedule s;
    s.window = 1 + static_cast<uint32_t>(seed % 5);
    s.batch = 1 + static_cast<uint32_t>(seed % 3);
    arch::ArchSpec a = a0;
    a.dataflow = arch::Dataflow::TIME_BATCHED;
    a.time_batch = {s.window, s.batch, s.window * s.batch, uint64_t{1} << 30, 1 + static_cast<uint32_t>(seed % s.window),
                    1 + static_cast<uint32_t>(seed % s.batch)};
    a.spike_fifo.depth = std::max(a.spike_fifo.depth, a.lanes_per_core * a.time_batch.update_units);
    DataflowGrid g;
    g.parallel_steps = a.time_batch.parallel_steps;
    g.update_units = a.time_batch.update_units;
    g.windows = {s.window};
    g.batches = {s.batch};
    const auto tr = traced(seed, a, g);
    const isa::Program& p = tr->p;
    const isa::Program q = isa::reschedule(p, s);
    const DataflowTally& tally = *tr->tally;
    const BackendResult& ev = tr->ev;
    SystemcBackend sc(q, a);
    const BackendResult got = sc.run(tr->b);
    ASSERT_EQ(got.raw, ev.raw);
    const Counters& c = got.counters;
    const SnnAccesses m = dataflow_accesses(tally, 0, Dataflow::TIME_BATCHED, ev.counters, p, a);
    EXPECT_DOUBLE_EQ(m.weight_rd, static_cast<double>(c.weight_reads) * a.weight_bits);
    EXPECT_DOUBLE_EQ(m.vmem_rd, static_cast<double>(c.vmem_reads) * a.vmem_bits);
    EXPECT_DOUBLE_EQ(m.vmem_wr, static_cast<double>(c.vmem_writes) * a.vmem_bits);
    EXPECT_DOUBLE_EQ(m.bias_rd, static_cast<double>(c.reuse.at("bias_reads")) * 32);
    EXPECT_DOUBLE_EQ(m.psum.reads, static_cast<double>(c.reuse.at("psum_reads")));
    EXPECT_DOUBLE_EQ(m.psum.writes, static_cast<double>(c.reuse.at("psum_writes")));
    EXPECT_DOUBLE_EQ(m.weight.reads, static_cast<double>(c.reuse.at("weight_reg_reads")));
    EXPECT_DOUBLE_EQ(m.weight.writes, static_cast<double>(c.reuse.at("weight_reg_writes")));
    EXPECT_DOUBLE_EQ(m.vmem.reads, static_cast<double>(c.reuse.at("vmem_reg_reads")));
    EXPECT_DOUBLE_EQ(m.vmem.writes, static_cast<double>(c.reuse.at("vmem_reg_writes")));
    // energy_arch prices the measured counters with the model's rows.
    const ArchEnergy em = snn_price(m, p, a, t);
    const ArchEnergy ec = snn_price(snn_event_accesses(c, q, a), q, a, t);
    for (const char* k : {"weight_sram", "vmem_sram", "bias_sram", "registers", "ac_lanes"})
      EXPECT_DOUBLE_EQ(em.per_component.at(k), ec.per_component.at(k)) << k;
    saved += ev.counters.weight_reads - c.weight_reads;
  }
  EXPECT_GT(saved, 0u);
}

// The parallel-steps tallies by hand (docs/architecture.md, "Parallel steps"): the hand
// program's layer 0 (one input row), one sample, T = 4 in one window W = 4; the input spikes
// at t = 1, 2, 3 and the layer runs at t = 1..4. Groups of P slots: P = 1 {1}{2}{3}{4},
// P = 2 {1,2}{3,4}, P = 3 {1,2,3}{4}, P = 4 {1..4}; with an ETS after t = 2 the windows are {1,2}{3,4} and P = 4
// is clipped to each.
TEST(DataflowModel, ParallelStepGroupsByHand) {
  const isa::Program p = spikenerf::test::hand_program(1, 1);
  struct Want {
    uint32_t P;
    bool ets;
    uint64_t row_groups, sample_groups;
  };
  for (const Want w : {Want{1, false, 3, 4}, Want{2, false, 2, 2}, Want{4, false, 1, 1}, Want{3, false, 1, 2},
                       Want{4, true, 2, 2}, Want{1, true, 3, 4}}) {
    SCOPED_TRACE("P " + std::to_string(w.P) + (w.ets ? " ets" : ""));
    DataflowGrid g;
    g.windows = {4};
    g.parallel_steps = w.P;
    DataflowTally tally(p, g);
    SpikeTrace tr;
    tr.reset(p.nets[0], 1, 4);
    for (uint32_t t = 1; t <= 4; ++t) tr.ran(0, 0, t);
    for (uint32_t t = 1; t <= 3; ++t) tr.spike(0, 0, 0, t);
    if (w.ets) tr.boundary(2);
    tally.add_packet(0, tr);
    const LayerTally& L = tally.layers()[0][0];
    EXPECT_EQ(L.spike_events, 3u);
    EXPECT_EQ(L.row_groups[0], w.row_groups);
    EXPECT_EQ(L.sample_groups[0], w.sample_groups);
  }
}

// The update-unit tally by hand (docs/architecture.md, "Parallel steps"): three samples in
// batches of 2; samples 0 and 1 run t = 1..4, sample 2 t = 1..2. Batch {0, 1}: 4 steps of
// ceil(2 / Pu) update cycles, batch {2}: 2 steps of 1. Pu = 1: 4 · 2 + 2 = 10; Pu = 2: 4 + 2 = 6.
TEST(DataflowModel, UpdateGroupsByHand) {
  const isa::Program p = spikenerf::test::hand_program(1, 1);
  for (const uint32_t pu : {1u, 2u}) {
    SCOPED_TRACE("Pu " + std::to_string(pu));
    DataflowGrid g;
    g.windows = {4};
    g.batches = {2};
    g.update_units = pu;
    DataflowTally tally(p, g);
    SpikeTrace tr;
    tr.reset(p.nets[0], 3, 4);
    for (int smp = 0; smp < 3; ++smp)
      for (uint32_t t = 1; t <= (smp < 2 ? 4u : 2u); ++t) tr.ran(smp, 0, t);
    tally.add_packet(0, tr);
    EXPECT_EQ(tally.layers()[0][0].update_groups[0], pu == 1 ? 10u : 6u);
  }
}
