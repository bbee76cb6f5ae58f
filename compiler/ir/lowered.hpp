#pragma once
// The fixed-point IR between `quantize` and `emit`: the float SNN (snn.hpp) with integer
// weights, thresholds 2^F, the bound analysis, the placement on cores (`map`) and the
// time-step loop (`schedule`). `emit` turns it into an isa::Program one to one.
#include "compiler/isa/program.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::ir {

// Bound analysis of one layer over T steps (docs/numerics.md, "Quantisation").
struct LayerBound {
  int64_t z_min = 0, z_max = 0;  // worst-case v + b + psum (IF) or acc + b + psum (OUT), before the clamp
  int64_t rail_min = 0, rail_max = 0;  // the clamp range (Vmem or Acc)
  bool sat_reachable = false;
  int worst_neuron = 0;          // the neuron with the widest range
};

struct CoreSlice {
  int core = 0;
  int begin = 0, n = 0;           // neurons owned (docs/architecture.md, Mapping)
  uint64_t weight_bytes = 0;      // n · fan_in · weight_bits / 8 (rounded up) + 4 B bias per neuron
  uint64_t vmem_bytes = 0;        // per sample: n · vmem_bits / 8 (IF), n · (vmem_bits + 13) / 8 (signed IF,
                                  // with the net count), or n · 6 (OUT, 48-bit Acc)
};

struct QLayer {
  std::string name;
  isa::LayerKind kind = isa::LayerKind::IF;
  bool sgn = false;               // signed spikes (IF only; isa::LayerDesc::sgn)
  uint32_t n_out = 0;
  std::vector<isa::Segment> src;  // rows assigned consecutively
  uint32_t F = 0;                 // V_th = 2^F; weight scale 2^F
  std::vector<int16_t> W;         // fan_in × n_out, row-major by presynaptic neuron
  std::vector<int32_t> b;
  double max_abs_w = 0, max_abs_b = 0;  // of the float SNN layer
  uint64_t clipped = 0;           // weights or biases whose rounding hit the range clamp
  LayerBound bound;
  std::vector<CoreSlice> cores;   // filled by map
  isa::LoopOrder order = isa::LoopOrder::EVENT;  // filled by map (the spec's dataflow)
  uint32_t fan_in() const;
};

struct QNetwork {
  std::string name;  // "coarse", "fine"
  uint32_t n_inputs = 0;
  nlohmann::json groups = nlohmann::json::array();  // [{name, begin, n, lambda}]
  uint32_t sigma_layer = 0, sigma_neuron = 0, rgb_layer = 0, rgb_neuron = 0;
  std::vector<QLayer> layers;
  // --input-layer direct (snn.hpp SnnNetwork::direct): the host's first layer, quantised like an
  // IF layer (V_th = 2^F); n_out == 0: none. Not a layer descriptor: META nets[].direct.
  QLayer direct;
  uint64_t tau = 0;                 // docs/isa.md: round(τ · T_temp · 2^F_σ · 2^12)
  std::vector<isa::Instr> code;     // filled by schedule
  uint64_t weight_bytes_core0 = 0;  // filled by map: the busiest core's need
  uint64_t vmem_bytes_per_sample = 0;
};

struct LoweredModel {
  std::vector<QNetwork> nets;
  uint32_t T = 256, t_temp = 256;
  isa::Coding coding = isa::Coding::POISSON;
  uint32_t seed = 0;
  double tau = 0;
  uint32_t weight_bits = 16, vmem_bits = 32;
  // map
  std::string arch_name;
  uint64_t arch_hash = 0;
  uint32_t cores = 0;
  uint64_t max_packet_samples = 0;  // samples whose state fits the vmem SRAM
  // map, from the spec's dataflow: 0 = event (the step loop); else the window W and batch B
  // every loop body runs (docs/architecture.md, "Dataflows"; schedule emits WIN W, B).
  uint32_t time_window = 0, sample_batch = 1;
  uint64_t spike_buffer_bytes = 0;  // time_batched: the spike buffer the windows need
  bool mapped = false, scheduled = false;
  nlohmann::json model_meta;  // SnnModel::meta (provenance, PE, near/far, ...)
};

// Structural checks after every pass (segments, sizes, F range, output map).
void verify(const LoweredModel& m, const std::string& where);
// Human-readable text (the --dump-after output).
std::string to_text(const LoweredModel& m);

}  // namespace spikenerf::ir
