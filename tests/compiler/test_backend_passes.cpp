// quantize, map, schedule, emit and the assembler, on small hand-built SNN models.
#include "arch/src/spec.hpp"
#include "compiler/ir/snn.hpp"
#include "compiler/isa/asm.hpp"
#include "compiler/isa/numerics.hpp"
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "compiler/passes/map.hpp"
#include "compiler/passes/pipeline.hpp"
#include "compiler/passes/quantize.hpp"
#include "workloads/io/error.hpp"
#include "snn_fixtures.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <sstream>

namespace spikenerf {
namespace {

using ::testing::HasSubstr;
using test::error_of;
using test::test_arch;
using test::tiny_snn;

TEST(Quantize, ChooseFFollowsTheRule) {
  using isa::LayerKind;
  EXPECT_EQ(passes::choose_F(1.0, 0, LayerKind::IF, 16, 32), 15u);   // ceil(log2 1) = 0
  EXPECT_EQ(passes::choose_F(0.75, 0, LayerKind::IF, 16, 32), 15u);  // ceil(log2 .75) = 0
  EXPECT_EQ(passes::choose_F(0.5, 0, LayerKind::IF, 16, 32), 16u);   // exactly 2^−1
  EXPECT_EQ(passes::choose_F(3.0, 0, LayerKind::IF, 16, 32), 13u);   // ceil(log2 3) = 2
  EXPECT_EQ(passes::choose_F(3.0, 0, LayerKind::IF, 8, 32), 5u);
  // vmem 16: F ≤ 14, then |b|·2^F ≤ 2^14 lowers it to 12 for |b| = 3.
  EXPECT_EQ(passes::choose_F(0.1, 0, LayerKind::IF, 16, 16), 14u);
  EXPECT_EQ(passes::choose_F(0.1, 3.0, LayerKind::IF, 16, 16), 12u);
  EXPECT_EQ(passes::choose_F(0.001, 0, LayerKind::IF, 16, 32), 24u);  // ceil(log2 .001) = −9
  EXPECT_EQ(passes::choose_F(1e-5, 0, LayerKind::IF, 16, 32), 30u);   // 31, capped at vb − 2
  EXPECT_EQ(passes::choose_F(1e-5, 0, LayerKind::OUT, 16, 32), 31u);  // OUT cap is 46
  EXPECT_EQ(passes::choose_F(1e6, 0, LayerKind::IF, 16, 32), 0u);     // never negative
}

TEST(Quantize, BoundAnalysisByHand) {
  // V_th = 4, inputs with weights 3 and −1 (spikes ±1), bias 1: per step z moves by at most
  // up = 1+3+1 = 5, at least dn = 1−3−1 = −3. Step 1: z ∈ [−3, 5], v ∈ [−3, max(5−4, 3)] = [−3, 3];
  // step 2: z ∈ [−6, 8], v ∈ [−6, 4]; step 3: z ∈ [−9, 9].
  ir::QLayer q;
  q.kind = isa::LayerKind::IF;
  q.n_out = 1;
  q.F = 2;
  q.src = {{isa::SrcKind::INPUT, 0, 0, 2, 0}};
  q.W = {3, -1};
  q.b = {1};
  auto b = passes::bound_layer(q, 3, 32);
  EXPECT_EQ(b.z_max, 9);
  EXPECT_EQ(b.z_min, -9);
  EXPECT_FALSE(b.sat_reachable);
  b = passes::bound_layer(q, 1, 32);
  EXPECT_EQ(b.z_max, 5);
  EXPECT_EQ(b.z_min, -3);
  // vmem_bits 8 and 100 steps: z reaches below −128.
  EXPECT_TRUE(passes::bound_layer(q, 100, 8).sat_reachable);
  // A layer source spikes 0/1: weight −1 from a layer can only lower z.
  q.src[0].kind = isa::SrcKind::LAYER;
  b = passes::bound_layer(q, 1, 32);
  EXPECT_EQ(b.z_max, 4);   // 1 + 3
  EXPECT_EQ(b.z_min, 0);   // 1 − 1
  // A signed source layer (issue 13) spikes ±1 again: the input bounds of step 1.
  b = passes::bound_layer(q, 1, 32, {true});
  EXPECT_EQ(b.z_max, 5);
  EXPECT_EQ(b.z_min, -3);
}

TEST(Quantize, WeightsRoundHalfAwayAtTheLayerScale) {
  ir::SnnModel m = tiny_snn(1, 3, 4, 0.9, 0.1, 8, 8);
  m.nets[0].layers[0].W(0, 0) = 0.9;           // max |W| = 0.9 → F = 15
  m.nets[0].layers[0].W(1, 0) = 1.5 / 32768.0;  // 1.5 LSB → 2 (half away)
  m.nets[0].layers[0].W(2, 0) = -1.5 / 32768.0;  // → −2
  passes::QuantizeSpec s;
  const auto low = passes::quantize(m, s);
  const auto& q = low.nets[0].layers[0];
  EXPECT_EQ(q.F, 15u);
  EXPECT_EQ(q.W[0], static_cast<int16_t>(std::lround(0.9 * 32768)));
  EXPECT_EQ(q.W[1 * 4 + 0], 2);
  EXPECT_EQ(q.W[2 * 4 + 0], -2);
  // τ = round(τ · T_temp · 2^F_σ · 2^12)
  const auto& sig = low.nets[0].layers[1];
  EXPECT_EQ(low.nets[0].tau, static_cast<uint64_t>(std::llround(2.0 * 8 * std::ldexp(1.0, static_cast<int>(sig.F) + 12))));
}

TEST(Map, SramCapacityErrorsNameLayerAndCore) {
  // 64 inputs × 256 neurons × 2 B / 2 cores = 16384 B + 512 B bias per core.
  ir::SnnModel m = tiny_snn(3, 64, 256, 0.5, 0.1, 8, 8);
  const auto low = passes::quantize(m, {});
  auto l2 = low;
  EXPECT_THAT(error_of([&] { passes::map_to_arch(l2, test_arch("8 KiB")); }),
              HasSubstr("coarse layer 0 ('hidden') needs 16896 B of weight SRAM, core 0 has 8192 B"));
  l2 = low;
  // Each layer fits 17 KiB alone (16896 B and 256·4·2/2 + 8 B), but not both.
  EXPECT_THAT(error_of([&] { passes::map_to_arch(l2, test_arch("17 KiB")); }),
              HasSubstr("needs 17928 B of weight SRAM on core 0 (all 2 layers resident), core 0 has 17408 B"));
  l2 = low;
  passes::map_to_arch(l2, test_arch());
  ASSERT_EQ(l2.nets[0].layers[0].cores.size(), 2u);
  EXPECT_EQ(l2.nets[0].layers[0].cores[1].begin, 128);
  EXPECT_EQ(l2.nets[0].layers[1].cores.size(), 2u);  // 4 OUT neurons: 2 + 2
  // Per sample on core 0: 128 IF neurons × 4 B + 2 OUT neurons × 6 B = 524 B; 32 KiB / 524 = 62.
  EXPECT_EQ(l2.nets[0].vmem_bytes_per_sample, 524u);
  EXPECT_EQ(l2.max_packet_samples, 62u);
  l2 = low;
  l2.weight_bits = 16;
  auto a = test_arch();
  a.weight_bits = 8;
  EXPECT_THAT(error_of([&] { passes::map_to_arch(l2, a); }), HasSubstr("weight_bits 16 exceeds the 8 bits"));
}

// Issue 14: on a time_batched spec map checks the psum registers and the spike buffer the
// windows need (one line naming the field), and schedule emits WIN W, B and LAYER l, tb.
TEST(Map, TimeBatchedChecksBufferSpaceAndSchedulesWindows) {
  passes::CompileState st;
  st.arch = test_arch();
  st.arch.dataflow = arch::Dataflow::TIME_BATCHED;
  st.arch.time_batch = {4, 8, 32, 1 << 30};
  st.snn = tiny_snn(4, 6, 10, 0.6, 0.2, 12, 5);
  passes::run_pipeline(passes::snn_pipeline(), st);
  const auto& code = st.program.nets[0].code;
  isa::LoopSchedule s{4, 8, {}};
  EXPECT_EQ(code, isa::canonical_code(2, 12, 5, 1, 0, s));
  EXPECT_EQ(code[2], (isa::Instr{isa::Op::WIN, 4, 8}));
  EXPECT_EQ(code[4], (isa::Instr{isa::Op::LAYER, 0, 1}));
  const uint64_t need = st.program.meta["arch"]["time_batch"]["spike_buffer_bytes_needed"].get<uint64_t>();
  EXPECT_GT(need, 0u);
  const std::string bytes = isa::serialize_program(st.program);
  EXPECT_EQ(bytes[4], 2);
  const std::string text = isa::disassemble(st.program);
  EXPECT_THAT(text, HasSubstr("WIN 4, 8"));
  EXPECT_THAT(text, HasSubstr("LAYER 1, tb"));
  EXPECT_EQ(isa::serialize_program(isa::assemble(text, "w.s")), bytes);
  // Exactly the need fits; one byte less does not.
  st.arch.time_batch.spike_buffer_bytes = need;
  EXPECT_NO_THROW(passes::run_pipeline(passes::snn_pipeline(), st));
  st.arch.time_batch.spike_buffer_bytes = need - 1;
  EXPECT_THAT(error_of([&] { passes::run_pipeline(passes::snn_pipeline(), st); }),
              HasSubstr("time_batch.spike_buffer of architecture"));
  st.arch.time_batch = {4, 8, 31, 1 << 30};
  EXPECT_THAT(error_of([&] { passes::run_pipeline(passes::snn_pipeline(), st); }),
              HasSubstr("time_batch.psum_entries is 31, a window of time_window 4 x sample_batch 8 needs 32"));
  st.arch.dataflow = arch::Dataflow::EVENT;  // the event program is version 1 as before
  passes::run_pipeline(passes::snn_pipeline(), st);
  EXPECT_EQ(isa::serialize_program(st.program)[4], 1);
  EXPECT_FALSE(st.program.meta["arch"].contains("time_batch"));
}

TEST(Pipeline, EmitsTheCanonicalProgramAndRoundTrips) {
  passes::CompileState st;
  st.arch = test_arch();
  st.snn = tiny_snn(4, 6, 10, 0.6, 0.2, 12, 5);
  std::ostringstream dump;
  passes::run_pipeline(passes::snn_pipeline(), st, {"quantize", "emit"}, &dump);
  EXPECT_THAT(dump.str(), HasSubstr("; ---- IR after quantize ----"));
  EXPECT_THAT(dump.str(), HasSubstr("layer 0 hidden IF n_out 10"));
  EXPECT_THAT(dump.str(), HasSubstr(".code 13"));
  const auto& code = st.program.nets[0].code;
  EXPECT_EQ(code, isa::canonical_code(2, 12, 5, 1, 0));
  EXPECT_EQ(code.size(), 13u);  // CLR, SETT, ENC, 2×LAYER, LOOP, ETS, SETT, ENC, 2×LAYER, LOOP, HALT
  EXPECT_EQ(st.program.arch_hash, arch::arch_hash(st.arch));
  EXPECT_EQ(st.program.meta["T"], 12);
  EXPECT_EQ(st.program.meta["scene"]["near"], 2.0);
  const std::string bytes = isa::serialize_program(st.program);
  EXPECT_EQ(isa::serialize_program(isa::parse_program(bytes, "mem", arch::arch_hash(st.arch))), bytes);
  EXPECT_THAT(error_of([&] { isa::parse_program(bytes, "mem", arch::arch_hash(test_arch("64 KiB", 4))); }),
              HasSubstr("architecture mismatch"));
  // T_temp = T: no ETS, no phase 2.
  st.opt.t_temp = 12;
  passes::run_pipeline(passes::snn_pipeline(), st);
  for (const auto& in : st.program.nets[0].code) EXPECT_NE(in.op, isa::Op::ETS);
  EXPECT_THAT(error_of([&] { passes::run_pipeline(passes::snn_pipeline(), st, {"fold"}, &dump); }),
              HasSubstr("unknown pass 'fold' (the pipeline is: quantize, map, schedule, emit)"));
}

TEST(Asm, DisasmAsmRoundTripsRandomProgramsByteForByte) {
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const isa::Program p = isa::random_program(seed);
    const std::string text = isa::disassemble(p);
    const isa::Program q = isa::assemble(text, "r.s");
    ASSERT_EQ(isa::serialize_program(q), isa::serialize_program(p)) << "seed " << seed;
    EXPECT_EQ(isa::disassemble(q), text);
  }
}

TEST(Asm, ErrorsNameTheLine) {
  const std::string text = isa::disassemble(isa::random_program(3));
  auto replace_line = [&](const std::string& prefix, const std::string& with) {
    std::istringstream is(text);
    std::string l, out;
    bool done = false;
    while (std::getline(is, l)) {
      if (!done && l.rfind(prefix, 0) == 0) {
        l = with;
        done = true;
      }
      out += l + "\n";
    }
    return out;
  };
  EXPECT_THAT(error_of([&] { isa::assemble(replace_line("  CLR", "  JUMP 3"), "x.s"); }),
              HasSubstr("unknown mnemonic 'JUMP'"));
  EXPECT_THAT(error_of([&] { isa::assemble(replace_line(".consts", ".consts seed=1"), "x.s"); }),
              HasSubstr("missing field 'coding'"));
  EXPECT_THAT(error_of([&] { isa::assemble(replace_line(".arch", ""), "x.s"); }), HasSubstr("missing .arch"));
  EXPECT_THAT(error_of([&] { isa::assemble(text, "x.s", uint64_t{7}); }), HasSubstr("does not match the architecture"));
  EXPECT_THAT(error_of([&] { isa::assemble(replace_line(".meta", ".meta {"), "x.s"); }), HasSubstr(".meta is not valid JSON"));
}

}  // namespace
}  // namespace spikenerf
