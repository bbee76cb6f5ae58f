// The bound analysis of quantize against what golden actually sees (acceptance: a layer made
// to saturate is flagged and the golden counter sees it; an unflagged layer never saturates).
#include "../compiler/snn_fixtures.hpp"
#include "compiler/isa/numerics.hpp"
#include "compiler/passes/pipeline.hpp"
#include "sim/golden/golden_backend.hpp"

#include <gtest/gtest.h>

namespace spikenerf {
namespace {

using test::test_arch;
using test::tiny_snn;

TEST(Quantize, SaturatingLayerIsFlaggedAndGoldenCountsIt) {
  // Hidden biases ≈ 2.5 V_th: v gains 1.5 V_th per step and vmem 16 bits saturates within T.
  ir::SnnModel m = tiny_snn(2, 5, 6, 0.5, 0.05, 64, 64, 2.5);
  passes::CompileOptions o;
  o.vmem_bits = 16;
  passes::CompileState st;
  st.arch = test_arch();
  st.snn = m;
  st.opt = o;
  passes::run_pipeline(passes::snn_pipeline(), st);
  EXPECT_TRUE(st.low.nets[0].layers[0].bound.sat_reachable);
  EXPECT_GT(st.low.nets[0].layers[0].bound.z_max, num::vmem_max(16));
  EXPECT_TRUE(st.program.meta["nets"][0]["layers"][0]["bound"]["sat_reachable"].get<bool>());
  sim::GoldenBackend g(st.program);
  auto r = g.run(sim::random_batch(5, st.program, 0, 2, 4));
  EXPECT_GT(r.counters.saturations, 0u);
  // Without the offset and with 32-bit vmem nothing is flagged and nothing saturates. (At 16
  // bits the lower rail is reachable: v of an IF neuron has no lower reset, and 64 steps of
  // worst-case negative drive pass −2^15.)
  st.snn = tiny_snn(2, 5, 6, 0.15, 0.05, 64, 64, 0.0);
  st.opt.vmem_bits = 32;
  passes::run_pipeline(passes::snn_pipeline(), st);
  EXPECT_FALSE(st.low.nets[0].layers[0].bound.sat_reachable);
  sim::GoldenBackend g2(st.program);
  EXPECT_EQ(g2.run(sim::random_batch(5, st.program, 0, 2, 4)).counters.saturations, 0u);
}

// Whenever no layer is flagged, golden sees no saturation; with signed IF layers (issue 13) too,
// whose −1 branch moves v up by 2^F and whose spikes reach the next layer as ±1.
class QuantizeBound : public ::testing::TestWithParam<bool> {};

TEST_P(QuantizeBound, IsSoundOnRandomModels) {
  int unflagged = 0, flagged = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    ir::SnnModel m = tiny_snn(seed, 1 + seed % 7, 1 + seed % 9, 0.2 + (seed % 5) * 0.3, 0.3 * (seed % 4), 8 + seed % 24,
                              4, (seed % 3) * 0.6);
    for (auto& L : m.nets[0].layers) L.signed_spikes = GetParam() && L.kind == ir::SnnLayerKind::IF;
    passes::CompileOptions o;
    o.vmem_bits = 8 + static_cast<uint32_t>(seed % 12);
    o.weight_bits = 4 + static_cast<uint32_t>(seed % 13);
    const isa::Program p = passes::compile_snn(m, test_arch(), o);
    bool any = false;
    for (const auto& l : p.meta["nets"][0]["layers"]) any |= l["bound"]["sat_reachable"].get<bool>();
    sim::GoldenBackend g(p);
    const auto r = g.run(sim::random_batch(seed, p, 0, 3, 5));
    if (!any) {
      ++unflagged;
      EXPECT_EQ(r.counters.saturations, 0u) << "seed " << seed;
    } else {
      ++flagged;
    }
  }
  EXPECT_GT(unflagged, 5);
  EXPECT_GT(flagged, 5);
}

INSTANTIATE_TEST_SUITE_P(Neurons, QuantizeBound, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "Signed" : "If"; });

// A signed SNN layer lowers to a signed descriptor (format version 3) and golden runs it.
TEST(Quantize, SignedLayersReachTheProgram) {
  ir::SnnModel m = tiny_snn(3, 4, 5, 0.5, 0.1, 16, 16, 0.0);
  m.nets[0].layers[0].signed_spikes = true;
  const isa::Program p = passes::compile_snn(m, test_arch(), {});
  EXPECT_TRUE(p.nets[0].layers[0].sgn);
  for (size_t l = 1; l < p.nets[0].layers.size(); ++l) EXPECT_FALSE(p.nets[0].layers[l].sgn);
  EXPECT_EQ(p.meta["nets"][0]["layers"][0]["kind"], "SIF");
  sim::GoldenBackend g(p);
  EXPECT_GT(g.run(sim::random_batch(5, p, 0, 2, 4)).counters.spikes, 0u);
}

}  // namespace
}  // namespace spikenerf
