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
  t.par = a.dataflow == arch::Dataflow::TIME_BATCHED ? a.time_batch.parallel_steps : 1;
  t.upd = a.dataflow == arch::Dataflow::TIME_BATCHED ? a.time_batch.update_units : 1;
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

CoreStep fifo_steps(const std::vector<Push>& pushes, uint64_t D, uint64_t H) {
  CoreStep r;
  uint64_t occ = 0;
  uint64_t last_pop = 0;  // cycle of the FIFO's last pop: the push cycle plus what it left
  for (const Push& x : pushes) {
    const uint64_t fk = x.fired;
    occ = occ > x.cycles ? occ - x.cycles : 0;          // drained during the work
    const uint64_t s = occ + fk > D ? occ + fk - D : 0;  // fifo_full stall before the write
    occ = occ - s + fk;
    r.T += x.cycles + s;  // the push is cycle T
    r.fifo_full += s;
    r.fired += fk;
    if (fk > 0) last_pop = r.T + occ;
  }
  // A spike popped in cycle X leaves the router's last link in cycle X + H; the step ends when
  // the core's last spike has (or with its last push, if that is later).
  if (r.fired > 0) r.spike_drain = std::max(r.T, last_pop + H) - r.T;
  r.T += r.spike_drain;
  return r;
}

CoreStep core_step(uint64_t n_spk, const std::vector<uint32_t>& f, const Timing& tm, uint64_t H) {
  std::vector<Push> pushes;
  pushes.reserve(f.size());
  for (uint32_t fk : f) pushes.push_back({chunk_cycles(n_spk, tm), fk});
  CoreStep r = fifo_steps(pushes, tm.fifo_depth, H);
  const uint64_t chunks = f.size();
  r.weight_fetch = chunks * n_spk * (tm.wf - 1);
  r.bank_conflict = chunks * (tm.vm - 1);
  return r;
}

void tb_chunk_pushes(uint64_t S, uint64_t U, uint64_t adds, const std::vector<uint32_t>& fired, const Timing& tm,
                     std::vector<Push>& out) {
  const uint64_t rows = U * tm.wf + adds - U;  // U ≤ adds: a row with a spike has an add
  for (size_t u = 0; u < fired.size(); ++u) out.push_back({u == 0 ? 1 + S + rows + 1 : 1, fired[u]});
  out.push_back({S, 0});
}

}  // namespace spikenerf::sim::sc
