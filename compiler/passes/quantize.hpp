#pragma once
// `quantize` (docs/numerics.md, "Quantisation"): the float SNN becomes integer weights with a
// power-of-two scale 2^F_l per layer, V_th = 2^F_l, and a static bound analysis per layer.
#include "compiler/ir/lowered.hpp"
#include "compiler/ir/snn.hpp"

#include <cstdint>
#include <vector>

namespace spikenerf::passes {

struct QuantizeSpec {
  uint32_t weight_bits = 16;
  uint32_t vmem_bits = 32;
  uint32_t T = 0, t_temp = 0;  // 0: the values the SNN file records
};

// F_l = (wb − 1) − ceil(log2 max|W|), lowered until 2^F and the biases fit with one bit of
// headroom (IF: |b|·2^F ≤ 2^(vb−2) and F ≤ vb − 2; OUT: |b|·2^F ≤ 2^30 and F ≤ 46); F ≥ 0.
uint32_t choose_F(double max_abs_w, double max_abs_b, isa::LayerKind kind, uint32_t weight_bits, uint32_t vmem_bits);

// Worst case over T steps of every neuron of `q` (inputs and signed IF sources spike ±1, IF
// sources 0/1, every source spiking at every step with the worst sign), as an interval
// recurrence that follows the reset by subtraction (and, signed, the −1 branch) and the clamp. Sound: if !sat_reachable no input saturates.
ir::LayerBound bound_layer(const ir::QLayer& q, uint32_t T, uint32_t vmem_bits,
                           const std::vector<bool>& signed_layers = {});  // per layer of the network

ir::LoweredModel quantize(const ir::SnnModel& m, const QuantizeSpec& spec);

}  // namespace spikenerf::passes
