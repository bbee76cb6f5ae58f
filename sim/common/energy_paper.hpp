#pragma once
// The paper's energy model (section 5.1.4, after Horowitz 45 nm): 3.2 pJ per MAC of the ANN,
// 0.1 pJ per AC of the SNN. Operation counts follow Eq. 22 (ANN) and Eq. 23 (SNN, input-layer
// spikes included, bias adds not counted, as in the paper); a direct input layer's MACs
// (Counters::mac of an SNN run, issue 13) are charged to the SNN at the MAC price. The ratio is ANN energy over SNN
// energy for the same samples, as in Table 3.
#include "sim/backend.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>

namespace spikenerf::sim {

struct PaperEnergySpec {
  double pj_per_mac = 3.2;
  double pj_per_ac = 0.1;
  bool count_bias_adds = false;  // the paper does not; set to charge each bias add as one AC
};

struct PaperEnergy {
  uint64_t mac = 0;        // ANN, Eq. 22 × samples
  uint64_t ac = 0;         // SNN, Eq. 23 (+ bias adds if counted)
  uint64_t snn_mac = 0;    // SNN: a direct input layer's MACs (issue 13), at pj_per_mac
  double ann_j = 0, snn_j = 0;
  double ratio = 0;        // ann_j / snn_j (0 when snn_j = 0)
  nlohmann::json to_json() const;
};

// `ann_macs` is Eq. 22 per sample times the samples the ANN would evaluate (the same samples
// the SNN saw); `snn` the backend's counters.
PaperEnergy paper_energy(uint64_t ann_macs, const Counters& snn, const PaperEnergySpec& spec = {});

}  // namespace spikenerf::sim
