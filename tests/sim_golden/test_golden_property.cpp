// Properties over random programs: encode/decode and file round trips, and golden against a
// second, deliberately naive interpreter written straight from docs/isa.md (instruction-major,
// no traces, no event lists). The seed is printed on failure.
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/golden/golden_backend.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <random>

namespace spikenerf {
namespace {

using isa::Instr;
using isa::Op;

TEST(IsaEncoding, DecodeInvertsEncode) {
  std::mt19937 g(5);
  for (int k = 0; k < 20000; ++k) {
    Instr in;
    in.op = static_cast<Op>(g() % 9);
    switch (in.op) {
      case Op::SETT:
      case Op::WIN:
        in.a = g() % 8192;
        in.b = g() % 8192;
        break;
      case Op::LAYER:
        in.a = g() % 256;
        in.b = g() % 2;
        break;
      case Op::LOOP: in.a = g() % 65536; break;
      case Op::ETS:
        in.a = g() % 256;
        in.b = g() % 256;
        break;
      default: break;
    }
    const uint32_t w = in.encode();
    EXPECT_EQ(w >> 26, static_cast<uint32_t>(in.op));
    EXPECT_EQ(Instr::decode(w, "t"), in);
  }
  // Field positions of docs/isa.md.
  EXPECT_EQ((Instr{Op::SETT, 3, 5}.encode()), (3u << 26) | (3u << 13) | 5u);
  EXPECT_EQ((Instr{Op::ETS, 2, 7}.encode()), (7u << 26) | (2u << 8) | 7u);
  EXPECT_EQ((Instr{Op::LOOP, 0xBEEF, 0}.encode()), (6u << 26) | 0xBEEFu);
  EXPECT_EQ((Instr{Op::WIN, 4, 8}.encode()), (8u << 26) | (4u << 13) | 8u);
  EXPECT_EQ((Instr{Op::LAYER, 3, 1}.encode()), (5u << 26) | 0x100u | 3u);
  EXPECT_THROW(Instr::decode(9u << 26, "t"), Error);                // unknown opcode
  EXPECT_THROW(Instr::decode((4u << 26) | 1u, "t"), Error);         // ENC with a payload
  EXPECT_THROW(Instr::decode((5u << 26) | 0x200u, "t"), Error);     // LAYER bit 9
  EXPECT_THROW(Instr::decode((6u << 26) | 0x10000u, "t"), Error);   // LOOP bit 16
  EXPECT_THROW(Instr::decode((7u << 26) | 0x10000u, "t"), Error);   // ETS bit 16
  EXPECT_THROW((Instr{Op::SETT, 8192, 0}.encode()), Error);
}

TEST(IsaFile, RandomProgramsRoundTripByteForByte) {
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const isa::Program p = isa::random_program(seed);
    const std::string bytes = isa::serialize_program(p);
    const isa::Program q = isa::parse_program(bytes, "mem", p.arch_hash);
    ASSERT_EQ(isa::serialize_program(q), bytes) << "seed " << seed;
    ASSERT_EQ(q.nets.size(), p.nets.size());
    for (size_t n = 0; n < p.nets.size(); ++n) {
      EXPECT_EQ(q.nets[n].code, p.nets[n].code) << "seed " << seed;
      EXPECT_EQ(q.nets[n].weights, p.nets[n].weights) << "seed " << seed;
      EXPECT_EQ(q.nets[n].biases, p.nets[n].biases) << "seed " << seed;
      EXPECT_EQ(q.nets[n].consts.tau, p.nets[n].consts.tau) << "seed " << seed;
    }
    EXPECT_EQ(q.meta, p.meta);
  }
}

// ---- the naive interpreter ------------------------------------------------------------------
struct Naive {
  std::vector<int64_t> raw;  // per sample × 4 (σ, r, g, b)
  std::vector<uint16_t> t_act;
  sim::Counters c;
  uint64_t negative_spikes = 0;  // −1 spikes of signed IF layers
};

Naive naive_run(const isa::Program& p, const sim::FixedBatch& b) {
  const isa::Network& n = p.nets[static_cast<size_t>(b.net)];
  const size_t P = static_cast<size_t>(b.n_samples()), NI = n.consts.n_inputs, L = n.layers.size();
  std::vector<std::vector<std::vector<int64_t>>> state(L, std::vector<std::vector<int64_t>>(P));
  std::vector<std::vector<std::vector<int>>> spk(L, std::vector<std::vector<int>>(P));
  std::vector<std::vector<std::vector<int64_t>>> cnt(L, std::vector<std::vector<int64_t>>(P));  // signed
  std::vector<std::vector<uint32_t>> enc(P, std::vector<uint32_t>(NI));
  std::vector<std::vector<int>> sin(P, std::vector<int>(NI));
  std::vector<int> active(P, 1);
  std::vector<uint16_t> t_act(P, 0);
  Naive out;
  out.c.spikes_per_layer.assign(L, 0);
  out.c.ac_per_layer.assign(L, 0);
  auto clear = [&] {
    for (size_t l = 0; l < L; ++l)
      for (size_t s = 0; s < P; ++s) {
        state[l][s].assign(n.layers[l].n_out, 0);
        spk[l][s].assign(n.layers[l].n_out, 0);
        cnt[l][s].assign(n.layers[l].n_out, 0);
      }
    for (size_t s = 0; s < P; ++s) {
      enc[s].assign(NI, 0);
      sin[s].assign(NI, 0);
      active[s] = 1;
      t_act[s] = 0;
    }
  };
  clear();
  const int64_t vlo = num::vmem_min(static_cast<int>(n.consts.vmem_bits));
  const int64_t vhi = num::vmem_max(static_cast<int>(n.consts.vmem_bits));
  uint32_t pc = 0, t = 1, t_end = 0;
  while (pc < n.code.size()) {
    const Instr in = n.code[pc++];
    if (in.op == Op::HALT) break;
    if (in.op == Op::CLR) {
      clear();
      t = 1;
      t_end = 0;
    } else if (in.op == Op::SETT) {
      t = in.a;
      t_end = in.b;
    } else if (in.op == Op::LOOP) {
      t = t + 1;
      if (t <= t_end) pc = in.a;
    } else if (in.op == Op::ENC) {
      for (size_t s = 0; s < P; ++s) {
        if (!active[s]) continue;
        for (size_t i = 0; i < NI; ++i) {
          const num::Rate q = b.in[s * NI + i];
          const int64_t mag = q < 0 ? -int64_t{q} : q;
          int sp = 0;
          if (n.consts.coding == isa::Coding::POISSON) {
            const uint32_t h = num::hash(n.consts.seed, b.sample_id[s], static_cast<uint32_t>(i), t);
            sp = (h >> 1) < mag ? (q < 0 ? -1 : 1) : 0;
            out.c.rng_calls++;
          } else {
            uint64_t e = enc[s][i] + static_cast<uint64_t>(mag);
            if (e >= (uint64_t{1} << 31)) {
              e -= uint64_t{1} << 31;
              sp = q < 0 ? -1 : 1;
            }
            enc[s][i] = static_cast<uint32_t>(e);
          }
          sin[s][i] = sp;
          out.c.input_spikes += sp != 0;
        }
        t_act[s] = static_cast<uint16_t>(t);
        out.c.sample_steps++;
      }
    } else if (in.op == Op::LAYER) {
      const isa::LayerDesc& d = n.layers[in.a];
      for (size_t s = 0; s < P; ++s) {
        if (!active[s]) continue;
        for (uint32_t o = 0; o < d.n_out; ++o) {
          int64_t psum = 0;
          for (const auto& seg : d.src)
            for (uint32_t j = 0; j < seg.n; ++j) {
              const int x = seg.kind == isa::SrcKind::INPUT ? sin[s][seg.begin + j] : spk[seg.layer][s][seg.begin + j];
              psum += x * int64_t{n.weights[d.w_off + (seg.row + j) * d.n_out + o]};
              if (x != 0) {
                out.c.ac++;
                out.c.ac_per_layer[in.a]++;
              }
            }
          int64_t z = state[in.a][s][o] + n.biases[d.b_off + o] + psum;
          const int64_t lo = d.kind == isa::LayerKind::IF ? vlo : num::kAccMin;
          const int64_t hi = d.kind == isa::LayerKind::IF ? vhi : num::kAccMax;
          if (z < lo || z > hi) out.c.saturations++;
          z = std::min(std::max(z, lo), hi);
          if (d.kind == isa::LayerKind::IF && z >= (int64_t{1} << d.thr_exp)) {
            spk[in.a][s][o] = 1;
            state[in.a][s][o] = z - (int64_t{1} << d.thr_exp);
            cnt[in.a][s][o]++;
            out.c.spikes++;
          } else if (d.sgn && z < 0 && cnt[in.a][s][o] > 0) {
            spk[in.a][s][o] = -1;
            state[in.a][s][o] = z + (int64_t{1} << d.thr_exp);
            cnt[in.a][s][o]--;
            out.c.spikes++;
            out.negative_spikes++;
          } else {
            spk[in.a][s][o] = 0;
            state[in.a][s][o] = z;
          }
        }
      }
    } else if (in.op == Op::ETS) {
      for (int r = 0; r < b.n_rays; ++r) {
        unsigned __int128 Lsum = 0;
        for (int k = 0; k < b.samples_per_ray; ++k) {
          const size_t s = static_cast<size_t>(r * b.samples_per_ray + k);
          if (!active[s]) continue;
          const int64_t sq = std::max<int64_t>(state[in.a][s][in.b], 0);
          const uint64_t Lsat = Lsum > num::kLogTMax ? num::kLogTMax : static_cast<uint64_t>(Lsum);
          if (sq == 0 || Lsat >= n.consts.tau) {
            active[s] = 0;
            out.c.ets_stopped++;
          } else {
            out.c.ets_continued++;
          }
          Lsum += static_cast<unsigned __int128>(sq) * b.delta[s];
        }
      }
    }
  }
  const isa::OutputRef o = isa::output_ref(p, static_cast<size_t>(b.net));
  for (size_t s = 0; s < P; ++s) {
    out.raw.push_back(state[o.sigma_layer][s][o.sigma_neuron]);
    for (uint32_t k = 0; k < 3; ++k) out.raw.push_back(state[o.rgb_layer][s][o.rgb_neuron + k]);
  }
  out.t_act = t_act;
  return out;
}

// Signed IF layers (issue 13, version 3): the same comparison on programs whose IF layers are
// signed with probability ½; it must see −1 spikes, or it proves little.
class GoldenProperty : public ::testing::TestWithParam<bool> {};

TEST_P(GoldenProperty, MatchesNaiveInterpreterOnRandomPrograms) {
  uint64_t total_sats = 0, total_stopped = 0, total_continued = 0, total_spikes = 0, total_negative = 0;
  isa::RandomProgramOptions o;
  o.signed_if = GetParam() ? 0.5 : 0.0;
  for (uint64_t seed = 0; seed < (GetParam() ? 80u : 150u); ++seed) {
    const isa::Program p = isa::random_program(seed, o);
    for (size_t net = 0; net < p.nets.size(); ++net) {
      const int rays = 1 + static_cast<int>(seed % 3), spr = 1 + static_cast<int>(seed % 5);
      const sim::FixedBatch b =
          sim::quantize_inputs(sim::random_batch(seed, p, static_cast<int>(net), rays, spr), p);
      sim::GoldenBackend g(p, seed % 2 ? 2 : 1);
      const sim::BackendResult r = g.run_fixed(b);
      const Naive nv = naive_run(p, b);
      ASSERT_EQ(r.raw, nv.raw) << "seed " << seed << " net " << net;
      ASSERT_EQ(r.t_actual, nv.t_act) << "seed " << seed << " net " << net;
      const auto& c = r.counters;
      EXPECT_EQ(c.spikes, nv.c.spikes) << "seed " << seed;
      EXPECT_EQ(c.input_spikes, nv.c.input_spikes) << "seed " << seed;
      EXPECT_EQ(c.ac, nv.c.ac) << "seed " << seed;
      EXPECT_EQ(c.ac_per_layer, nv.c.ac_per_layer) << "seed " << seed;
      EXPECT_EQ(c.saturations, nv.c.saturations) << "seed " << seed;
      EXPECT_EQ(c.rng_calls, nv.c.rng_calls) << "seed " << seed;
      EXPECT_EQ(c.sample_steps, nv.c.sample_steps) << "seed " << seed;
      EXPECT_EQ(c.ets_stopped, nv.c.ets_stopped) << "seed " << seed;
      EXPECT_EQ(c.ets_continued, nv.c.ets_continued) << "seed " << seed;
      EXPECT_EQ(c.weight_reads, c.ac) << "seed " << seed;
      EXPECT_EQ(c.vmem_reads, c.bias_add) << "seed " << seed;
      uint64_t steps = 0;
      for (auto t : r.t_actual) steps += t;
      EXPECT_EQ(c.sample_steps, steps);
      total_sats += c.saturations;
      total_stopped += c.ets_stopped;
      total_continued += c.ets_continued;
      total_spikes += c.spikes;
      total_negative += nv.negative_spikes;
    }
  }
  // The generator must exercise every path, or the comparison above proves little.
  EXPECT_GT(total_sats, 0u);
  EXPECT_GT(total_stopped, 0u);
  EXPECT_GT(total_continued, 0u);
  EXPECT_GT(total_spikes, 1000u);
  if (GetParam()) EXPECT_GT(total_negative, 100u);
  else EXPECT_EQ(total_negative, 0u);
}

INSTANTIATE_TEST_SUITE_P(Neurons, GoldenProperty, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "Signed" : "If"; });

TEST(GoldenThreads, ThreadCountDoesNotChangeResults) {
  isa::RandomProgramOptions o;
  o.max_T = 20;
  const isa::Program p = isa::random_program(77, o);
  const sim::FixedBatch b = sim::quantize_inputs(sim::random_batch(3, p, 0, 16, 8), p);
  sim::GoldenBackend g1(p, 1), g3(p, 3);
  const auto r1 = g1.run_fixed(b), r3 = g3.run_fixed(b);
  EXPECT_EQ(r1.raw, r3.raw);
  EXPECT_EQ(r1.t_actual, r3.t_actual);
  EXPECT_EQ(r1.counters.ac, r3.counters.ac);
  EXPECT_EQ(r1.counters.spikes_per_layer, r3.counters.spikes_per_layer);
  EXPECT_EQ(r1.counters.saturations, r3.counters.saturations);
}

}  // namespace
}  // namespace spikenerf
