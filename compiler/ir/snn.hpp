#pragma once
// The converted Spiking-NeRF in float: what `convert` produces (and the SNN file stores),
// what the reference backend runs, and what `quantize` lowers into an isa::Program.
// Layers and segments mirror the ISA's layer descriptors (docs/isa.md) one to one.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace spikenerf::ir {

using MatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct InputGroup {
  std::string name;  // "x_id", "x_pe", "d_id", "d_pe" (or "gx", "gd")
  int begin = 0;     // into the flat input vector [γ(x), γ(d)]
  int n = 0;
  double lambda = 1.0;  // calibrated max |x|: the encoder codes x/λ as a rate
};

enum class SnnLayerKind { IF, OUT };
enum class SegSource { INPUT, LAYER };

struct SnnSegment {
  SegSource src = SegSource::INPUT;
  int layer = 0;   // source layer when src == LAYER
  int begin = 0;   // first input / neuron of the source
  int n = 0;
  std::string rule;  // the normalisation applied, e.g. "Eq.13 W*l_prev/l", "Eq.20 W*l_in/l"
};

struct SnnLayer {
  std::string name;       // e.g. "coarse.trunk3", "coarse.sigma"
  SnnLayerKind kind = SnnLayerKind::IF;
  int n_out = 0;
  std::vector<SnnSegment> src;
  MatrixXd W;              // fan_in × n_out, rows in segment order (row-major by presynaptic)
  Eigen::VectorXd b;       // n_out, threshold units (V_th = 1)
  double lambda = 1.0;     // λ_l of this layer (IF), 1 for OUT
  // Issue 13, `convert --neuron signed` (IF only): besides +1 at v ≥ 1 the neuron fires −1 when
  // v < 0 while its net count is > 0 (v += 1), taking back an early spike (docs/numerics.md
  // "Signed spikes"). Runs on the reference backend only; the ISA has no signed layer spikes.
  bool signed_spikes = false;
  int fan_in() const;
};

struct OutputMap {
  int sigma_layer = -1, sigma_neuron = 0;
  int rgb_layer = -1, rgb_neuron = 0;  // three consecutive neurons
};

struct SnnNetwork {
  int n_inputs = 0;  // n_x + n_d, plus direct.n_out with a direct input layer
  std::vector<InputGroup> groups;
  std::vector<SnnLayer> layers;  // topological order
  OutputMap out;
  // Issue 13, `convert --input-layer direct`: the first hidden layer, taken out of `layers`. The
  // host computes its per-step current W·(x/λ_g) + b from the raw inputs [0, n_raw_inputs())
  // as analog MACs, and the input encoder codes that current (clamped to [0, 1]) as the inputs
  // [n_raw_inputs(), n_inputs): an IF neuron with constant input is the deterministic encoder.
  // direct.n_out == 0: no direct layer (the paper's spiking input layer).
  SnnLayer direct;
  bool has_direct() const { return direct.n_out > 0; }
  int n_raw_inputs() const { return n_inputs - direct.n_out; }
};

struct SnnModel {
  std::vector<SnnNetwork> nets;  // [0] coarse, [1] fine (optional)
  int T = 256, t_temp = 256;
  std::string coding = "poisson";  // or "deterministic"
  uint32_t seed = 0;
  double tau = 9.210340371976184;  // ln 1e4, the hardware ETS cut
  nlohmann::json meta;  // model provenance: preset, PE, near/far, samples, background, calibration
};

// safetensors plus metadata (λ per layer and group, the rule of every block, T, T_temp,
// coding, seed). Loading validates shapes, finiteness and the metadata version.
SnnModel load_snn(const std::string& path);
void save_snn(const std::string& path, const SnnModel& m);
// Structural checks: segment ranges, fan-in, output map. Throws Error naming what is wrong.
void verify(const SnnNetwork& n, const std::string& where);

}  // namespace spikenerf::ir
