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

// SNN on an SNPU spec: `c` are the backend's counters summed over every network of `p`.
ArchEnergy snn_arch_energy(const Counters& c, const isa::Program& p, const arch::ArchSpec& a,
                           const arch::EnergyTable& t);
ArchArea snn_arch_area(const arch::ArchSpec& a, const arch::EnergyTable& t);

// The ANN (same layer shapes as the program's networks) on a MAC-array spec; `samples_per_net`
// is the number of samples each network of `p` evaluated.
ArchEnergy ann_arch_energy(const isa::Program& p, const std::vector<uint64_t>& samples_per_net,
                           const arch::ArchSpec& ann, const arch::EnergyTable& t);
ArchArea ann_arch_area(const arch::ArchSpec& ann, const arch::EnergyTable& t);
// The ANN's cycles on the MAC array: Σ_l ceil(samples/rows) · ceil(n_out/cols) · fan_in.
uint64_t ann_arch_cycles(const isa::Program& p, const std::vector<uint64_t>& samples_per_net,
                         const arch::ArchSpec& ann);

struct ArchRunShape {
  uint64_t rays = 0;        // rays rendered
  uint64_t frame_rays = 0;  // pixels of one full frame (W·H), for latency per frame and fps
  std::vector<uint64_t> samples_per_net;  // samples each network evaluated (coarse, fine)
};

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
