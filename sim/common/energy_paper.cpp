#include "sim/common/energy_paper.hpp"

namespace spikenerf::sim {

PaperEnergy paper_energy(uint64_t ann_macs, const Counters& snn, const PaperEnergySpec& spec) {
  PaperEnergy e;
  e.mac = ann_macs;
  e.ac = snn.ac + (spec.count_bias_adds ? snn.bias_add : 0);
  e.snn_mac = snn.mac;
  e.ann_j = static_cast<double>(e.mac) * spec.pj_per_mac * 1e-12;
  e.snn_j = (static_cast<double>(e.ac) * spec.pj_per_ac + static_cast<double>(e.snn_mac) * spec.pj_per_mac) * 1e-12;
  e.ratio = e.snn_j > 0 ? e.ann_j / e.snn_j : 0.0;
  return e;
}

nlohmann::json PaperEnergy::to_json() const {
  return {{"mac", mac}, {"ac", ac}, {"snn_mac", snn_mac}, {"ann_j", ann_j}, {"snn_j", snn_j}, {"ratio", ratio}};
}

}  // namespace spikenerf::sim
