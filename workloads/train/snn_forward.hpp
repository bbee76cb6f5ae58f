#pragma once
// Tandem learning (Wu et al., IEEE TNNLS 2021) for QCFS models: the forward pass runs the
// network as `spikenerf convert` turns it into an SNN (docs/numerics.md "Conversion", "QCFS",
// "Tandem fine-tune") and the backward pass is the ANN's straight-through QCFS gradient taken at
// the SNN's own operating point.
//
// Forward (threshold units, V_th = 1, T steps, reset by subtraction, at most one spike a step,
// layer l at step t reads layer l−1's spikes of the same step, as the reference backend does):
//   inputs  x_i/λ_g coded as a Rate (round half away, ×2^31), deterministic (count floor(t·q))
//           or Poisson; the identity groups' λ_g are the caller's (calibration: max |x|),
//           the sin/cos groups' 1;
//   IF l    v += b_l/λ_l + 1/(2T) + Σ_i W_li·(λ_i/λ_l)·s_i(t); fire iff v ≥ 1, then v −= 1
//           (Eqs. 13, 18–20 with the trained λ_l, the QCFS V_th/2 start as the bias shift);
//           signed (convert --neuron signed): also fire −1 iff v < 0 and the net count > 0, then v += 1;
//   direct  (input_layer direct) trunk0's current c = b_0/λ_0 + 1/(2T) + Σ W_0i·(λ_i/λ_0)·
//           clamp(x_i/λ_i, −1, 1), coded as the rate clamp(c, 0, 1) by the same encoder;
//   folded  a linear feature layer is folded into the view layer (W_vf·W_f, W_vf·b_f + b_v);
//   OUT     σ and rgb integrate b + W·λ_prev·s(t), decoded as z(T)/T (Eq. 14): b + W·h_prev.
// Decoded outputs h_l = λ_l·count_l/T go into MlpCache::h, the mean input currents in ANN units
// z_l = W_l·h_{l−1} + b_l (Σ_t current / T without the shift, so QCFS's u = z·L/λ + ½ holds) into
// MlpCache::z, and the decoded inputs (λ_g·count/T, or λ_g·clamp(x/λ_g) for the direct layer)
// into gx_dec / gd_dec: nerf::mlp_backward on that cache and those inputs is the tandem backward.
//
// Cost: every IF layer is one GEMM over (T × samples) rows of spikes, T times the ANN forward.
#include "workloads/nerf/mlp.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::train {

struct SnnForwardSpec {
  int T = 32;
  bool poisson = false;     // input coding: deterministic (the encoder's IF counter) or Poisson
  uint64_t noise_seed = 0;  // Poisson only: the spike draws (not the encoder's hash; same statistics)
  bool direct_input = false;  // convert --input-layer direct
  bool signed_spikes = false;  // convert --neuron signed: IF layers also fire −1 (v < 0, count > 0)
  std::vector<double> lambda_x, lambda_d;  // λ_g per column of γ(x) and of γ(d)
};

// The calibration rule of compiler/passes/calibrate for λ_g on samples (gx, gd): the identity
// groups (the first 3 columns of each, if pe.identity) take max |x| over their columns, the
// sin/cos columns 1 (without the identity term: max(1, max |x|) per input).
void input_lambdas(const nerf::PEConfig& pe, const nerf::MatrixXf& gx, const nerf::MatrixXf& gd,
                   SnnForwardSpec& spec);

// The converted network's forward on samples (gx, gd), as described above. Needs a QCFS
// network (cfg.levels > 0: the conversion's λ_l and bias shift are QCFS's).
template <typename S>
void snn_forward(const nerf::NetworkT<S>& net, const nerf::MatrixX<S>& gx, const nerf::MatrixX<S>& gd,
                 const SnnForwardSpec& spec, nerf::MlpCache<S>& c, nerf::MatrixX<S>& gx_dec, nerf::MatrixX<S>& gd_dec);

// The function whose exact gradient the tandem backward is (the gradient check's forward): per
// clipped layer the QCFS surrogate (floor → identity) plus the SNN's residual frozen in rate
// units, h_l = λ_l·(q(z_l/λ_l) + o_l) with o_l = h_l^SNN/λ_l − q(z_l^SNN/λ_l), q the surrogate
// staircase over λ. Returns o_l per clipped layer from an snn_forward cache.
template <typename S>
std::vector<nerf::MatrixX<S>> tandem_offsets(const nerf::NetworkT<S>& net, const nerf::MlpCache<S>& c);

}  // namespace spikenerf::train
