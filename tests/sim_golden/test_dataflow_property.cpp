// Issue 14: the dataflow is a loop order, never a result. Over random programs, each run in its
// event form and rescheduled with random windows W, samples batches B and per-layer loop
// orders (docs/isa.md, "Windows"), golden's outputs and every dataflow-independent counter are
// identical, and the counters the dataflow changes (weight and vmem SRAM, bias reads, lane
// register files) equal what the dataflow model (sim/common/dataflow_model) derives from the
// event run's spike trace. The seed is printed on failure.
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/common/dataflow_model.hpp"
#include "sim/golden/golden_backend.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <random>

namespace spikenerf {
namespace {

using isa::LoopOrder;

TEST(DataflowProperty, GoldenOutputsAreBitIdenticalAcrossDataflows) {
  uint64_t cases = 0, tb_layers = 0, ev_layers = 0, saved = 0, sats = 0, stopped = 0;
  for (uint64_t seed = 0; seed < 220; ++seed) {
    std::mt19937_64 g(seed * 7919 + 3);
    const isa::Program p = isa::random_program(seed);
    isa::LoopSchedule s;
    s.window = 1 + static_cast<uint32_t>(g() % 6);
    s.batch = 1 + static_cast<uint32_t>(g() % 5);
    const size_t L = p.nets[0].layers.size();
    bool same_layers = true;
    for (const auto& n : p.nets) same_layers &= n.layers.size() == L;
    if (same_layers && g() % 4 == 0)  // a per-layer mix of loop orders
      for (size_t l = 0; l < L; ++l) s.order.push_back(g() % 2 ? LoopOrder::TIME_BATCHED : LoopOrder::EVENT);
    const isa::Program q = isa::reschedule(p, s);
    // The windowed program is a valid version-2 file and survives the round trip.
    const std::string bytes = isa::serialize_program(q);
    ASSERT_EQ(bytes[4], 2) << "seed " << seed;
    ASSERT_EQ(isa::parse_program(bytes, "mem").nets[0].code, q.nets[0].code) << "seed " << seed;
    for (size_t net = 0; net < p.nets.size(); ++net) {
      const int rays = 1 + static_cast<int>(g() % 6), spr = 1 + static_cast<int>(g() % 8);
      const sim::FixedBatch b = sim::quantize_inputs(sim::random_batch(seed, p, static_cast<int>(net), rays, spr), p);
      sim::GoldenBackend ge(p, 1), gw(q, 1 + static_cast<int>(g() % 3));
      sim::DataflowGrid grid;
      grid.windows = {s.window};
      grid.batches = {s.batch};
      sim::DataflowTally tally(p, grid);
      ge.set_dataflow_tally(&tally);
      const sim::BackendResult re = ge.run_fixed(b), rw = gw.run_fixed(b);
      ASSERT_EQ(re.raw, rw.raw) << "seed " << seed << " net " << net;
      ASSERT_EQ(re.t_actual, rw.t_actual) << "seed " << seed << " net " << net;
      const sim::Counters &e = re.counters, &w = rw.counters;
      // What no dataflow changes.
      EXPECT_EQ(e.samples, w.samples) << "seed " << seed;
      EXPECT_EQ(e.sample_steps, w.sample_steps) << "seed " << seed;
      EXPECT_EQ(e.input_spikes, w.input_spikes) << "seed " << seed;
      EXPECT_EQ(e.spikes_per_layer, w.spikes_per_layer) << "seed " << seed;
      EXPECT_EQ(e.ac_per_layer, w.ac_per_layer) << "seed " << seed;
      EXPECT_EQ(e.bias_add, w.bias_add) << "seed " << seed;
      EXPECT_EQ(e.saturations, w.saturations) << "seed " << seed;
      EXPECT_EQ(e.rng_calls, w.rng_calls) << "seed " << seed;
      EXPECT_EQ(e.ets_stopped, w.ets_stopped) << "seed " << seed;
      EXPECT_EQ(e.ets_continued, w.ets_continued) << "seed " << seed;
      EXPECT_TRUE(e.reuse.empty());
      // What the dataflow changes, per layer from the event run's trace.
      const isa::Network& n = q.nets[net];
      uint64_t wr = 0, vr = 0, bias = 0, wreg_w = 0, wreg_r = 0, psum = 0, vreg = 0;
      bool any_tb = false;
      for (size_t l = 0; l < n.layers.size(); ++l) {
        const sim::LayerTally& y = tally.layers()[net][l];
        const uint64_t no = n.layers[l].n_out;
        const bool tb = s.order.empty() || s.order[l] == LoopOrder::TIME_BATCHED;
        any_tb |= tb;
        (tb ? tb_layers : ev_layers) += 1;
        wr += no * (tb ? y.unique_rows[0] : y.spike_events);
        vr += no * (tb ? y.sample_windows[0] : y.layer_steps);
        if (!tb) continue;
        bias += no * y.batch_windows[0];
        wreg_w += no * y.unique_rows[0];
        wreg_r += no * y.spike_events;
        psum += no * (y.spike_events + y.layer_steps);
        vreg += no * y.layer_steps;
      }
      EXPECT_EQ(w.weight_reads, wr) << "seed " << seed << " net " << net;
      EXPECT_EQ(w.vmem_reads, vr) << "seed " << seed << " net " << net;
      EXPECT_EQ(w.vmem_writes, vr) << "seed " << seed << " net " << net;
      if (any_tb) {
        auto at = [&](const char* k) { return w.reuse.count(k) ? w.reuse.at(k) : ~uint64_t{0}; };
        EXPECT_EQ(at("bias_reads"), bias) << "seed " << seed << " net " << net;
        EXPECT_EQ(at("weight_reg_writes"), wreg_w) << "seed " << seed << " net " << net;
        EXPECT_EQ(at("weight_reg_reads"), wreg_r) << "seed " << seed << " net " << net;
        EXPECT_EQ(at("psum_reads"), psum) << "seed " << seed << " net " << net;
        EXPECT_EQ(at("psum_writes"), psum) << "seed " << seed << " net " << net;
        EXPECT_EQ(at("vmem_reg_reads"), 2 * vreg) << "seed " << seed << " net " << net;
        EXPECT_EQ(at("vmem_reg_writes"), vreg) << "seed " << seed << " net " << net;
      }
      EXPECT_LE(w.weight_reads, e.weight_reads);
      saved += e.weight_reads - std::min(e.weight_reads, w.weight_reads);
      sats += e.saturations;
      stopped += e.ets_stopped;
      ++cases;
    }
  }
  EXPECT_GE(cases, 200u);
  // The generator must exercise both orders, reuse, saturation and the ETS split.
  EXPECT_GT(tb_layers, 100u);
  EXPECT_GT(ev_layers, 20u);
  EXPECT_GT(saved, 0u);
  EXPECT_GT(sats, 0u);
  EXPECT_GT(stopped, 0u);
}

// A LAYER loop order or a WIN needs version 2; a version-1 file with one is rejected, and an
// event program is still written as version 1, byte for byte as before.
TEST(DataflowProperty, ProgramFormatVersions) {
  const isa::Program p = isa::random_program(4);
  const std::string v1 = isa::serialize_program(p);
  EXPECT_EQ(v1[4], 1);
  isa::LoopSchedule s;
  s.window = 3;
  s.batch = 2;
  const std::string v2 = isa::serialize_program(isa::reschedule(p, s));
  EXPECT_EQ(v2[4], 2);
  std::string bad = v2;
  bad[4] = 1;
  try {
    isa::parse_program(bad, "x.snp");
    ADD_FAILURE() << "version 1 with WIN accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("WIN needs program format version 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spikenerf
