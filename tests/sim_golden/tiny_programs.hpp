#pragma once
// Helpers that build hand-written programs for the golden tests.
#include "compiler/isa/program.hpp"
#include "compiler/isa/program_io.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <vector>

namespace spikenerf::test {

struct TinyLayer {
  isa::LayerKind kind = isa::LayerKind::IF;
  uint32_t n_out = 1;
  uint32_t thr_exp = 0;
  std::vector<isa::Segment> src;  // rows are assigned consecutively
  std::vector<int16_t> W;         // fan_in × n_out
  std::vector<int32_t> b;         // n_out
  bool sgn = false;               // signed spikes (IF only)
};

// One network; `sigma`/`rgb` name OUT layers (rgb needs 3 neurons from rgb_neuron).
inline isa::Program tiny_program(uint32_t n_inputs, std::vector<TinyLayer> layers, uint32_t T, uint32_t t_temp,
                                 uint32_t sigma_layer, uint32_t rgb_layer, uint32_t rgb_neuron = 0,
                                 isa::Coding coding = isa::Coding::DETERMINISTIC, uint64_t tau = 0,
                                 uint32_t vmem_bits = 32, uint32_t weight_bits = 16, uint32_t seed = 1) {
  isa::Program p;
  isa::Network n;
  n.consts.seed = seed;
  n.consts.coding = coding;
  n.consts.tau = tau;
  n.consts.n_inputs = n_inputs;
  n.consts.vmem_bits = vmem_bits;
  n.consts.weight_bits = weight_bits;
  for (auto& tl : layers) {
    isa::LayerDesc d;
    d.kind = tl.kind;
    d.n_out = tl.n_out;
    d.thr_exp = tl.thr_exp;
    d.sgn = tl.sgn;
    d.w_off = static_cast<uint32_t>(n.weights.size());
    d.b_off = static_cast<uint32_t>(n.biases.size());
    uint32_t row = 0;
    for (auto s : tl.src) {
      s.row = row;
      row += s.n;
      d.src.push_back(s);
    }
    n.weights.insert(n.weights.end(), tl.W.begin(), tl.W.end());
    n.biases.insert(n.biases.end(), tl.b.begin(), tl.b.end());
    n.layers.push_back(d);
  }
  n.code = isa::canonical_code(static_cast<uint32_t>(n.layers.size()), T, t_temp, sigma_layer, 0);
  p.nets.push_back(n);
  p.meta = {{"T", T}, {"t_temp", t_temp}};
  p.meta["nets"] = nlohmann::json::array(
      {{{"n_inputs", n_inputs}, {"outputs", {{"sigma", {sigma_layer, 0}}, {"rgb", {rgb_layer, rgb_neuron}}}}}});
  isa::validate_program(p, "tiny_program");
  return p;
}

inline isa::Segment inputs(uint32_t begin, uint32_t n) { return {isa::SrcKind::INPUT, 0, begin, n, 0}; }
inline isa::Segment from(uint32_t layer, uint32_t begin, uint32_t n) { return {isa::SrcKind::LAYER, layer, begin, n, 0}; }

// docs/isa.md, "Signed IF layers": a program whose signed neuron fires 2^13 = 8192 times, so its
// 13-bit count wraps to 0, then meets a negative drive. Layer 0 (signed, F 2, W 12 from the one
// input, b 4), layer 1 OUT (4 neurons, W 1 from layer 0). Region 1, t = 1..4096, no ENC (the
// input spike stays 0): LAYER 0 twice (z = 0 + 4 = V_th: +1 each, v 0), LAYER 1 once (acc += the
// second spike): 8192 spikes, c wraps to 0, acc 4096. Region 2, t = 4097: ENC (Poisson, rate
// −(2^31 − 1): −1 unless the hash is all ones), LAYER 0: z = 4 − 12 = −8 < 0 but c = 0, so no
// −1 (a count that did not wrap would fire it and leave acc 4095), v −8; LAYER 1: acc 4096.
inline isa::Program signed_count_wrap_program() {
  TinyLayer h{isa::LayerKind::IF, 1, 2, {inputs(0, 1)}, {12}, {4}, true};
  TinyLayer o{isa::LayerKind::OUT, 4, 0, {from(0, 0, 1)}, {1, 1, 1, 1}, {0, 0, 0, 0}};
  isa::Program p = tiny_program(1, {h, o}, 8191, 8191, 1, 1, 1, isa::Coding::POISSON);
  using isa::Op;
  p.nets[0].code = {{Op::CLR, 0, 0},   {Op::SETT, 1, 4096},    {Op::LAYER, 0, 0}, {Op::LAYER, 0, 0},
                    {Op::LAYER, 1, 0}, {Op::LOOP, 2, 0},       {Op::SETT, 4097, 4097}, {Op::ENC, 0, 0},
                    {Op::LAYER, 0, 0}, {Op::LAYER, 1, 0},      {Op::LOOP, 7, 0},  {Op::HALT, 0, 0}};
  isa::validate_program(p, "signed_count_wrap_program");
  return p;
}

// A fixed batch with given rates (per sample × input) and δ.
inline sim::FixedBatch fixed_batch(int n_rays, int spr, int n_inputs, std::vector<num::Rate> in,
                                   std::vector<num::Delta> delta) {
  sim::FixedBatch b;
  b.n_rays = n_rays;
  b.samples_per_ray = spr;
  b.n_inputs = n_inputs;
  b.in = std::move(in);
  b.delta = std::move(delta);
  for (int i = 0; i < n_rays * spr; ++i) b.sample_id.push_back(static_cast<uint32_t>(100 + i));
  return b;
}

}  // namespace spikenerf::test
