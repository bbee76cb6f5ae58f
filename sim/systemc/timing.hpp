#pragma once
// The closed form of the SNPU's structure (docs/architecture.md, "Cycle model"): what the
// banked weight macro, the vmem ports, the spike FIFO and the router's link registers cost,
// written once as pure functions. Idle-skipping mode sleeps for these; the cycle-stepped mode
// moves the same words and spike ids cycle by cycle (neuron_core, spike_router) and checks
// that both agree.
#include "arch/src/spec.hpp"

#include <cstdint>
#include <vector>

namespace spikenerf::sim::sc {

constexpr uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

// Per-run structure of the architecture, and its closed form.
struct Timing {
  uint32_t cores = 1, lanes = 1, fifo_depth = 1, enc_lanes = 1, ets_lanes = 1;
  // Structure: a chunk's weight row is lanes · weight_bits bits; one beat of the weight macro
  // reads one width_bits word from each bank (synchronous, the data is there the next cycle).
  uint32_t w_row_bits = 16, w_beat_bits = 16;
  uint32_t vmem_ports = 2;  // 1: the neuron update reads then writes its row; 2: both at once
  uint32_t hop_cycles = 1;  // link registers per router hop
  uint32_t par = 1;         // time_batch.parallel_steps: adders per lane, one per slot of a group
  uint32_t upd = 1;         // time_batch.update_units: neuron-update units per lane, one per sample
  std::vector<uint32_t> hops = {1};  // per core: hops of its broadcast path
  // Closed form of that structure.
  uint32_t wf = 1;  // beats per weight row: ceil(w_row_bits / w_beat_bits)
  uint32_t vm = 1;  // cycles of the vmem read-modify-write: 2 with one port, else 1
  uint32_t links = 1;  // links a broadcast spike traverses
  uint64_t hop(uint32_t c) const { return uint64_t{hop_cycles} * hops[c]; }  // H_c
};
Timing make_timing(const arch::ArchSpec& a);

// Neurons [lo, lo+m) of a layer of width n_out owned by core c (docs/architecture.md, Mapping).
struct CoreSlice {
  uint32_t lo = 0, m = 0, chunks = 0;
};
CoreSlice core_slice(uint32_t n_out, uint32_t c, const Timing& tm);

// Cycles of one chunk: the bias read with the first weight beat, n_spk rows of wf beats (each
// spike's add lands in the cycle after its last beat, under the next spike's first beat), the
// vmem read-modify-write.
inline uint64_t chunk_cycles(uint64_t n_spk, const Timing& tm) { return 1 + n_spk * tm.wf + tm.vm; }

// One core's layer step for one sample: the spike FIFO recurrence of docs/architecture.md.
struct CoreStep {
  uint64_t T = 0;             // T_c
  uint64_t weight_fetch = 0;  // stall cycles by cause
  uint64_t bank_conflict = 0;
  uint64_t fifo_full = 0;
  uint64_t spike_drain = 0;   // cycles after the last chunk until the last spike left the router
  uint64_t fired = 0;         // F_c
};
// `fired_per_chunk[k]` = f_k; its size is chunks_c. H = H_c, the core's router path in cycles.
CoreStep core_step(uint64_t n_spk, const std::vector<uint32_t>& fired_per_chunk, const Timing& tm, uint64_t H);

// The spike FIFO recurrence over a sequence of pushes: `cycles` of work end with the push of
// `fired` spikes (a chunk's write-back in the event order; one neuron update of a
// time_batched window), then the drain through the router (docs/architecture.md).
struct Push {
  uint64_t cycles = 0;
  uint32_t fired = 0;
};
CoreStep fifo_steps(const std::vector<Push>& pushes, uint64_t depth, uint64_t H);

// One chunk of a time_batched batch step (docs/architecture.md, "Dataflows", "Parallel
// steps"): the bias read and psum clear (1), the S membrane loads into the lane registers (one
// vmem row per cycle), each of the U rows with a spike in the batch's window wf beats plus one
// cycle per further add cycle on it (`adds` in all: one per (step, sample) that spiked on the
// row, or with P parallel steps one per (sample, slot group)), then the neuron updates (step
// by step, Pu samples of a step per cycle: n · ceil(S / Pu) cycles, each pushing its spikes)
// and the S membrane write-backs. `fired[u]` = spikes of update cycle u (step-major); appended
// to `out`.
void tb_chunk_pushes(uint64_t S, uint64_t U, uint64_t adds, const std::vector<uint32_t>& fired, const Timing& tm,
                     std::vector<Push>& out);

inline uint64_t enc_cycles(uint64_t n_inputs, const Timing& tm) { return ceil_div(n_inputs, tm.enc_lanes); }
inline uint64_t ets_cycles(uint64_t rays, uint64_t spr, const Timing& tm) { return ceil_div(rays, tm.ets_lanes) * spr; }

}  // namespace spikenerf::sim::sc
