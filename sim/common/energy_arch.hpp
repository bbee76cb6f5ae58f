#pragma once
// The arch energy model (DESIGN.md, "Energy model 2"): action counts × the energy table of the
// architecture's technology node (arch/energy/<node>.yaml), per component and per layer, plus
// the same for the ANN baseline (a MAC array with the same memories, arch/configs/ann_baseline)
// on the same samples, so that SNN/ANN includes data movement. The actions per counter are
// listed in docs/architecture.md, "Arch energy model".
#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace spikenerf::sim {

struct ArchEnergy {
  double total_j = 0;
  double dynamic_j = 0, leakage_j = 0;
  double leakage_ungated_j = 0;                 // the same area leaking for every cycle
  std::map<std::string, double> per_component;  // joules, leakage included as "leakage"
  std::vector<double> per_layer;                // synaptic energy per layer descriptor (SNN)
  uint64_t cycles = 0;
  nlohmann::json to_json() const;
};

struct ArchArea {
  double total_mm2 = 0;
  std::map<std::string, double> per_component;  // mm²
  nlohmann::json to_json() const;
};

// What one SNN run moves through each memory level and unit (docs/architecture.md, "Arch
// energy model"): memories in bits, register files and units in accesses. The event
// dataflow's come from a backend's counters (snn_event_accesses); a dataflow model
// (sim/common/dataflow_model) produces the same structure for other loop orders, and one
// function prices both (snn_price), so every dataflow is charged from one table.
struct SnnAccesses {
  // Memories (bits).
  double weight_rd = 0;             // weight SRAM
  double bias_rd = 0;               // bias memory (int32 per neuron update or per reuse window)
  double vmem_rd = 0, vmem_wr = 0;  // vmem SRAM
  double spike_rd = 0, spike_wr = 0;  // spike buffer: source vectors read per layer step, vectors written
  double input_rd = 0, input_wr = 0;  // packet memory: input rates (and deterministic accumulators)
  // Register files (accesses of `bits`, to a file of `bytes` per lane).
  struct Rf {
    double reads = 0, writes = 0;
    uint32_t bits = 32;
    uint64_t bytes = 4;
  };
  Rf psum, weight, vmem;
  // Steps of every layer's spike vectors the spike buffer holds per sample (time_batched: W).
  uint32_t spike_buffer_steps = 1;
  // Units (operations).
  double adds = 0;           // one per AC (psum += w)
  double neuron_updates = 0; // bias add + threshold compare
  double signed_updates = 0; // of them, signed IF updates: + a second compare and a count add
  double direct_macs = 0;    // MACs of a direct input layer (Counters::mac), priced as MACs
  double rng_calls = 0, det_encodes = 0;  // encoder: hash + compare, or accumulator add
  double spikes = 0, input_spikes = 0;    // FIFO write/read, router hops
  double ets = 0, samples = 0, instructions = 0;
  // Time and the busy cycles per unit that gate leakage (docs/architecture.md).
  uint64_t cycles = 0;
  std::map<std::string, uint64_t> busy;
};

// Bytes of the program-sized memories the SNPU needs beside the spec's SRAMs: per core the
// biases of its neurons, per packet the spike vectors (signed inputs 2 bits, IF outputs 1 bit
// per sample) and the input rates (32 bits, + 32-bit accumulator when deterministic).
struct SnnBuffers {
  uint64_t bias_bytes = 0, spike_bytes = 0, input_bytes = 0;
};
SnnBuffers snn_buffers(const isa::Program& p, const arch::ArchSpec& a);

// The area a run occupies (issue 14): the spec's (snn_arch_area) plus what the program and the
// dataflow add: the bias memories (per core), the spike buffer (`spike_buffer_steps` × today's)
// and the input buffer, each an SRAM macro of its size (the table's area per bit, the same
// source as the spec's SRAMs), and the lane register files beyond today's 4-byte psum register
// (the used files of `x`, the table's register area per bit). Leakage charges this area.
ArchArea snn_run_area(const SnnAccesses& x, const isa::Program& p, const arch::ArchSpec& a, const arch::EnergyTable& t);
// Bytes per lane of the register files `x` uses (the psum register always, weight and vmem
// files when accessed).
uint64_t lane_rf_bytes(const SnnAccesses& x);
// Two areas are iso-area within 2% of the SNN's (the arch/configs pairs' tolerance).
constexpr double kIsoAreaTolerance = 0.02;
bool iso_area(double snn_mm2, double ann_mm2);

// The event dataflow's accesses from the backend's counters (today's SNPU loop order).
SnnAccesses snn_event_accesses(const Counters& c, const isa::Program& p, const arch::ArchSpec& a);
// Prices accesses with the table; `sram_scale` multiplies every SRAM energy (sensitivity).
ArchEnergy snn_price(const SnnAccesses& x, const isa::Program& p, const arch::ArchSpec& a, const arch::EnergyTable& t,
                     double sram_scale = 1.0);

// SNN on an SNPU spec: `c` are the backend's counters summed over every network of `p`.
ArchEnergy snn_arch_energy(const Counters& c, const isa::Program& p, const arch::ArchSpec& a,
                           const arch::EnergyTable& t);
ArchArea snn_arch_area(const arch::ArchSpec& a, const arch::EnergyTable& t);

// The ANN (same layer shapes as the program's networks) on a MAC-array spec; `samples_per_net`
// is the number of samples each network of `p` evaluated.
// `sram_scale` multiplies every SRAM energy (sensitivity).
ArchEnergy ann_arch_energy(const isa::Program& p, const std::vector<uint64_t>& samples_per_net,
                           const arch::ArchSpec& ann, const arch::EnergyTable& t, double sram_scale = 1.0);
ArchArea ann_arch_area(const arch::ArchSpec& ann, const arch::EnergyTable& t);
// The ANN's cycles on the MAC array (sim/common/ann_tiled).
uint64_t ann_arch_cycles(const isa::Program& p, const std::vector<uint64_t>& samples_per_net,
                         const arch::ArchSpec& ann);

struct ArchRunShape {
  uint64_t rays = 0;        // rays rendered
  uint64_t frame_rays = 0;  // pixels of one full frame (W·H), for latency per frame and fps
  std::vector<uint64_t> samples_per_net;  // samples each network evaluated (coarse, fine)
};

// Per layer of network 0: the spike rate × T at which the layer's SNPU energy per sample equals
// the ANN array's, and the measured point (docs/reports.md, `energy_j.break_even`).
nlohmann::json break_even_json(const Counters& c, const isa::Program& p, const arch::ArchSpec& snn,
                               const arch::EnergyTable& st, const arch::ArchSpec& ann, const arch::EnergyTable& at,
                               const std::vector<uint64_t>& samples_per_net);

// The render report's arch fragment (docs/reports.md): `cycles`, `latency_s` {per_sample,
// per_ray, per_frame}, `fps`, `utilization` {unit: busy/cycles, cores_mean}, `stalls`,
// `energy_j` {snn_arch, ann_arch, ratio_ann_over_snn}, `area_mm2` {snn, ann}. Energy tables are
// loaded by the specs' tech_node.
nlohmann::json arch_report(const Counters& c, const isa::Program& p, const arch::ArchSpec& snn,
                           const arch::ArchSpec& ann, const ArchRunShape& shape);
nlohmann::json arch_report(const Counters& c, const isa::Program& p, const arch::ArchSpec& snn,
                           const arch::EnergyTable& snn_t, const arch::ArchSpec& ann,
                           const arch::EnergyTable& ann_t, const ArchRunShape& shape);

}  // namespace spikenerf::sim
