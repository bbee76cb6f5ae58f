#pragma once
// The NeRF MLP of the paper's Fig. 2 (and nerf-pytorch), with trainable clipping (TCL).
// This header is the contract between the trainer (workloads/train), the ANN backend
// (sim/ann) and the converter (compiler/passes): keep its names stable.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace spikenerf::nerf {

using MatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Eq. 1 with the identity term, nerf-pytorch style: [p, sin(2^0 p), cos(2^0 p), ...,
// sin(2^(L-1) p), cos(2^(L-1) p)] per coordinate group; L=10 gives 63 inputs for x, L=4 27 for d.
struct PEConfig {
  int lx = 10;
  int ld = 4;
  bool identity = true;
  int n_x() const { return (identity ? 3 : 0) + 6 * lx; }
  int n_d() const { return (identity ? 3 : 0) + 6 * ld; }
};
// Writes n_x() (or n_d()) floats for one 3-vector.
void encode(const float p[3], int L, bool identity, float* out);

struct MlpConfig {
  int width = 256;        // W
  int d1 = 5;             // stage 1: ReLU layers on γ(x)
  int d2 = 3;             // stage 2: γ(x) concatenated back in, then d2 ReLU layers
  int view_width = 128;   // stage 3 layer width (W/2)
  bool relu_feature = false;  // put ReLU(+TCL) on the feature layer
};

// One dense layer y = W x + b, W is out × in.
struct Dense {
  MatrixXf W;
  Eigen::VectorXf b;
  int in() const { return static_cast<int>(W.cols()); }
  int out() const { return static_cast<int>(W.rows()); }
};

// Inputs are concatenated in nerf-pytorch order: stage 2's first layer sees [γ(x), h];
// stage 3 sees [feature, γ(d)].
struct Network {
  MlpConfig cfg;
  std::vector<Dense> trunk;  // d1 + d2 layers; trunk[d1] takes [γ(x), h]
  Dense sigma;               // W → 1 (ReLU at render time)
  Dense feature;             // W → W, linear unless cfg.relu_feature
  Dense view;                // (W + n_d) → view_width, ReLU
  Dense rgb;                 // view_width → 3, sigmoid at render time
  // TCL α per clipped layer, in order: trunk[0..d1+d2), feature (only if relu_feature), view.
  std::vector<float> alpha;
  int n_hidden() const { return static_cast<int>(alpha.size()); }
};

struct Model {
  std::string preset;
  PEConfig pe;
  float near = 2.f, far = 6.f;
  bool white_bkgd = true;
  int n_coarse = 64, n_fine = 0;  // n_fine = 0: coarse only
  Network coarse;
  std::optional<Network> fine;
  nlohmann::json provenance;  // command line, seed, iterations, wall time, final val PSNR
};

// Presets of the paper's section 5.1.4: vanilla, case_a..case_d, small, tiny.
MlpConfig preset(const std::string& name);
std::vector<std::string> preset_names();
Network make_network(const MlpConfig& cfg, const PEConfig& pe, float alpha_init, uint64_t seed);

// Batched forward. gx: n × n_x, gd: n × n_d. Returns n × 4 raw outputs (σ pre-ReLU, rgb
// pre-sigmoid). If `hidden` is given it receives the clipped activation of every clipped
// layer (same order as Network::alpha), each n × width, for calibration.
MatrixXf forward(const Network& net, const MatrixXf& gx, const MatrixXf& gd,
                 std::vector<MatrixXf>* hidden = nullptr);
// Eq. 22 for one sample: Σ f_in × f_out over the dense layers.
uint64_t macs_per_sample(const Network& net);

// safetensors with __metadata__ (docs/reports.md lists the keys). Loading validates the
// header, every shape against the metadata, finiteness of every weight and the version.
Model load_model(const std::string& path);
void save_model(const std::string& path, const Model& m);

}  // namespace spikenerf::nerf
