#pragma once
// The cycle-model formulas of docs/architecture.md ("Cycle model v1" and "v1.1"), written once
// as pure functions. The SystemC modules use them in idle-skipping mode; the cycle-stepped mode
// reproduces them cycle by cycle and the tests check that both agree.
#include "arch/src/spec.hpp"

#include <cstdint>
#include <vector>

namespace spikenerf::sim::sc {

constexpr uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

// Per-run constants derived from the architecture.
struct Timing {
  uint32_t cores = 1, lanes = 1, fifo_depth = 1, enc_lanes = 1, ets_lanes = 1;
  uint32_t wf = 1;   // cycles per weight-row chunk fetch
  uint32_t vm = 1;   // cycles per vmem read-modify-write
  uint32_t hop = 1;  // H: router latency of the last spike
  uint32_t links = 1;  // links a broadcast spike traverses
};
Timing make_timing(const arch::ArchSpec& a);

// Neurons [lo, lo+m) of a layer of width n_out owned by core c (docs/architecture.md, Mapping).
struct CoreSlice {
  uint32_t lo = 0, m = 0, chunks = 0;
};
CoreSlice core_slice(uint32_t n_out, uint32_t c, const Timing& tm);

// Cycles of one chunk: 1 bias read + n_spk weight fetches of wf cycles + the vmem RMW.
inline uint64_t chunk_cycles(uint64_t n_spk, const Timing& tm) { return 1 + n_spk * tm.wf + tm.vm; }

// One core's layer step for one sample: the spike FIFO recurrence of docs/architecture.md.
struct CoreStep {
  uint64_t T = 0;             // T_c
  uint64_t weight_fetch = 0;  // stall cycles by cause
  uint64_t bank_conflict = 0;
  uint64_t fifo_full = 0;
  uint64_t spike_drain = 0;   // occ_final + H (when the core fired)
  uint64_t fired = 0;         // F_c
};
// `fired_per_chunk[k]` = f_k; its size is chunks_c.
CoreStep core_step(uint64_t n_spk, const std::vector<uint32_t>& fired_per_chunk, const Timing& tm);

inline uint64_t enc_cycles(uint64_t n_inputs, const Timing& tm) { return ceil_div(n_inputs, tm.enc_lanes); }
inline uint64_t ets_cycles(uint64_t rays, uint64_t spr, const Timing& tm) { return ceil_div(rays, tm.ets_lanes) * spr; }

}  // namespace spikenerf::sim::sc
