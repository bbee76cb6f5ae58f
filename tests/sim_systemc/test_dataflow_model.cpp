// The dataflow model's `event` counts, built from golden's spike trace, against the counters
// systemc measures on the same random programs; and the time_batched counts' invariants.
#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/common/dataflow_model.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/systemc/systemc_backend.hpp"

#include <gtest/gtest.h>

using namespace spikenerf;
using namespace spikenerf::sim;

TEST(DataflowModel, EventCountsEqualSystemcCounters) {
  const arch::ArchSpec a = arch::load_arch_named("default");
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    isa::Program p = isa::random_program(seed);
    p.arch_hash = arch::arch_hash(a);
    const int net = static_cast<int>(seed % p.nets.size());
    const SampleBatch b = random_batch(seed, p, net, 3, 4);
    DataflowGrid g;
    g.windows = {1, 2, 5};
    g.batches = {1, 3};
    DataflowTally tally(p, g);
    GoldenBackend gold(p);
    gold.set_dataflow_tally(&tally);
    const BackendResult want = gold.run(b);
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
