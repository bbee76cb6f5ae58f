// Acceptance 2: `tiny` trained on `spheres` at 32×32 for a few hundred iterations learns the
// scene: the loss falls by at least 5× and val PSNR rises above 20 dB. Also checks that the
// metadata PSNR is reproducible from the saved file and that checkpoints resume.
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/error.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/scenes/scene.hpp"
#include "workloads/train/trainer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace spikenerf;

namespace {
std::string tmpdir() {
  const auto d = std::filesystem::temp_directory_path() / ("spikenerf_test_train_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

train::TrainSpec tiny_spec() {
  train::TrainSpec s;
  s.preset = "tiny";
  s.iters = 300;
  s.batch_rays = 1024;
  s.n_coarse = 32;
  s.lr = 1e-2f;  // a 9k-MAC net tolerates a high rate; 300 steps at 5e-4 would not get far
  s.lr_final = 2e-3f;
  s.threads = 2;
  s.eval_views = 8;
  s.progress = false;
  return s;
}
// A few iterations of 128 rays on one thread, no evaluation (the grid tests).
train::TrainSpec short_spec(int iters) {
  auto s = tiny_spec();
  s.iters = iters;
  s.batch_rays = 128;
  s.threads = 1;
  s.eval_views = 0;
  return s;
}
// spheres at res×res written to tmpdir()/name and loaded (train + val).
train::TrainData spheres(const std::string& name, int res, int n_train, int n_val) {
  const std::string dir = tmpdir() + "/" + name;
  dataset::DatasetSpec ds;
  ds.res = res;
  ds.n_train = n_train;
  ds.n_val = n_val;
  ds.n_test = 0;
  dataset::write_dataset(*scenes::make_scene("spheres"), dir, ds);
  return train::load_train_data(dir, 1, false);
}
train::TrainData spheres32(const std::string& name, int n_train, int n_val) { return spheres(name, 32, n_train, n_val); }
}  // namespace

TEST(TrainTiny, SpheresLossFallsFiveTimesAndValPsnrAbove20dB) {
  const auto data = spheres32("spheres32", 100, 8);
  const auto r = train::train(data, tiny_spec());
  EXPECT_GE(r.first_loss / r.last_loss, 5.0) << "loss " << r.first_loss << " -> " << r.last_loss;
  EXPECT_GT(r.val.mean_psnr, 20.0);
  ASSERT_EQ(r.val.psnr.size(), 8u);
  ASSERT_TRUE(r.model.grid.has_value());
  EXPECT_LT(r.model.grid->fraction_occupied(), 0.5) << "the occupancy grid never learned empty space";
  // The stored PSNR is what a fresh evaluation of the saved file gives.
  const std::string p = tmpdir() + "/tiny.safetensors";
  nerf::save_model(p, r.model);
  const auto m = nerf::load_model(p);
  const auto again = train::evaluate(m, data.val, 8, 1);
  EXPECT_NEAR(again.mean_psnr, m.provenance.at("psnr_val").get<double>(), 1e-9);
}

TEST(TrainTiny, ResumeContinuesFromCheckpoint) {
  const auto data = spheres("spheres16", 16, 10, 1);  // one val view: the loader rejects an empty split
  auto s = tiny_spec();
  s.iters = 40;
  s.batch_rays = 128;
  s.grid_warmup = 10;
  s.threads = 1;
  s.eval_views = 0;
  const auto full = train::train(data, s);
  s.checkpoint = tmpdir() + "/ck.safetensors";
  s.checkpoint_every = 20;
  train::train(data, s);  // writes the checkpoint at iteration 20
  auto s2 = s;
  s2.checkpoint.clear();
  s2.resume = s.checkpoint;
  const auto resumed = train::train(data, s2);
  ASSERT_EQ(resumed.history.size(), 20u);
  EXPECT_EQ(resumed.history.front().iter, 21);
  // Same batches, same moments, same grid: the resumed run ends where the full run ended.
  EXPECT_EQ(resumed.model.coarse.rgb.W, full.model.coarse.rgb.W);
  EXPECT_EQ(resumed.model.coarse.alpha, full.model.coarse.alpha);

  // A resumed leg may sample more densely (how the shipped spheres model went from Nc=64 to
  // 128): it trains on, and the model it returns records the new Nc.
  auto s3 = s2;
  s3.n_coarse = 2 * s.n_coarse;
  const auto denser = train::train(data, s3);
  EXPECT_EQ(denser.model.n_coarse, 2 * s.n_coarse);
  ASSERT_EQ(denser.history.size(), 20u);
  EXPECT_NE(denser.model.coarse.rgb.W, full.model.coarse.rgb.W);
  // The preset (the weights' shapes) must still match.
  auto s4 = s2;
  s4.preset = "small";
  EXPECT_THROW(train::train(data, s4), Error);
}

TEST(TrainTiny, QcfsFineTuneFromAFloatModel) {
  // --init a float model, --act qcfs --levels 8: λ starts at the layer percentile, the file
  // says QCFS, its hidden activations are on the staircase, and the fine-tune keeps the scene.
  const auto data = spheres32("spheres32q", 50, 4);
  auto s = tiny_spec();
  s.iters = 200;
  s.eval_views = 4;
  const auto f = train::train(data, s);
  const std::string fp = tmpdir() + "/tiny_float.safetensors";
  nerf::save_model(fp, f.model);
  auto q = tiny_spec();
  q.iters = 100;
  q.eval_views = 4;
  q.lr = 2e-3f;
  q.lr_final = 5e-4f;
  q.grid_warmup = 0;
  q.init = fp;
  q.act = "qcfs";
  q.levels = 8;
  const auto r = train::train(data, q);
  const std::string qp = tmpdir() + "/tiny_qcfs.safetensors";
  nerf::save_model(qp, r.model);
  const auto m = nerf::load_model(qp);
  ASSERT_EQ(m.coarse.cfg.levels, 8);
  ASSERT_TRUE(m.provenance.contains("lambda_init"));
  const auto lam0 = m.provenance.at("lambda_init").at("coarse").get<std::vector<float>>();
  ASSERT_EQ(lam0.size(), m.coarse.alpha.size());
  for (size_t l = 0; l < lam0.size(); ++l) {
    EXPECT_LT(lam0[l], 0.5f * f.model.coarse.alpha[l]) << "λ_" << l << " was not re-initialised from activations";
    EXPECT_NE(m.coarse.alpha[l], lam0[l]) << "λ_" << l << " did not train";
  }
  // Hidden outputs are multiples of λ/L.
  nerf::MatrixXf gx = nerf::MatrixXf::Random(64, m.coarse.n_x()), gd = nerf::MatrixXf::Random(64, m.coarse.n_d());
  std::vector<nerf::MatrixXf> h;
  nerf::forward(m.coarse, gx, gd, &h);
  for (size_t l = 0; l < h.size(); ++l)
    for (Eigen::Index i = 0; i < h[l].size(); ++i) {
      const double k = h[l].data()[i] / (m.coarse.alpha[l] / 8.0);
      ASSERT_NEAR(k, std::round(k), 1e-3) << "layer " << l;
    }
  EXPECT_GT(r.val.mean_psnr, f.val.mean_psnr - 3.0) << "float " << f.val.mean_psnr << " dB, QCFS " << r.val.mean_psnr;
  EXPECT_EQ(m.provenance.at("init_from").get<std::string>(), fp);
}

TEST(TrainTiny, GridFromAndSigmaBiasInit) {
  const auto data = spheres("spheres16g", 16, 10, 1);
  auto s = short_spec(4);
  s.grid_warmup = 100;  // never reached: the prior grid is used throughout
  // A prior whose occupied cells are the half x < 0 of the AABB: every ray still samples, but
  // fewer points than Nc; an empty prior leaves no sample at all.
  const auto base = train::train(data, s);
  for (const bool empty : {false, true}) {
    nerf::Model pm = base.model;
    pm.grid = nerf::OccupancyGrid(s.grid_res, {-s.aabb, -s.aabb, -s.aabb}, {s.aabb, s.aabb, s.aabb}, false);
    if (!empty)
      for (size_t c = 0; c < pm.grid->n_cells() / 2; ++c) pm.grid->occ[c] = 1;
    const std::string p = tmpdir() + (empty ? "/prior_empty.safetensors" : "/prior_half.safetensors");
    nerf::save_model(p, pm);
    auto g = s;
    g.grid_from = p;
    const auto r = train::train(data, g);
    ASSERT_TRUE(r.model.grid.has_value());
    EXPECT_EQ(r.model.grid->occ, pm.grid->occ) << "the file must store the grid its training sampled with";
    for (const auto& h : r.history) {
      if (empty) {
        EXPECT_EQ(h.samples_per_ray, 0.0) << "iteration " << h.iter;
      } else {
        EXPECT_GT(h.samples_per_ray, 1.0) << "iteration " << h.iter;
        EXPECT_LT(h.samples_per_ray, 0.9 * s.n_coarse) << "iteration " << h.iter << ": the prior grid was not used";
        EXPECT_DOUBLE_EQ(h.occupied, 0.5) << "iteration " << h.iter << ": the progress line reports another grid";
      }
    }
  }
  auto bad = s;
  bad.grid_from = tmpdir() + "/prior_half.safetensors";
  bad.grid_res = 32;
  EXPECT_THROW(train::train(data, bad), Error);

  // --sigma-bias-init sets the density bias of a new model; a bias that leaves raw σ < 0 at every
  // sample gives no gradient anywhere, and the trainer says so instead of training a dead net.
  auto b = s;
  b.lr = b.lr_final = 1e-7f;
  b.sigma_bias_init = 0.25f;
  const auto rb = train::train(data, b);
  EXPECT_NEAR(rb.model.coarse.sigma.b[0], 0.25f, 1e-5f);
  b.sigma_bias_init = -50.f;
  EXPECT_THROW(train::train(data, b), Error);
}

TEST(UnfoldFeature, KeepsTheFunctionAndClipsTheFeatureLayer) {
  // A folded (linear feature) tiny network, unfolded into a ReLU + TCL feature layer: every
  // output is unchanged on the samples it saw, the feature layer gets its own α, and the
  // offsets are not trivial (some linear features were negative, so a plain ReLU would change it).
  const nerf::PEConfig pe;
  auto net = nerf::make_network(nerf::preset("tiny"), pe, 600.f, 21);
  ASSERT_FALSE(net.cfg.relu_feature);
  const int n = 64;
  std::vector<float> x, d;
  for (int s = 0; s < n; ++s)
    for (int k = 0; k < 3; ++k) {
      x.push_back(std::sin(0.37f * static_cast<float>(3 * s + k)));
      d.push_back(std::cos(0.53f * static_cast<float>(3 * s + k)));
    }
  const auto gx = nerf::encode_batch(x.data(), n, pe.lx, pe.identity);
  const auto gd = nerf::encode_batch(d.data(), n, pe.ld, pe.identity);
  const auto before = nerf::forward(net, gx, gd);
  const size_t n_alpha = net.alpha.size();
  const auto info = train::unfold_feature(net, gx, gd);
  EXPECT_TRUE(net.cfg.relu_feature);
  ASSERT_EQ(net.alpha.size(), n_alpha + 1);
  EXPECT_GT(info["offset_max"].get<double>(), 0.01);
  std::vector<nerf::MatrixXf> hidden;
  const auto after = nerf::forward(net, gx, gd, &hidden);
  EXPECT_LT((after - before).cwiseAbs().maxCoeff(), 1e-4f);
  const auto& feat = hidden.at(net.trunk.size());
  EXPECT_GE(feat.minCoeff(), 0.f);
  EXPECT_LE(feat.maxCoeff(), net.alpha[net.trunk.size()]);
  EXPECT_THROW(train::unfold_feature(net, gx, gd), Error);  // already unfolded
}

// After --grid-warmup the estimator takes over from a --grid-from prior; it must not mark a cell
// the prior leaves empty, where the model never had a sample. Here the σ bias is so high that
// the density is > threshold at every point, so without the bound the first refresh floods the
// grid (the vanilla lego leg of issue 17 diverged this way: samples per ray 3 -> 43).
TEST(TrainTiny, GridFromBoundsTheEstimatedGrid) {
  const auto data = spheres("spheres16b", 16, 10, 1);
  auto s = short_spec(6);
  s.lr = s.lr_final = 1e-7f;  // the weights stay where they start
  s.sigma_bias_init = 50.f;
  s.grid_warmup = 2;
  s.grid_every = 1;
  s.grid_res = 16;
  const auto base = train::train(data, s);
  nerf::Model pm = base.model;
  pm.grid = nerf::OccupancyGrid(s.grid_res, {-s.aabb, -s.aabb, -s.aabb}, {s.aabb, s.aabb, s.aabb}, false);
  for (size_t c = 0; c < pm.grid->n_cells() / 2; ++c) pm.grid->occ[c] = 1;
  const std::string p = tmpdir() + "/prior_bound.safetensors";
  nerf::save_model(p, pm);
  for (const int dilate : {0, 2}) {
    auto g = s;
    g.grid_from = p;
    g.grid_dilate = dilate;
    const auto r = train::train(data, g);
    ASSERT_EQ(r.history.size(), 6u);
    for (const auto& h : r.history) EXPECT_LE(h.occupied, 0.5) << "dilate " << dilate << " iteration " << h.iter;
    // σ > threshold everywhere: every cell of the prior stays occupied, none outside it.
    ASSERT_TRUE(r.model.grid.has_value());
    EXPECT_EQ(r.model.grid->occ, pm.grid->occ) << "dilate " << dilate;
  }
}
