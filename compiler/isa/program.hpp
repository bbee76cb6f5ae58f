#pragma once
// The in-memory program (docs/isa.md). The compiler emits it, the loader validates it, every
// fixed-point backend executes it. Nothing here knows about SystemC or RTL.
#include "compiler/isa/numerics.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace spikenerf::isa {

enum class Op : uint8_t { NOP = 0, HALT = 1, CLR = 2, SETT = 3, ENC = 4, LAYER = 5, LOOP = 6, ETS = 7, WIN = 8 };

// LAYER b: the loop order of the layer inside a WIN window (docs/isa.md, "Windows").
enum class LoopOrder : uint32_t { EVENT = 0, TIME_BATCHED = 1 };

struct Instr {
  Op op = Op::NOP;
  uint32_t a = 0;  // SETT: t begin; LAYER: layer; LOOP: target; ETS: layer; WIN: steps W
  uint32_t b = 0;  // SETT: t end;   ETS: neuron; LAYER: LoopOrder; WIN: sample batch B
  uint32_t encode() const;
  static Instr decode(uint32_t word, const std::string& where);  // rejects reserved bits
  bool operator==(const Instr& o) const { return op == o.op && a == o.a && b == o.b; }
};

enum class LayerKind : uint32_t { IF = 0, OUT = 1 };
enum class SrcKind : uint32_t { INPUT = 0, LAYER = 1 };

// The assembly / META name of a layer's kind: IF, SIF (signed IF) or OUT.
inline const char* kind_name(LayerKind k, bool sgn) { return k == LayerKind::OUT ? "OUT" : sgn ? "SIF" : "IF"; }

struct Segment {
  SrcKind kind = SrcKind::INPUT;
  uint32_t layer = 0;  // source layer when kind == LAYER
  uint32_t begin = 0;  // first input / neuron of the source
  uint32_t n = 0;      // number of presynaptic neurons
  uint32_t row = 0;    // first weight row of this segment
};

struct LayerDesc {
  LayerKind kind = LayerKind::IF;
  uint32_t n_out = 0;
  uint32_t thr_exp = 0;  // F: V_th = 2^F
  uint32_t w_off = 0;    // into Network::weights (elements)
  uint32_t b_off = 0;    // into Network::biases (elements)
  // Signed spikes (IF only; issue 13, program format version 3): the neuron also fires −1 when
  // z < 0 while its net count is positive (docs/isa.md, LAYER). Word 0 bit 8 of the descriptor.
  bool sgn = false;
  std::vector<Segment> src;  // 1..4
  uint32_t fan_in() const;
};

enum class Coding : uint32_t { POISSON = 0, DETERMINISTIC = 1 };

struct Consts {
  uint32_t seed = 0;
  Coding coding = Coding::POISSON;
  uint64_t tau = 0;
  uint32_t n_inputs = 0;
  uint32_t weight_bits = 16;
  uint32_t vmem_bits = 32;
};

struct Network {
  std::vector<Instr> code;
  std::vector<LayerDesc> layers;
  std::vector<int16_t> weights;
  std::vector<int32_t> biases;
  Consts consts;
};

struct Program {
  uint64_t arch_hash = 0;
  std::vector<Network> nets;  // [0] coarse, [1] fine (optional)
  nlohmann::json meta;        // see docs/isa.md, META
};

// Encoding limits of docs/isa.md.
constexpr uint32_t kMaxStep = (1u << 13) - 1;  // SETT fields are 13 bits
constexpr uint32_t kMaxLayers = 256;           // LAYER/ETS layer field is 8 bits
constexpr uint32_t kMaxSegments = 4;
constexpr uint32_t kMaxField16 = 0xFFFF;       // segment fields are u16
constexpr uint32_t kCountBits = num::kCountBits;       // a signed neuron's net count c: 13 bits, + 1 wraps
constexpr uint32_t kCountMask = (1u << kCountBits) - 1;  // (c ≤ t ≤ kMaxStep in the canonical code)

// The loop order the schedule emits (docs/isa.md, "Windows"): window 0 = the step loop of
// version 1; else every loop body opens with `WIN window, batch` and layer l runs `order[l]`.
struct LoopSchedule {
  uint32_t window = 0, batch = 1;
  std::vector<LoopOrder> order;  // per layer; empty = TIME_BATCHED for all
};

// The canonical time-step loop of docs/isa.md (one network of `n_layers` descriptors). The
// ETS split is emitted when t_temp < T; with t_temp == T phase 2 does not exist.
std::vector<Instr> canonical_code(uint32_t n_layers, uint32_t T, uint32_t t_temp, uint32_t ets_layer,
                                  uint32_t ets_neuron, const LoopSchedule& sched = {});
// True when the code needs program-format version 2 (a WIN or a LAYER with a loop order).
bool uses_windows(const std::vector<Instr>& code);
// True when a network has a layer with signed spikes (program-format version 3).
bool uses_signed(const Program& p);

// The META output map and input groups of network `net` (docs/isa.md, META).
struct OutputRef {
  uint32_t sigma_layer = 0, sigma_neuron = 0;
  uint32_t rgb_layer = 0, rgb_neuron = 0;  // three consecutive neurons
};
OutputRef output_ref(const Program& p, size_t net);
// λ of every input of network `net` (1 for an input in no group).
std::vector<double> input_lambdas(const Program& p, size_t net);

// META nets[net].direct (issue 13, --input-layer direct): the first hidden layer the host runs
// as MACs. Its current, coded by the encoder, is inputs [raw, raw + n_out) of the network,
// raw = CONSTS n_inputs − n_out. n_out == 0: the network has no direct layer.
struct DirectLayer {
  uint32_t n_out = 0;
  uint32_t F = 0;                                  // weight and bias scale 2^F (V_th = 2^F)
  std::vector<std::pair<uint32_t, uint32_t>> src;  // (begin, n) ranges of raw inputs, rows in order
  std::vector<int16_t> W;                          // fan_in × n_out, row-major
  std::vector<int32_t> b;
  uint32_t fan_in() const;
};
// Parsed and checked (sizes, ranges, F ≤ 62); fails with one line naming the field.
DirectLayer direct_layer(const Program& p, size_t net);
// Inputs per sample the host supplies to network `net`: CONSTS n_inputs minus the direct layer's.
uint32_t raw_inputs(const Program& p, size_t net);

std::string to_string(Op op);

}  // namespace spikenerf::isa
