#pragma once
// Conversion: the ANN graph (calibrate.hpp) with its λs becomes the float Spiking-NeRF
// (docs/numerics.md, "Conversion"; paper section 4.1). With V_th = 1 for every IF layer:
//   hidden ← hidden          W·λ_{l−1}/λ_l, b/λ_l            Eq. 13, 19
//   hidden ← input group g   W·λ_g/λ_l                        Eq. 18, 20 (λ_g = 1 in the paper)
//   output ← hidden          W·λ_{L−1}, b unchanged           Eq. 15
//   output ← input group g   W·λ_g
// Without the customised normalisation (the paper's Fig. 11 ablation) the inserted inputs of
// the stage-2 and stage-3 layers are scaled as if they came from the previous layer:
// W·λ_{l−1}/λ_l. The first layer keeps Eq. 18.
#include "compiler/ir/snn.hpp"
#include "compiler/passes/calibrate.hpp"
#include "workloads/nerf/model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::passes {

struct ConvertSpec {
  LambdaMethod method = LambdaMethod::MAX;
  int T = 256;
  int t_temp = 256;  // = T: no ETS
  std::string coding = "poisson";
  uint32_t seed = 0;
  double tau = 9.210340371976184;  // ln 1e4
  bool custom_norm = true;
  // Off by default (the paper has no such term). When on, every IF layer's per-step bias gets
  // + V_th/(2T): over T steps that is V_th/2, the half-threshold start that turns the
  // integrate-and-fire spike count from floor(Σz/V_th) into round(Σz/V_th), removing the
  // systematic −½-spike bias per neuron (Deng & Gu 2021, "optimal conversion" shift).
  bool bias_shift = false;
  // Issue 13, `--input-layer direct`: the first hidden layer takes the positional-encoding
  // values as analog currents on the host (make_direct_input below); false: the paper's
  // spiking input layer.
  bool direct_input = false;
  // Issue 13, `--neuron signed`: every IF layer may also fire −1 to take back an early spike
  // (ir::SnnLayer::signed_spikes; reference backend only). false: the paper's IF neuron.
  bool signed_spikes = false;
};

// A QCFS model (Network::cfg.levels > 0, recorded in its file) needs no flag: `convert` takes
// λ_l = the trained QCFS λ (LambdaMethod::TCL) and the bias shift (the V_th/2 start, spread over
// T steps; docs/numerics.md "QCFS") whatever `method` and `bias_shift` say, and records
// meta.qcfs = {levels, lambda, initial_membrane}.
// The spec `convert` really uses for `m` (the QCFS override above applied).
ConvertSpec effective_spec(const nerf::Model& m, const ConvertSpec& spec);

// Rescales every block of `ann` by the rules above, using the λs of `cal`.
ir::SnnNetwork convert_network(const AnnGraph& ann, const Calibration& cal, bool custom_norm);

// ConvertSpec::bias_shift for a run of T steps: + V_th/(2T) on every IF layer's bias (V_th = 1).
void shift_biases(ir::SnnNetwork& n, int T);

// --input-layer direct: moves layer 0 (IF, raw inputs only) into n.direct; its spikes become the
// encoder inputs [n_inputs, n_inputs + n_out) (group "direct", λ = 1), every later layer index
// drops by one. Applied after shift_biases, so the direct current carries the shift.
void make_direct_input(ir::SnnNetwork& n);

// Calibration samples for one network: n × n_inputs encoded [γ(x), γ(d)].
struct ConvertStats {
  std::vector<Calibration> calib;           // per net
  std::vector<uint64_t> ann_macs;           // Eq. 22 per sample, source ANN
  std::vector<uint64_t> snn_synapses;       // Σ fan_in × n_out of the SNN (folded) graph
};

// The whole model: coarse (and fine) networks, calibrated on `calib_inputs[k]` for net k
// (the same matrix may be passed for both). Records λ, rules, T, T_temp, coding, seed, τ and
// the render settings in the SnnModel's meta.
ir::SnnModel convert(const nerf::Model& m, const std::vector<Eigen::MatrixXd>& calib_inputs, const ConvertSpec& spec,
                     ConvertStats* stats = nullptr);

}  // namespace spikenerf::passes
