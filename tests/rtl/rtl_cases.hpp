#pragma once
// Shared by the rtl tests and tests/regress: one random case (program, inputs, arch config)
// run through golden, rtl and systemc, compared field by field.
#include "arch/src/spec.hpp"
#include "compiler/isa/program.hpp"
#include "rtl/tb/rtl_backend.hpp"
#include "sim/backend.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::test {

// Signed IF layers (docs/isa.md, "Signed IF layers"): systemc runs them (since the merge of
// both), so every signed case, random and by hand, also compares rtl's cycles, stalls and busy
// counts with systemc's. False would compare a signed program with golden only
// (CaseResult::systemc_skipped), for bisecting a systemc change.
inline constexpr bool kSystemcRunsSigned = true;

// A random SNN architecture within the verilated model's maxima (rtl_limits()): cores, lanes,
// encoder lanes, weight SRAM width (so wf = 1..4), vmem ports, FIFO depth, router.
arch::ArchSpec random_arch(uint64_t seed);

struct CaseResult {
  uint64_t seed = 0;
  std::string arch;              // one-line summary of the config
  size_t samples = 0;
  uint64_t rtl_cycles = 0, systemc_cycles = 0;
  rtl::RtlModel rtl_model = rtl::RtlModel::WINDOWED;  // the verilated model the case ran on
  std::string windowed;          // run_windowed_case: "W=.. B=.. orders=.."
  bool time_batched = false;     // the schedule has a time_batched layer
  uint32_t parallel_steps = 1, update_units = 1;  // the arch's P and Pu (time_batched dataflow when > 1)
  uint32_t steps = 0;          // windowed: the longest window the program runs (W cut to an ETS phase)
  uint32_t batch_samples = 0;  // windowed: the most samples a batch can hold, min(B, packet, samples)
  bool has_signed = false;      // the program has signed IF layers
  uint64_t neg_spikes = 0;      // golden's -1 spikes (signed layers: (spikes - sum of counts) / 2)
  bool systemc_skipped = false; // a signed program with kSystemcRunsSigned = false
  std::vector<std::string> mismatches;  // empty: bit-identical to golden, cycles as systemc
};

// Runs `fb` on golden, rtl (and systemc) for `prog` on `a`; appends every difference to
// res.mismatches and sets res.rtl_cycles / systemc_cycles. A batch that is one hardware packet
// also compares every signed IF layer's v and count with golden's state (the -1 counts). A time_batched program's reuse
// counts are per hardware packet (docs/architecture.md, "Dataflows"): against golden only when
// the batch is one packet, against systemc always.
void compare_backends(const isa::Program& prog, const arch::ArchSpec& a, const sim::FixedBatch& fb, bool with_systemc,
                      CaseResult& res);

// Deterministic in `seed`. with_systemc = false compares against golden only. signed_if > 0
// draws signed IF layers with that probability (isa::RandomProgramOptions::signed_if; 0 keeps
// the programs of before, seed for seed).
CaseResult run_case(uint64_t seed, bool with_systemc = true, double signed_if = 0);
// The same case with the program rescheduled for a random window, batch and per-layer loop
// orders (isa::random_schedule, as SystemcProperty.TimeBatchedBitIdenticalToGoldenBothModes
// draws them); event_only keeps every layer in the event order. res.windowed tells how.
CaseResult run_windowed_case(uint64_t seed, bool event_only = false, double signed_if = 0);

// The fields of two Counters that both must have (all but cycles/stalls/busy); "" if equal.
// per_packet = false leaves out the counts that depend on the packet split of a time_batched
// run (weight_reads, vmem_reads/writes, reuse).
std::string diff_functional_counters(const sim::Counters& golden, const sim::Counters& other, bool per_packet = true);
// cycles, stalls by cause and busy by unit; "" if equal.
std::string diff_timing_counters(const sim::Counters& systemc, const sim::Counters& rtl);

}  // namespace spikenerf::test
