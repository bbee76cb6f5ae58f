#include "sim/systemc/timing.hpp"

#include <algorithm>

namespace spikenerf::sim::sc {

Timing make_timing(const arch::ArchSpec& a) {
  Timing t;
  t.cores = a.cores;
  t.lanes = a.lanes_per_core;
  t.fifo_depth = a.spike_fifo.depth;
  t.enc_lanes = a.encoder.lanes;
  t.ets_lanes = a.ets.lanes;
  t.wf = static_cast<uint32_t>(
      ceil_div(uint64_t{a.lanes_per_core} * a.weight_bits, uint64_t{a.weight_sram.width_bits} * a.weight_sram.banks));
  t.vm = a.vmem_sram.ports >= 2 ? 1 : 2;
  t.hop = a.router.hop_cycles * arch::broadcast_hops(a.router.topology, a.cores);
  t.links = arch::broadcast_links(a.router.topology, a.cores);
  return t;
}

CoreSlice core_slice(uint32_t n_out, uint32_t c, const Timing& tm) {
  const uint64_t nc = ceil_div(n_out, tm.cores);
  CoreSlice s;
  const uint64_t lo = uint64_t{c} * nc;
  s.lo = static_cast<uint32_t>(std::min<uint64_t>(lo, n_out));
  s.m = lo >= n_out ? 0 : static_cast<uint32_t>(std::min<uint64_t>(nc, n_out - lo));
  s.chunks = static_cast<uint32_t>(ceil_div(s.m, tm.lanes));
  return s;
}

CoreStep core_step(uint64_t n_spk, const std::vector<uint32_t>& f, const Timing& tm) {
  CoreStep r;
  const uint64_t A = chunk_cycles(n_spk, tm);
  const uint64_t D = tm.fifo_depth;
  uint64_t occ = 0;
  for (uint32_t fk : f) {
    occ = occ > A ? occ - A : 0;                  // drained during the chunk
    const uint64_t s = occ + fk > D ? occ + fk - D : 0;  // fifo_full stall before the write
    occ = occ - s + fk;
    r.T += A + s;
    r.fifo_full += s;
    r.fired += fk;
  }
  const uint64_t chunks = f.size();
  r.weight_fetch = chunks * n_spk * (tm.wf - 1);
  r.bank_conflict = chunks * (tm.vm - 1);
  if (r.fired > 0) r.spike_drain = occ + tm.hop;
  r.T += r.spike_drain;
  return r;
}

}  // namespace spikenerf::sim::sc
