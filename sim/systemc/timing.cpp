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
  t.w_row_bits = a.lanes_per_core * a.weight_bits;
  t.w_beat_bits = a.weight_sram.width_bits * a.weight_sram.banks;
  t.vmem_ports = a.vmem_sram.ports;
  t.hop_cycles = a.router.hop_cycles;
  t.hops.assign(a.cores, 1);
  for (uint32_t c = 0; c < a.cores; ++c) t.hops[c] = arch::broadcast_hops_from(a.router.topology, a.cores, c);
  t.wf = static_cast<uint32_t>(ceil_div(t.w_row_bits, t.w_beat_bits));
  t.vm = t.vmem_ports >= 2 ? 1 : 2;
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

CoreStep core_step(uint64_t n_spk, const std::vector<uint32_t>& f, const Timing& tm, uint64_t H) {
  CoreStep r;
  const uint64_t A = chunk_cycles(n_spk, tm);
  const uint64_t D = tm.fifo_depth;
  uint64_t occ = 0;
  uint64_t last_pop = 0;  // cycle of the FIFO's last pop: the push cycle plus what it left
  for (uint32_t fk : f) {
    occ = occ > A ? occ - A : 0;                  // drained during the chunk
    const uint64_t s = occ + fk > D ? occ + fk - D : 0;  // fifo_full stall before the write
    occ = occ - s + fk;
    r.T += A + s;  // the chunk's write-back (its push) is cycle T
    r.fifo_full += s;
    r.fired += fk;
    if (fk > 0) last_pop = r.T + occ;
  }
  const uint64_t chunks = f.size();
  r.weight_fetch = chunks * n_spk * (tm.wf - 1);
  r.bank_conflict = chunks * (tm.vm - 1);
  // A spike popped in cycle X leaves the router's last link in cycle X + H; the step ends when
  // the core's last spike has (or with its last chunk, if that is later).
  if (r.fired > 0) r.spike_drain = std::max(r.T, last_pop + H) - r.T;
  r.T += r.spike_drain;
  return r;
}

}  // namespace spikenerf::sim::sc
