#pragma once
// The ANN baseline as a tiled MAC array (docs/architecture.md, "ANN baseline"): a rows × cols
// array takes `rows` samples × `cols` output neurons of one layer at a time and streams the
// layer's fan_in through it, one input per cycle (or slower when an SRAM cannot feed the
// array's row/column per cycle). It counts the real utilisation (partial sample batches and
// partial column tiles of the real layer shapes, one fill/drain per layer) and the traffic per
// memory level, priced with the same energy table as the SNN.
#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "compiler/isa/program.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::sim {

struct AnnLayerTiles {
  uint32_t net = 0, layer = 0, fan_in = 0, n_out = 0;
  uint64_t samples = 0, batches = 0, tiles = 0;
  uint32_t beats = 1;          // cycles per input of a tile (SRAM bandwidth)
  uint64_t cycles = 0, macs = 0;
  double utilization = 0;      // macs / (cycles · rows · cols)
};

struct AnnTiled {
  std::vector<AnnLayerTiles> layers;
  uint64_t cycles = 0, macs = 0, tiles = 0;
  double utilization = 0;
  // Traffic (bits for memories, accesses for registers).
  double weight_rd = 0, act_rd = 0, act_wr = 0;
  double pipe_reg_writes = 0;  // weight_bits operand registers latched per MAC (2 per MAC)
  double acc_reads = 0, acc_writes = 0;  // 32-bit accumulator per PE
  double relus = 0, samples = 0;
  nlohmann::json to_json() const;
};

// `samples_per_net[k]`: samples network k of `p` evaluated.
AnnTiled ann_tiled(const isa::Program& p, const std::vector<uint64_t>& samples_per_net, const arch::ArchSpec& ann);

}  // namespace spikenerf::sim
