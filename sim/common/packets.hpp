#pragma once
// Hardware packets (docs/architecture.md, "Packets"): the packet memory holds
// `arch.packet.samples` samples, so the host DMA splits a batch into packets of whole rays,
// as many rays as fit, in ray order; each packet executes the program once from the CLR state.
// systemc and rtl split with this one function, so their cycles agree for any batch size.
#include "arch/src/spec.hpp"
#include "sim/backend.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <functional>
#include <vector>

namespace spikenerf::sim {

struct PacketRange {
  int ray0 = 0, rays = 0;
};

// The packets of a batch of `n_rays` rays of `samples_per_ray` samples. Fails (naming
// `backend` and the arch) when one ray does not fit the packet memory.
std::vector<PacketRange> hardware_packets(int n_rays, int samples_per_ray, const arch::ArchSpec& a,
                                          const char* backend);

// Rays [r.ray0, r.ray0 + r.rays) of `b` as a batch of their own (sample ids kept).
FixedBatch packet_slice(const FixedBatch& b, PacketRange r);

// Runs `one` on every hardware packet of `b` and joins the results in sample order; the
// counters are the sums over the packets.
BackendResult run_packets(const FixedBatch& b, const arch::ArchSpec& a, const char* backend,
                          const std::function<BackendResult(const FixedBatch&)>& one);

}  // namespace spikenerf::sim
