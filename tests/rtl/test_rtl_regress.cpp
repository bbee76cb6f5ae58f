// The random regression: random programs, inputs, seeds and arch configs through golden, rtl
// and systemc. rtl outputs and action counters are bit-identical to golden; cycles, stalls
// and busy cycles equal systemc's. tests/regress runs any number of seeds with the same code
// (RTL_REGRESS_FIRST / RTL_REGRESS_COUNT select them).
#include "tests/rtl/rtl_cases.hpp"

#include "compiler/passes/convert.hpp"
#include "compiler/passes/pipeline.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "tests/sim_reference/helpers.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace spikenerf::test {
namespace {

uint64_t env_u64(const char* name, uint64_t dflt) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoull(v, nullptr, 10) : dflt;
}

TEST(RtlRegress, RandomProgramsMatchGoldenAndSystemc) {
  const uint64_t first = env_u64("RTL_REGRESS_FIRST", 1);
  const uint64_t count = env_u64("RTL_REGRESS_COUNT", 60);
  const bool verbose = env_u64("RTL_REGRESS_VERBOSE", 0) != 0;
  uint64_t failed = 0, samples = 0, on_event = 0;
  for (uint64_t seed = first; seed < first + count; ++seed) {
    const CaseResult r = run_case(seed);
    samples += r.samples;
    on_event += r.rtl_model == rtl::RtlModel::EVENT;
    if (verbose)
      std::printf("seed %llu: %zu samples, %s, rtl %llu cycles, systemc %llu cycles, %s\n",
                  static_cast<unsigned long long>(seed), r.samples, r.arch.c_str(),
                  static_cast<unsigned long long>(r.rtl_cycles), static_cast<unsigned long long>(r.systemc_cycles),
                  r.mismatches.empty() ? "ok" : "MISMATCH");
    if (!r.mismatches.empty()) {
      ++failed;
      std::string all;
      for (const auto& m : r.mismatches) all += "\n  " + m;
      ADD_FAILURE() << "seed " << seed << " (" << r.arch << ", " << r.samples << " samples):" << all
                    << "\n  rerun: tests/regress --seed " << seed;
    }
  }
  // tests/regress parses "N cases, S samples, M mismatching".
  std::printf("rtl regression: seeds %llu..%llu, %llu cases, %llu samples, %llu mismatching, %llu on the event model\n",
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(first + count - 1),
              static_cast<unsigned long long>(count), static_cast<unsigned long long>(samples),
              static_cast<unsigned long long>(failed), static_cast<unsigned long long>(on_event));
  EXPECT_EQ(failed, 0u);
  EXPECT_EQ(on_event, count);  // programs without WIN: the event model (rtl_model_for)
}

// Signed IF layers (docs/isa.md, "Signed IF layers"; docs/verification.md): the regression's
// random programs with signed_if = 0.5, so about half the IF layers are signed (the seeds of
// RandomProgramsMatchGoldenAndSystemc draw other programs here). rtl = golden in outputs, t_act,
// every functional counter and every signed neuron's v and count; rtl = systemc in cycles,
// stalls and busy once kSystemcRunsSigned (rtl_cases.hpp) is on. The cases must take spikes
// back: a -1 spike in at least a quarter of them.
TEST(RtlRegress, SignedProgramsMatchGolden) {
  const uint64_t first = env_u64("RTL_REGRESS_FIRST", 1);
  const uint64_t count = env_u64("RTL_REGRESS_COUNT", 40);
  uint64_t failed = 0, samples = 0, on_event = 0, with_signed = 0, with_neg = 0, neg = 0, skipped = 0;
  for (uint64_t seed = first; seed < first + count; ++seed) {
    const CaseResult r = run_case(seed, true, 0.5);
    samples += r.samples;
    on_event += r.rtl_model == rtl::RtlModel::EVENT;
    with_signed += r.has_signed;
    with_neg += r.neg_spikes > 0;
    neg += r.neg_spikes;
    skipped += r.systemc_skipped;
    if (!r.mismatches.empty()) {
      ++failed;
      std::string all;
      for (const auto& m : r.mismatches) all += "\n  " + m;
      ADD_FAILURE() << "signed seed " << seed << " (" << r.arch << ", " << r.samples << " samples):" << all;
    }
  }
  std::printf("signed rtl regression: seeds %llu..%llu, %llu cases (%llu with signed layers, %llu with -1 spikes, "
              "%llu -1 spikes in all), %llu samples, %llu mismatching, %llu on the event model, %llu without systemc "
              "(kSystemcRunsSigned = %d)\n",
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(first + count - 1),
              static_cast<unsigned long long>(count), static_cast<unsigned long long>(with_signed),
              static_cast<unsigned long long>(with_neg), static_cast<unsigned long long>(neg),
              static_cast<unsigned long long>(samples), static_cast<unsigned long long>(failed),
              static_cast<unsigned long long>(on_event), static_cast<unsigned long long>(skipped),
              kSystemcRunsSigned ? 1 : 0);
  EXPECT_EQ(failed, 0u);
  EXPECT_EQ(on_event, count);
  EXPECT_GE(with_signed, count / 2);
  EXPECT_GE(with_neg, count / 4);
}

// Issue 14 (docs/architecture.md, "time_batched in RTL"): the regression's random programs
// rescheduled with random windows W, batches B and per-layer loop orders (the schedules of
// SystemcProperty.TimeBatchedBitIdenticalToGoldenBothModes). rtl = golden in outputs and
// counters (the per-packet reuse counts when the batch is one packet), rtl = systemc in every
// counter, cycles, stalls and busy cycles. `event_only`: every layer in the event order;
// otherwise two thirds of the cases also draw parallel steps P and update units Pu
// (docs/architecture.md, "Parallel steps"; run_scheduled).
// RTL_REGRESS_WINDOWED=N runs N cases instead (tests/regress's seeds are event programs).
// signed_if > 0: the programs draw signed IF layers (SignedWindowedProgramsMatchGolden).
void windowed_regression(bool event_only, uint64_t want, double signed_if = 0) {
  want = env_u64(signed_if > 0 ? "RTL_REGRESS_WINDOWED_SIGNED" : "RTL_REGRESS_WINDOWED", want);
  uint64_t cases = 0, failed = 0, tb = 0, on_windowed = 0, parallel = 0, units = 0, seed = 1;
  uint64_t long_windows = 0, wide_batches = 0;  // > 8 steps (4 slot bits), > 4 samples (3 batch-index bits)
  uint64_t with_neg = 0, tb_neg = 0;  // cases with -1 spikes (of them time_batched)
  for (; cases < want; ++seed) {
    const CaseResult r = run_windowed_case(seed, event_only, signed_if);
    if (r.samples == 0) continue;  // skipped
    ++cases;
    with_neg += r.neg_spikes > 0;
    tb_neg += r.neg_spikes > 0 && r.time_batched;
    tb += r.time_batched;
    on_windowed += r.rtl_model == rtl::RtlModel::WINDOWED;
    parallel += r.parallel_steps > 1;
    units += r.update_units > 1;
    long_windows += r.steps > 8;
    wide_batches += r.time_batched && r.batch_samples > 4;
    if (!r.mismatches.empty()) {
      ++failed;
      std::string all;
      for (const auto& m : r.mismatches) all += "\n  " + m;
      ADD_FAILURE() << "seed " << seed << " (" << r.windowed << ", " << r.arch << ", " << r.samples
                    << " samples):" << all;
    }
  }
  std::printf("%swindowed rtl regression: %llu cases (seeds 1..%llu, %llu on the windowed model), %llu with "
              "time_batched layers, %llu with parallel steps (%llu with update units), %llu with windows of "
              "more than 8 steps, %llu time_batched with batches of more than 4 samples, %llu mismatching\n",
              signed_if > 0 ? "signed " : "", static_cast<unsigned long long>(cases), static_cast<unsigned long long>(seed - 1),
              static_cast<unsigned long long>(on_windowed), static_cast<unsigned long long>(tb),
              static_cast<unsigned long long>(parallel), static_cast<unsigned long long>(units),
              static_cast<unsigned long long>(long_windows), static_cast<unsigned long long>(wide_batches),
              static_cast<unsigned long long>(failed));
  if (signed_if > 0)
    std::printf("  %llu cases with -1 spikes, %llu of them time_batched (systemc compared: kSystemcRunsSigned = %d)\n",
                static_cast<unsigned long long>(with_neg), static_cast<unsigned long long>(tb_neg),
                kSystemcRunsSigned ? 1 : 0);
  EXPECT_EQ(failed, 0u);
  EXPECT_EQ(on_windowed, cases);  // every program with WIN: the windowed model
  if (signed_if > 0) {
    EXPECT_GE(with_neg, want / 4);  // -1 spikes through the windowed spike buffer
    if (!event_only) {
      EXPECT_GE(tb_neg, want / 8);  // and through the time_batched adds
    }
    return;  // the schedule counts below are those of the unsigned draws
  }
  EXPECT_GE(long_windows, want / 10);  // the spike id's slot field in full (WMax = 16)
  if (!event_only) {
    EXPECT_GE(tb, want / 2);
    EXPECT_GE(parallel, want / 3);  // P > 1 (docs/architecture.md, "Parallel steps")
    EXPECT_GE(units, want / 8);     // Pu > 1
    EXPECT_GE(wide_batches, want / 10);  // the batch-index field in full (SMax = 8)
  }
}

TEST(RtlRegress, EventOrderWindowsMatchGoldenAndSystemc) { windowed_regression(true, 50); }

TEST(RtlRegress, TimeBatchedProgramsMatchGoldenAndSystemc) { windowed_regression(false, 60); }

// The windowed model with signed IF layers: the time_batched schedules (and P, Pu) of
// TimeBatchedProgramsMatchGoldenAndSystemc on programs drawn with signed_if = 0.5; -1 spikes
// travel as {slot, batch index, neuron} ids with their sign and the psum file subtracts their
// rows. rtl = golden (systemc too once kSystemcRunsSigned is on, rtl_cases.hpp).
TEST(RtlRegress, SignedWindowedProgramsMatchGolden) { windowed_regression(false, 30, 0.5); }


// Issue 13, --input-layer direct: a small NeRF converted with the host-side first layer, compiled
// for random arch configs, run on NeRF-like inputs: golden, systemc and rtl agree bit for bit
// (outputs, t_act, action counters; rtl cycles = systemc's), and the direct layer's inputs spike.
TEST(RtlRegress, DirectInputProgramsMatchGoldenAndSystemc) {
  nerf::Model model;
  model.pe = testing::small_pe();
  model.coarse = testing::small_nerf(false, 4, 8);
  const Eigen::MatrixXd x = testing::inputs(24, 3);
  passes::ConvertSpec spec;
  spec.T = 8;
  spec.t_temp = 5;
  spec.coding = "deterministic";
  spec.direct_input = true;
  for (const bool poisson : {false, true}) {
    spec.coding = poisson ? "poisson" : "deterministic";
    const ir::SnnModel snn = passes::convert(model, {x}, spec);
    for (uint64_t seed : {3u, 8u}) {
      arch::ArchSpec a = random_arch(seed);
      const isa::Program prog = passes::compile_snn(snn, a);
      const isa::DirectLayer d = isa::direct_layer(prog, 0);
      ASSERT_EQ(d.n_out, 8u);
      const uint32_t raw = isa::raw_inputs(prog, 0);
      ASSERT_EQ(raw, static_cast<uint32_t>(x.cols()));
      sim::SampleBatch b;
      b.n_rays = 4;
      b.samples_per_ray = 6;
      b.n_inputs = static_cast<int>(raw);
      for (Eigen::Index s = 0; s < x.rows(); ++s)
        for (Eigen::Index i = 0; i < x.cols(); ++i) b.inputs.push_back(static_cast<float>(x(s, i)));
      for (int s = 0; s < 24; ++s) {
        b.delta.push_back(0.05f);
        b.sample_id.push_back(100u + static_cast<uint32_t>(s));
      }
      const sim::FixedBatch fb = sim::quantize_inputs(b, prog);
      uint64_t direct_rate_sum = 0;
      for (int s = 0; s < fb.n_samples(); ++s)
        for (uint32_t o = 0; o < d.n_out; ++o) direct_rate_sum += static_cast<uint64_t>(fb.in[s * fb.n_inputs + raw + o]);
      EXPECT_GT(direct_rate_sum, 0u) << "the direct layer never drives the encoder";
      CaseResult r;
      compare_backends(prog, a, fb, true, r);
      std::string all;
      for (const auto& m : r.mismatches) all += "\n  " + m;
      EXPECT_TRUE(r.mismatches.empty()) << spec.coding << " coding, arch seed " << seed << ":" << all;
      EXPECT_GT(r.rtl_cycles, 0u);
    }
  }
}

}  // namespace
}  // namespace spikenerf::test
