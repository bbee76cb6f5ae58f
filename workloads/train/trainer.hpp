#pragma once
// The NeRF trainer: random ray batches over every training view, stratified coarse samples
// (plus hierarchical fine samples when n_fine > 0), an occupancy grid that skips empty space,
// the hand-derived backward of loss.hpp, Adam with an exponentially decaying learning rate,
// and TCL α with L2 regularisation. Work is split over threads by rays; each thread owns its
// gradient buffers and they are summed once per step.
#include "workloads/dataset/dataset.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/nerf/occupancy.hpp"

#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace spikenerf::train {

struct TrainSpec {
  std::string preset = "small";
  int iters = 5000;
  uint64_t seed = 0;
  int batch_rays = 1024;
  int n_coarse = 64, n_fine = 0;
  float lr = 5e-4f, lr_final = 5e-5f;  // exponential decay from lr to lr_final over `iters`
  float adam_b1 = 0.9f, adam_b2 = 0.999f, adam_eps = 1e-7f;
  float alpha_init = 600.f;  // TCL α at start (600 synthetic, 100 real, as the paper)
  float alpha_reg = 0.1f;    // L2 on α
  // A new model: ReLU (+TCL/QCFS) on the feature layer. With --init of a folded model (linear
  // feature layer): unfold it first (unfold_feature below), so that the function is unchanged.
  bool relu_feature = false;
  // Hidden activation: "" keeps the init/resumed model's (ReLU + TCL for a new model), "relu"
  // (ReLU + TCL), "qcfs" with `levels` L: λ_l = the layer's α, trained; when a network gets
  // QCFS for the first time its λ_l start at the `lambda_init_pct` percentile of the layer's
  // positive activations on `lambda_init_rays` training rays (the model's own samples).
  std::string act;
  int levels = 0;
  double lambda_init_pct = 99.9;
  int lambda_init_rays = 256;
  // Tandem learning (snn_forward.hpp): tandem_T > 0 runs every training forward as the
  // converted SNN at T = tandem_T (QCFS models only) and backpropagates the QCFS straight-through
  // gradient at the SNN's activations. `coding` (deterministic | poisson) and `input_layer`
  // (spiking | direct) are convert's; the identity inputs' λ_g come from the init samples
  // (lambda_init_rays) as calibrate computes them.
  int tandem_T = 0;
  std::string coding = "deterministic";
  std::string input_layer = "spiking";
  std::string neuron = "if";  // if | signed (convert --neuron), recorded as provenance.tandem.neuron
  // With tandem_T: also add the QCFS ANN's own loss with this weight (the gradients of both
  // forwards are summed), so that the ANN stays close to the SNN it converts to; 0: SNN only.
  float tandem_ann_weight = 0.f;
  // Fine-tuning: start from this model's weights and grid (fresh Adam, iteration 0).
  std::string init;
  int pe_lx = 10, pe_ld = 4;
  int threads = 2;
  // occupancy grid
  bool use_grid = true;
  int grid_res = 64;
  float aabb = 1.5f;        // the grid covers [-aabb, aabb]³
  int grid_warmup = 64;     // iterations with every cell occupied
  int grid_every = 16;      // refresh a chunk of cells this often
  int grid_chunks = 16;     // a full refresh takes this many updates
  float grid_decay = 0.7f;
  float grid_threshold = 0.01f;  // on σ·δ_ref, δ_ref = (far-near)/n_coarse
  int grid_dilate = 0;      // the binary grid is dilated by this many cells (OccupancyEstimator::dilate)
  // A model file whose occupancy grid (same res and AABB) is used instead of "every cell
  // occupied" for the first `grid_warmup` iterations, and bounds the estimated grid after them
  // (a cell it marks empty stays empty: the model never sampled there); empty: none.
  std::string grid_from;
  // A new model's σ output bias; NaN keeps the PyTorch-style init of make_network. A deep net
  // (the vanilla preset, seed 0) can start with raw σ < 0 at every point: σ = max(0, raw) then
  // has no gradient anywhere and the net never learns (the trainer stops with an error).
  float sigma_bias_init = std::numeric_limits<float>::quiet_NaN();
  // checkpoints
  std::string checkpoint;   // path; empty: none
  int checkpoint_every = 1000;
  std::string resume;       // checkpoint to continue from
  // evaluation at the end
  int eval_views = -1;      // first N views of val (and test, if present); -1: all
  bool eval_test = true;
  bool progress = true;
  std::string command_line;
};

struct TrainData {
  dataset::Dataset train, val, test;
  bool has_val = false, has_test = false;
  std::string dir;
  int downscale = 1;
};
TrainData load_train_data(const std::string& dir, int downscale, bool want_test);

struct IterStats {
  int iter = 0;
  double loss = 0;  // photometric MSE (fine if present, else coarse)
  double psnr = 0;
  double samples_per_ray = 0;
  double occupied = 1;
  double lr = 0;
};

struct EvalResult {
  std::vector<double> psnr;  // per view
  double mean_psnr = 0;
  std::vector<double> ssim;
  double mean_ssim = 0;
  double wall_s = 0;
};
// The evaluation procedure of workloads/nerf/render.hpp over the first `n_views` views
// (all if < 0), multi-threaded over views.
EvalResult evaluate(const nerf::Model& m, const dataset::Dataset& d, int n_views, int threads,
                    std::vector<Image>* renders = nullptr);

struct TrainResult {
  nerf::Model model;
  std::vector<IterStats> history;  // every logged step
  double first_loss = 0, last_loss = 0;
  double wall_s = 0;
  uint64_t samples = 0;      // network samples processed (forward + backward)
  double flops = 0;          // 6 × MACs per sample × samples (forward 2, backward 4)
  EvalResult val, test;
};

// Unfolds a network's linear feature layer into a clipped one (cfg.relu_feature), keeping its
// function on the samples (gx, gd): per feature neuron j an offset c_j = max(0, −min_s f_j(s))
// (f the linear feature of sample s) moves every seen value to ≥ 0, feature.b += c and
// view.b −= W_vf·c take it back out, and the new α (TCL clip) is the largest offset feature seen,
// so ReLU + TCL pass every seen value unchanged. Needs cfg.levels == 0 (a float network).
// Returns {offset_mean, offset_max, alpha}.
nlohmann::json unfold_feature(nerf::Network& net, const nerf::MatrixXf& gx, const nerf::MatrixXf& gd);

// Trains and evaluates. `on_iter` (optional) sees every step's stats.
TrainResult train(const TrainData& data, const TrainSpec& spec,
                  const std::function<void(const IterStats&)>& on_iter = {});

}  // namespace spikenerf::train
