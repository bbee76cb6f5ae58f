#include "sim/backend.hpp"

#include <algorithm>

namespace spikenerf::sim {

static void add_vec(std::vector<uint64_t>& a, const std::vector<uint64_t>& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0);
  for (size_t i = 0; i < b.size(); ++i) a[i] += b[i];
}

void Counters::add(const Counters& o) {
  samples += o.samples;
  sample_steps += o.sample_steps;
  input_spikes += o.input_spikes;
  spikes += o.spikes;
  ac += o.ac;
  bias_add += o.bias_add;
  mac += o.mac;
  saturations += o.saturations;
  ets_stopped += o.ets_stopped;
  ets_continued += o.ets_continued;
  weight_reads += o.weight_reads;
  vmem_reads += o.vmem_reads;
  vmem_writes += o.vmem_writes;
  rng_calls += o.rng_calls;
  cycles += o.cycles;
  add_vec(spikes_per_layer, o.spikes_per_layer);
  add_vec(ac_per_layer, o.ac_per_layer);
  for (const auto& [k, v] : o.stalls) stalls[k] += v;
  for (const auto& [k, v] : o.busy) busy[k] += v;
  for (const auto& [k, v] : o.reuse) reuse[k] += v;
}

}  // namespace spikenerf::sim
