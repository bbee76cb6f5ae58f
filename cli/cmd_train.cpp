// `spikenerf train`: train a NeRF (coarse, optionally fine) on a nerf_synthetic dataset with
// the C++ trainer (workloads/train) and write the model file (workloads/nerf/model.hpp).
#include "cli/registry.hpp"
#include "workloads/io/error.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/train/trainer.hpp"

#include <fmt/core.h>

#include <memory>
#include <string>

namespace spikenerf::cli {
namespace {

Registrar reg("train", "train a NeRF MLP (with TCL and an occupancy grid) and write model.safetensors", [](CLI::App& sub) {
  auto sp = std::make_shared<train::TrainSpec>();
  auto data = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto downscale = std::make_shared<int>(1);
  auto no_grid = std::make_shared<bool>(false);
  auto quiet = std::make_shared<bool>(false);
  auto cmd = std::make_shared<std::string>();
  std::string presets;
  for (const auto& p : nerf::preset_names()) presets += (presets.empty() ? "" : ", ") + p;
  sub.add_option("--data", *data, "dataset folder (nerf_synthetic layout)")->required();
  sub.add_option("--preset", sp->preset, "network preset: " + presets)->capture_default_str();
  sub.add_option("--out", *out, "model file to write (.safetensors)")->required();
  sub.add_option("--iters", sp->iters, "training iterations")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--seed", sp->seed, "seed (weights, ray batches, jitter)")->capture_default_str();
  sub.add_option("--batch-rays", sp->batch_rays, "rays per iteration")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--n-coarse", sp->n_coarse, "coarse samples per ray (Nc)")->capture_default_str()->check(CLI::Range(3, 4096));
  sub.add_option("--n-fine", sp->n_fine, "fine samples per ray (Nf, 0 = coarse only)")->capture_default_str()->check(CLI::Range(0, 4096));
  sub.add_option("--downscale", *downscale, "image downscale factor (area filter)")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--lr", sp->lr, "initial learning rate (Adam)")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--lr-final", sp->lr_final, "learning rate at the last iteration (exponential decay)")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--threads", sp->threads, "worker threads")->capture_default_str()->check(CLI::Range(1, 256));
  sub.add_option("--resume", sp->resume, "continue from this checkpoint (and CKPT.opt)");
  sub.add_option("--checkpoint", sp->checkpoint, "write a checkpoint here every --checkpoint-every iterations");
  sub.add_option("--checkpoint-every", sp->checkpoint_every, "iterations between checkpoints")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--alpha-init", sp->alpha_init, "initial TCL clip value α (600 synthetic, 100 real)")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--alpha-reg", sp->alpha_reg, "L2 regularisation weight on α")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub.add_flag("--relu-feature", sp->relu_feature, "ReLU (+TCL, or QCFS with --act qcfs) on the feature layer, so every hidden layer is clipped; with --init of a folded model the linear feature layer is unfolded first (same function on the init samples)");
  sub.add_option("--act", sp->act, "hidden activation: relu (ReLU + TCL) or qcfs (quantisation-clip-floor-shift with --levels; default: the --init/--resume model's, relu for a new model)")
      ->check(CLI::IsMember({"relu", "qcfs"}));
  sub.add_option("--levels", sp->levels, "QCFS levels L (with --act qcfs): h = (λ/L)·clip(floor(z·L/λ + ½), 0, L)")->check(CLI::Range(1, nerf::kMaxLevels));
  sub.add_option("--lambda-init-pct", sp->lambda_init_pct, "QCFS λ starts at this percentile of the layer's positive activations")
      ->capture_default_str()->check(CLI::Range(1.0, 100.0));
  sub.add_option("--lambda-init-rays", sp->lambda_init_rays, "training rays whose samples set the QCFS λ start and the --relu-feature unfold offsets")
      ->capture_default_str()->check(CLI::Range(1, 1 << 20));
  sub.add_option("--tandem-T", sp->tandem_T, "tandem learning (QCFS models): every training forward runs the converted SNN for T steps (convert's IF dynamics, thresholds λ_l, + V_th/(2T) shift), the backward is the QCFS straight-through gradient at the SNN's activations; 0: off")
      ->capture_default_str()->check(CLI::Range(0, 65535));
  sub.add_option("--coding", sp->coding, "with --tandem-T: input coding of the SNN forward, deterministic or poisson (as convert --coding)")
      ->capture_default_str()->check(CLI::IsMember({"deterministic", "poisson"}));
  sub.add_option("--input-layer", sp->input_layer, "with --tandem-T: spiking (encoder spikes) or direct (analog first layer), as convert --input-layer")
      ->capture_default_str()->check(CLI::IsMember({"spiking", "direct"}));
  sub.add_option("--neuron", sp->neuron, "with --tandem-T: if (paper) or signed (IF that may fire -1 to take back a spike), as convert --neuron; recorded, so convert picks it up")
      ->capture_default_str()->check(CLI::IsMember({"if", "signed"}));
  sub.add_option("--tandem-ann-weight", sp->tandem_ann_weight, "with --tandem-T: add the QCFS ANN's own loss with this weight (0: the SNN's loss only)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub.add_option("--init", sp->init, "fine-tune: start from this model's weights and occupancy grid (fresh optimiser, iteration 0)");
  sub.add_option("--grid-res", sp->grid_res, "occupancy grid cells per axis")->capture_default_str()->check(CLI::Range(1, 512));
  sub.add_option("--aabb", sp->aabb, "occupancy grid covers [-A, A]^3")->capture_default_str()->check(CLI::PositiveNumber);
  sub.add_option("--grid-warmup", sp->grid_warmup, "iterations before the grid starts skipping")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub.add_option("--grid-dilate", sp->grid_dilate, "dilate the occupancy grid by this many cells (keeps sub-cell structures sampled)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub.add_option("--grid-from", sp->grid_from, "use this model's occupancy grid (same res and AABB) instead of all cells until --grid-warmup; after it, the estimated grid stays inside this one");
  auto* sbias = sub.add_option("--sigma-bias-init", sp->sigma_bias_init, "initial bias of a new model's density output (default: the PyTorch-style init)");
  sub.add_flag("--no-grid", *no_grid, "do not use an occupancy grid");
  sub.add_option("--eval-views", sp->eval_views, "evaluate on the first N val/test views (-1: all)")->capture_default_str();
  sub.add_flag("--quiet", *quiet, "no progress bar");
  return [=]() -> int {
    train::TrainSpec s = *sp;
    s.use_grid = !*no_grid;
    s.progress = !*quiet;
    std::string cl = "spikenerf train";
    cl += " --data " + *data + " --preset " + s.preset + " --out " + *out;
    cl += fmt::format(" --iters {} --seed {} --batch-rays {} --n-coarse {} --n-fine {} --downscale {} --lr {} --lr-final {} --threads {}",
                      s.iters, s.seed, s.batch_rays, s.n_coarse, s.n_fine, *downscale, s.lr, s.lr_final, s.threads);
    cl += fmt::format(" --alpha-init {} --alpha-reg {} --grid-res {} --aabb {} --grid-warmup {} --eval-views {}",
                      s.alpha_init, s.alpha_reg, s.grid_res, s.aabb, s.grid_warmup, s.eval_views);
    if (s.grid_dilate > 0) cl += fmt::format(" --grid-dilate {}", s.grid_dilate);
    if (!s.grid_from.empty()) cl += " --grid-from " + s.grid_from;
    if (sbias->count() > 0) cl += fmt::format(" --sigma-bias-init {}", s.sigma_bias_init);
    if (s.relu_feature) cl += " --relu-feature";
    if (!s.use_grid) cl += " --no-grid";
    if (!s.resume.empty()) cl += " --resume " + s.resume;
    if (!s.init.empty()) cl += " --init " + s.init;
    if (!s.act.empty()) cl += " --act " + s.act;
    if (s.act == "qcfs") cl += fmt::format(" --levels {} --lambda-init-pct {}", s.levels, s.lambda_init_pct);
    if (s.lambda_init_rays != train::TrainSpec{}.lambda_init_rays) cl += fmt::format(" --lambda-init-rays {}", s.lambda_init_rays);
    if (s.tandem_T > 0)
      cl += fmt::format(" --tandem-T {} --coding {} --input-layer {} --neuron {} --tandem-ann-weight {}", s.tandem_T,
                        s.coding, s.input_layer, s.neuron, s.tandem_ann_weight);
    s.command_line = cl;
    const auto data_ = train::load_train_data(*data, *downscale, s.eval_test);
    const auto r = train::train(data_, s);
    nerf::save_model(*out, r.model);
    fmt::print("trained {} ({} MAC/sample{}) on {} ({} views {}x{}): {} iters, loss {:.3g} -> {:.3g}, {:.1f} s, "
               "{:.3g} samples/s, {:.2f} GFLOP/s\n",
               s.preset, nerf::macs_per_sample(r.model.coarse), r.model.fine ? " per net" : "", *data,
               data_.train.size(), data_.train.width(), data_.train.height(), s.iters, r.first_loss, r.last_loss,
               r.model.provenance.value("train_wall_s", 0.0), r.samples / r.model.provenance.value("train_wall_s", 1.0),
               r.flops / r.model.provenance.value("train_wall_s", 1.0) / 1e9);
    if (data_.has_val) fmt::print("val: {} views, PSNR {:.3f} dB, SSIM {:.4f}\n", r.val.psnr.size(), r.val.mean_psnr, r.val.mean_ssim);
    if (data_.has_test) fmt::print("test: {} views, PSNR {:.3f} dB, SSIM {:.4f}\n", r.test.psnr.size(), r.test.mean_psnr, r.test.mean_ssim);
    fmt::print("wrote {}\n", *out);
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
