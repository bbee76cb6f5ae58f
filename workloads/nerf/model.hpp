#pragma once
// The NeRF MLP of the paper's Fig. 2 (and nerf-pytorch), with trainable clipping (TCL).
// This header is the contract between the trainer (workloads/train), the ANN backend
// (sim/ann) and the converter (compiler/passes): keep its names stable.
#include "workloads/nerf/occupancy.hpp"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace spikenerf::nerf {

using MatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// The same layout for any scalar: the trainer's gradient check runs the network in float64.
template <typename S>
using MatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename S>
using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;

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
  // Hidden activation: 0 = ReLU + TCL clip at α (the paper); L > 0 = QCFS with L levels and
  // λ = α (Bu et al. 2022): h = (λ/L)·clip(floor(z·L/λ + ½), 0, L). Stored in the model file.
  int levels = 0;
  // Gradient check only (never saved): QCFS with floor replaced by the identity, the smooth
  // function whose exact gradient is the straight-through gradient of QCFS.
  bool ste_surrogate = false;
};
constexpr int kMaxLevels = 1 << 16;

// One dense layer y = W x + b, W is out × in.
template <typename S>
struct DenseT {
  MatrixX<S> W;
  VectorX<S> b;
  int in() const { return static_cast<int>(W.cols()); }
  int out() const { return static_cast<int>(W.rows()); }
};
using Dense = DenseT<float>;

// Inputs are concatenated in nerf-pytorch order: stage 2's first layer sees [γ(x), h];
// stage 3 sees [feature, γ(d)].
template <typename S>
struct NetworkT {
  MlpConfig cfg;
  std::vector<DenseT<S>> trunk;  // d1 + d2 layers; trunk[d1] takes [γ(x), h]
  DenseT<S> sigma;               // W → 1 (ReLU at render time)
  DenseT<S> feature;             // W → W, linear unless cfg.relu_feature
  DenseT<S> view;                // (W + n_d) → view_width, ReLU
  DenseT<S> rgb;                 // view_width → 3, sigmoid at render time
  // TCL α per clipped layer, in order: trunk[0..d1+d2), feature (only if relu_feature), view.
  // With cfg.levels > 0 it is the QCFS λ of that layer.
  std::vector<S> alpha;
  int n_hidden() const { return static_cast<int>(alpha.size()); }
  int n_x() const { return trunk.empty() ? 0 : trunk[0].in(); }
  int n_d() const { return view.in() - feature.out(); }

  // Every dense layer in a fixed order (trunk..., sigma, feature, view, rgb): the order of
  // the parameter groups in the trainer and of the tensors in the model file.
  std::vector<DenseT<S>*> layers() {
    std::vector<DenseT<S>*> v;
    for (auto& d : trunk) v.push_back(&d);
    for (auto* d : {&sigma, &feature, &view, &rgb}) v.push_back(d);
    return v;
  }
  std::vector<const DenseT<S>*> layers() const {
    std::vector<const DenseT<S>*> v;
    for (auto& d : trunk) v.push_back(&d);
    for (auto* d : {&sigma, &feature, &view, &rgb}) v.push_back(d);
    return v;
  }
  template <typename T>
  NetworkT<T> cast() const {
    NetworkT<T> o;
    o.cfg = cfg;
    auto c = [](const DenseT<S>& d) { return DenseT<T>{d.W.template cast<T>(), d.b.template cast<T>()}; };
    for (auto& d : trunk) o.trunk.push_back(c(d));
    o.sigma = c(sigma);
    o.feature = c(feature);
    o.view = c(view);
    o.rgb = c(rgb);
    for (auto a : alpha) o.alpha.push_back(static_cast<T>(a));
    return o;
  }
};
using Network = NetworkT<float>;

struct Model {
  std::string preset;
  PEConfig pe;
  float near = 2.f, far = 6.f;
  bool white_bkgd = true;
  int n_coarse = 64, n_fine = 0;  // n_fine = 0: coarse only
  Network coarse;
  std::optional<Network> fine;
  nlohmann::json provenance;  // command line, seed, iterations, wall time, final val PSNR
  // Added by the trainer: the occupancy grid evaluation used (and the renderer must use).
  std::optional<OccupancyGrid> grid;
  float alpha_init = 600.f;   // TCL α at initialisation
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
// Encodes n points/directions (n × 3, row-major) into n × n_x (or n × n_d).
MatrixXf encode_batch(const float* p, int n, int L, bool identity);
// Checks every dimension, the α values and the finiteness of the weights; `where` names the
// source in the message.
void validate_network(const Network& net, const PEConfig& pe, const std::string& where);
constexpr int kModelVersion = 1;

// safetensors with __metadata__ (docs/reports.md lists the keys). Loading validates the
// header, every shape against the metadata, finiteness of every weight and the version.
Model load_model(const std::string& path);
void save_model(const std::string& path, const Model& m);

}  // namespace spikenerf::nerf
