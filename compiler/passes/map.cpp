#include "compiler/passes/map.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>

namespace spikenerf::passes {

namespace {
void time_batch(ir::LoweredModel& m, ir::QNetwork& n, const arch::ArchSpec& a);
}

// docs/architecture.md, "Dataflows": every layer runs time_batched (the one policy so far; the
// ISA carries the order per layer). A window of W steps × B samples needs W·B psum registers
// per lane, and the spike buffer keeps W steps of every sample's spike vectors of the packet
// (signed inputs 2 bits, IF outputs 1 bit, signed IF outputs 2), because layer l finishes its
// window before l+1.
namespace {
void time_batch(ir::LoweredModel& m, ir::QNetwork& n, const arch::ArchSpec& a) {
  const arch::TimeBatchSpec& tb = a.time_batch;
  const uint64_t W = tb.time_window, B = tb.sample_batch;
  if (W * B > tb.psum_entries)
    fail("map: architecture '{}': time_batch.psum_entries is {}, a window of time_window {} x sample_batch {} needs {} "
         "psum registers per lane",
         a.name, tb.psum_entries, W, B, W * B);
  uint64_t bits = 2 * uint64_t{n.n_inputs};
  for (const auto& q : n.layers)
    if (q.kind == isa::LayerKind::IF) bits += (q.sgn ? 2u : 1u) * q.n_out;
  const uint64_t need = W * ((uint64_t{a.packet.samples} * bits + 7) / 8);
  if (need > tb.spike_buffer_bytes)
    fail("map: {} network needs {} B of spike buffer (time_window {} x packet.samples {} x {} bits), "
         "time_batch.spike_buffer of architecture '{}' has {} B",
         n.name, need, W, a.packet.samples, bits, a.name, tb.spike_buffer_bytes);
  for (auto& q : n.layers) q.order = isa::LoopOrder::TIME_BATCHED;
  m.time_window = tb.time_window;
  m.sample_batch = tb.sample_batch;
  m.spike_buffer_bytes = std::max(m.spike_buffer_bytes, need);
}
}  // namespace

void map_to_arch(ir::LoweredModel& m, const arch::ArchSpec& a) {
  if (a.kind != arch::Kind::SNN) fail("map: architecture '{}' is kind {} (expected snn)", a.name, arch::to_string(a.kind));
  if (a.cores < 1) fail("map: architecture '{}' has no cores", a.name);
  if (m.weight_bits > a.weight_bits)
    fail("map: weight_bits {} exceeds the {} bits of architecture '{}'", m.weight_bits, a.weight_bits, a.name);
  if (m.vmem_bits > a.vmem_bits)
    fail("map: vmem_bits {} exceeds the {} bits of architecture '{}'", m.vmem_bits, a.vmem_bits, a.name);
  const uint64_t C = a.cores;
  m.arch_name = a.name;
  m.arch_hash = arch::arch_hash(a);
  m.cores = a.cores;
  m.max_packet_samples = UINT64_MAX;
  m.time_window = 0, m.sample_batch = 1, m.spike_buffer_bytes = 0;
  for (auto& n : m.nets) {
    std::vector<uint64_t> wcore(C, 0), vcore(C, 0);
    for (size_t l = 0; l < n.layers.size(); ++l) {
      ir::QLayer& q = n.layers[l];
      q.cores.clear();
      const uint64_t nc = (q.n_out + C - 1) / C;
      for (uint64_t c = 0; c < C; ++c) {
        const uint64_t lo = c * nc;
        if (lo >= q.n_out) break;
        const uint64_t mc = std::min<uint64_t>(nc, q.n_out - lo);
        ir::CoreSlice s;
        s.core = static_cast<int>(c);
        s.begin = static_cast<int>(lo);
        s.n = static_cast<int>(mc);
        s.weight_bytes = (mc * q.fan_in() * m.weight_bits + 7) / 8 + 4 * mc;  // weights + int32 biases
        s.vmem_bytes = q.kind == isa::LayerKind::IF ? (mc * (m.vmem_bits + (q.sgn ? isa::kCountBits : 0)) + 7) / 8
                                                    : mc * 6;
        if (s.weight_bytes > a.weight_sram.size_bytes)
          fail("map: {} layer {} ('{}') needs {} B of weight SRAM, core {} has {} B", n.name, l, q.name,
               s.weight_bytes, c, a.weight_sram.size_bytes);
        wcore[c] += s.weight_bytes;
        vcore[c] += s.vmem_bytes;
        q.cores.push_back(s);
      }
    }
    for (uint64_t c = 0; c < C; ++c) {
      if (wcore[c] > a.weight_sram.size_bytes)
        fail("map: {} network needs {} B of weight SRAM on core {} (all {} layers resident), core {} has {} B", n.name,
             wcore[c], c, n.layers.size(), c, a.weight_sram.size_bytes);
      if (vcore[c] > a.vmem_sram.size_bytes)
        fail("map: {} network needs {} B of vmem SRAM per sample on core {}, core {} has {} B", n.name, vcore[c], c, c,
             a.vmem_sram.size_bytes);
    }
    if (a.dataflow == arch::Dataflow::TIME_BATCHED) time_batch(m, n, a);
    n.weight_bytes_core0 = wcore[0];
    n.vmem_bytes_per_sample = vcore[0];
    m.max_packet_samples = std::min<uint64_t>(m.max_packet_samples, a.vmem_sram.size_bytes / std::max<uint64_t>(vcore[0], 1));
  }
  m.mapped = true;
  ir::verify(m, "map");
}

}  // namespace spikenerf::passes
