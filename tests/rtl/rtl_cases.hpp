#pragma once
// Shared by the rtl tests and tests/regress: one random case (program, inputs, arch config)
// run through golden, rtl and systemc, compared field by field.
#include "arch/src/spec.hpp"
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::test {

// A random SNN architecture within the verilated model's maxima (rtl_limits()): cores, lanes,
// encoder lanes, weight SRAM width (so wf = 1..4), vmem ports, FIFO depth, router.
arch::ArchSpec random_arch(uint64_t seed);

struct CaseResult {
  uint64_t seed = 0;
  std::string arch;              // one-line summary of the config
  size_t samples = 0;
  uint64_t rtl_cycles = 0, systemc_cycles = 0;
  std::vector<std::string> mismatches;  // empty: bit-identical to golden, cycles as systemc
};

// Runs `fb` on golden, rtl (and systemc) for `prog` on `a`; appends every difference to
// res.mismatches and sets res.rtl_cycles / systemc_cycles.
void compare_backends(const isa::Program& prog, const arch::ArchSpec& a, const sim::FixedBatch& fb, bool with_systemc,
                      CaseResult& res);

// Deterministic in `seed`. with_systemc = false compares against golden only.
CaseResult run_case(uint64_t seed, bool with_systemc = true);

// The fields of two Counters that both must have (all but cycles/stalls/busy); "" if equal.
std::string diff_functional_counters(const sim::Counters& golden, const sim::Counters& other);
// cycles, stalls by cause and busy by unit; "" if equal.
std::string diff_timing_counters(const sim::Counters& systemc, const sim::Counters& rtl);

}  // namespace spikenerf::test
