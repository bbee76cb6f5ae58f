#pragma once
// The one backend interface (DESIGN.md, "Backend contract"). The host renderer builds a
// SampleBatch per ray packet and hands it to any backend: ann, reference, golden, systemc, rtl.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace spikenerf::sim {

// One ray packet: n_rays × samples_per_ray samples, flat and ray-major; samples of a ray are
// in order of increasing depth (the ETS walks them in that order).
struct SampleBatch {
  int net = 0;  // 0 coarse, 1 fine
  int n_rays = 0;
  int samples_per_ray = 0;
  int n_inputs = 0;              // width of the encoded input vector [γ(x), γ(d)]
  std::vector<float> inputs;     // n_samples × n_inputs, row-major
  std::vector<float> delta;      // δ_i per sample
  std::vector<uint32_t> sample_id;  // global id: the `s` of the counter-based hash
  int n_samples() const { return n_rays * samples_per_ray; }
};

// Action counters. The paper's energy model reads ac/bias_add/mac; the arch model reads the
// memory and unit counters. Reference and golden leave cycles and stalls at 0.
struct Counters {
  uint64_t samples = 0;
  uint64_t sample_steps = 0;     // Σ over samples of the steps it ran
  uint64_t input_spikes = 0;
  uint64_t spikes = 0;           // hidden-layer spikes
  uint64_t ac = 0;               // Eq. 23: Σ_t Σ_l s_{l−1}(t)·f_out,l, input spikes included
  uint64_t bias_add = 0;
  uint64_t mac = 0;              // Eq. 22 × samples, for the ANN
  uint64_t saturations = 0;
  uint64_t ets_stopped = 0;
  uint64_t ets_continued = 0;
  uint64_t weight_reads = 0;     // words
  uint64_t vmem_reads = 0;
  uint64_t vmem_writes = 0;
  uint64_t rng_calls = 0;
  uint64_t cycles = 0;
  std::vector<uint64_t> spikes_per_layer;  // per layer descriptor (output spikes)
  std::vector<uint64_t> ac_per_layer;      // per layer descriptor (ACs into it)
  std::map<std::string, uint64_t> stalls;  // by cause
  std::map<std::string, uint64_t> busy;    // busy cycles by unit
  // Accesses of time_batched layers the event counters do not imply (docs/architecture.md,
  // "Dataflows"): bias_reads, weight_reg_{reads,writes}, psum_{reads,writes},
  // vmem_reg_{reads,writes}. Empty for an event program.
  std::map<std::string, uint64_t> reuse;

  void add(const Counters& o);
};

struct BackendResult {
  int n_outputs = 4;                 // σ, r, g, b (pre-activation)
  std::vector<double> values;        // n_samples × n_outputs, decoded (Eq. 14 for SNNs)
  std::vector<int64_t> raw;          // n_samples × n_outputs fixed-point acc; empty for float backends
  std::vector<uint16_t> t_actual;    // per sample; 0 for the ANN
  Counters counters;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  virtual BackendResult run(const SampleBatch& batch) = 0;
};

}  // namespace spikenerf::sim
