// The random regression: random programs, inputs, seeds and arch configs through golden, rtl
// and systemc. rtl outputs and action counters are bit-identical to golden; cycles, stalls
// and busy cycles equal systemc's. tests/regress runs any number of seeds with the same code
// (RTL_REGRESS_FIRST / RTL_REGRESS_COUNT select them).
#include "tests/rtl/rtl_cases.hpp"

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
  uint64_t failed = 0, samples = 0;
  for (uint64_t seed = first; seed < first + count; ++seed) {
    const CaseResult r = run_case(seed);
    samples += r.samples;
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
  std::printf("rtl regression: seeds %llu..%llu, %llu cases, %llu samples, %llu mismatching\n",
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(first + count - 1),
              static_cast<unsigned long long>(count), static_cast<unsigned long long>(samples),
              static_cast<unsigned long long>(failed));
  EXPECT_EQ(failed, 0u);
}

}  // namespace
}  // namespace spikenerf::test
