#pragma once
// The host side of every fixed-point backend: a float SampleBatch becomes the per-sample words
// the DMA writes (docs/isa.md, "Execution model"): Rate inputs x_i/λ_g, Q4.12 δ, sample ids.
// golden, systemc and rtl all call this one function, so they see identical inputs.
#include "compiler/isa/numerics.hpp"
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"

#include <cstdint>
#include <vector>

namespace spikenerf::sim {

struct FixedBatch {
  int net = 0;
  int n_rays = 0;
  int samples_per_ray = 0;
  int n_inputs = 0;
  std::vector<num::Rate> in;        // n_samples × n_inputs
  std::vector<num::Delta> delta;    // per sample
  std::vector<uint32_t> sample_id;  // per sample
  int n_samples() const { return n_rays * samples_per_ray; }
};

// Rate = num::to_rate(x_i / λ_i) with λ_i from META groups; Delta = num::to_delta(δ).
// With a direct input layer (isa::direct_layer, issue 13) the batch holds the raw inputs only
// and the result appends, per sample, the first layer's current as rates (direct_rates).
// Rejects a batch whose shape does not match the program, and NaN inputs or δ.
FixedBatch quantize_inputs(const SampleBatch& b, const isa::Program& p);

// The direct layer's per-step current in fixed point (docs/numerics.md, "Direct input layer"):
// acc_o = Σ_i W_io·q_i + b_o·2^31 (exact int64; q_i the raw inputs' Rates, W and b at 2^F),
// rate_o = 0 if acc_o ≤ 0, else min(round_half_away(acc_o / 2^F), Rate max). `q` holds the raw
// rates of one sample; writes d.n_out rates to `out`.
void direct_rates(const isa::DirectLayer& d, const num::Rate* q, num::Rate* out);

// Random float inputs for property tests against random programs (isa::random_program):
// mostly |x| ≤ 1.2·λ, with exact 0, ±λ and huge values; δ mostly in [0, 0.2] with 0 and
// values that saturate Q4.12. Deterministic in `seed`.
SampleBatch random_batch(uint64_t seed, const isa::Program& p, int net, int n_rays, int samples_per_ray);

}  // namespace spikenerf::sim
