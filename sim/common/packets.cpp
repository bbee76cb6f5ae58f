#include "sim/common/packets.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>

namespace spikenerf::sim {

std::vector<PacketRange> hardware_packets(int n_rays, int samples_per_ray, const arch::ArchSpec& a,
                                          const char* backend) {
  std::vector<PacketRange> out;
  if (n_rays <= 0 || samples_per_ray <= 0) return out;
  const uint32_t cap = a.packet.samples;
  if (static_cast<uint32_t>(samples_per_ray) > cap)
    fail("{}: arch {}: a ray of {} samples does not fit the packet memory (packet.samples = {})", backend, a.name,
         samples_per_ray, cap);
  const int per = static_cast<int>(cap / static_cast<uint32_t>(samples_per_ray));
  for (int r0 = 0; r0 < n_rays; r0 += per) out.push_back({r0, std::min(per, n_rays - r0)});
  return out;
}

FixedBatch packet_slice(const FixedBatch& b, PacketRange r) {
  FixedBatch s;
  s.net = b.net;
  s.n_rays = r.rays;
  s.samples_per_ray = b.samples_per_ray;
  s.n_inputs = b.n_inputs;
  const size_t S = static_cast<size_t>(b.samples_per_ray), n_in = static_cast<size_t>(b.n_inputs);
  const size_t p0 = static_cast<size_t>(r.ray0) * S, p1 = p0 + static_cast<size_t>(r.rays) * S;
  s.in.assign(b.in.begin() + static_cast<std::ptrdiff_t>(p0 * n_in), b.in.begin() + static_cast<std::ptrdiff_t>(p1 * n_in));
  s.delta.assign(b.delta.begin() + static_cast<std::ptrdiff_t>(p0), b.delta.begin() + static_cast<std::ptrdiff_t>(p1));
  s.sample_id.assign(b.sample_id.begin() + static_cast<std::ptrdiff_t>(p0),
                     b.sample_id.begin() + static_cast<std::ptrdiff_t>(p1));
  return s;
}

BackendResult run_packets(const FixedBatch& b, const arch::ArchSpec& a, const char* backend,
                          const std::function<BackendResult(const FixedBatch&)>& one) {
  const std::vector<PacketRange> packets = hardware_packets(b.n_rays, b.samples_per_ray, a, backend);
  if (packets.size() == 1) return one(b);
  BackendResult r;
  for (const PacketRange& pr : packets) {
    const BackendResult x = one(packet_slice(b, pr));
    r.n_outputs = x.n_outputs;
    r.values.insert(r.values.end(), x.values.begin(), x.values.end());
    r.raw.insert(r.raw.end(), x.raw.begin(), x.raw.end());
    r.t_actual.insert(r.t_actual.end(), x.t_actual.begin(), x.t_actual.end());
    r.counters.add(x.counters);
  }
  return r;
}

}  // namespace spikenerf::sim
