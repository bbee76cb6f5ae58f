#include "workloads/train/trainer.hpp"

#include "workloads/io/error.hpp"
#include "workloads/io/safetensors.hpp"
#include "workloads/nerf/mlp.hpp"
#include "workloads/nerf/render.hpp"
#include "workloads/nerf/volrend.hpp"
#include "workloads/train/loss.hpp"
#include "workloads/train/snn_forward.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

namespace spikenerf::train {
namespace {

using nerf::MatrixXf;
using nerf::Network;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <typename F>
void parallel_for(int threads, int n, const F& f) {
  threads = std::max(1, std::min(threads, n));
  if (threads == 1) {
    f(0, 0, n);
    return;
  }
  std::vector<std::thread> ts;
  std::exception_ptr err;
  std::mutex mu;
  for (int t = 0; t < threads; ++t) {
    const int a = static_cast<int>(static_cast<int64_t>(n) * t / threads);
    const int b = static_cast<int>(static_cast<int64_t>(n) * (t + 1) / threads);
    ts.emplace_back([&, t, a, b] {
      try {
        f(t, a, b);
      } catch (...) {
        std::lock_guard<std::mutex> lk(mu);
        if (!err) err = std::current_exception();
      }
    });
  }
  for (auto& t : ts) t.join();
  if (err) std::rethrow_exception(err);
}

// Useful FLOPs of one training sample: forward 2·M, weight gradients 2·M, and input
// gradients 2·(M − the parts whose input is γ(x) or γ(d), which need none).
double train_flops_per_sample(const Network& n) {
  const double M = static_cast<double>(nerf::macs_per_sample(n));
  double no_dx = static_cast<double>(n.trunk[0].in()) * n.trunk[0].out();
  if (n.cfg.d2 > 0) no_dx += static_cast<double>(n.n_x()) * n.trunk[static_cast<size_t>(n.cfg.d1)].out();
  no_dx += static_cast<double>(n.n_d()) * n.view.out();
  return 2 * M + 2 * M + 2 * (M - no_dx);
}

struct Adam {
  Network m, v;
  std::vector<float> ma, va;
  explicit Adam(const Network& n) : m(nerf::zeros_like(n)), v(nerf::zeros_like(n)) {
    ma.assign(n.alpha.size(), 0.f);
    va.assign(n.alpha.size(), 0.f);
  }
};

void adam_step(Network& p, const Network& g, const std::vector<float>& ga, Adam& s, const TrainSpec& sp, float lr,
               int t) {
  const float b1 = sp.adam_b1, b2 = sp.adam_b2;
  const float c1 = 1.f - std::pow(b1, static_cast<float>(t)), c2 = 1.f - std::pow(b2, static_cast<float>(t));
  const float step = lr * std::sqrt(c2) / c1;
  const float eps = sp.adam_eps * std::sqrt(c2);
  auto upd = [&](float* x, const float* gr, float* m, float* v, Eigen::Index n) {
    for (Eigen::Index i = 0; i < n; ++i) {
      m[i] = b1 * m[i] + (1 - b1) * gr[i];
      v[i] = b2 * v[i] + (1 - b2) * gr[i] * gr[i];
      x[i] -= step * m[i] / (std::sqrt(v[i]) + eps);
    }
  };
  auto pl = p.layers();
  auto gl = g.layers();
  auto ml = s.m.layers();
  auto vl = s.v.layers();
  for (size_t i = 0; i < pl.size(); ++i) {
    upd(pl[i]->W.data(), gl[i]->W.data(), ml[i]->W.data(), vl[i]->W.data(), pl[i]->W.size());
    upd(pl[i]->b.data(), gl[i]->b.data(), ml[i]->b.data(), vl[i]->b.data(), pl[i]->b.size());
  }
  upd(p.alpha.data(), ga.data(), s.ma.data(), s.va.data(), static_cast<Eigen::Index>(p.alpha.size()));
  for (auto& a : p.alpha) a = std::max(a, 1e-3f);  // α is a clip level: keep it positive
}

void add_into(Network& acc, const Network& g) {
  auto a = acc.layers();
  auto b = g.layers();
  for (size_t i = 0; i < a.size(); ++i) {
    a[i]->W += b[i]->W;
    a[i]->b += b[i]->b;
  }
  for (size_t i = 0; i < acc.alpha.size(); ++i) acc.alpha[i] += g.alpha[i];
}

void set_zero(Network& g) {
  for (auto* d : g.layers()) {
    d->W.setZero();
    d->b.setZero();
  }
  std::fill(g.alpha.begin(), g.alpha.end(), 0.f);
}

struct Work {
  nerf::SampleSet sc, sf;
  MatrixXf gx, gd;
  LossWork<float> lw, lw_ann;
  Network gc, gf;
  std::vector<float> tc, tf, wdense, wc;
  std::vector<float> o, d, gt;
  double loss_c = 0, loss_f = 0;
  uint64_t samples_c = 0, samples_f = 0;
};

// ---- checkpoints: the model file plus `<ckpt>.opt` with Adam moments and the grid state ----

namespace st = safetensors;

void put_moments(st::File& f, const std::string& pre, const Network& n, const std::vector<float>& a) {
  auto l = n.layers();
  for (size_t i = 0; i < l.size(); ++i) {
    f.tensors[fmt::format("{}.{}.W", pre, i)] = st::Tensor::from_f32(
        {l[i]->W.rows(), l[i]->W.cols()}, std::vector<float>(l[i]->W.data(), l[i]->W.data() + l[i]->W.size()));
    f.tensors[fmt::format("{}.{}.b", pre, i)] =
        st::Tensor::from_f32({l[i]->b.size()}, std::vector<float>(l[i]->b.data(), l[i]->b.data() + l[i]->b.size()));
  }
  f.tensors[pre + ".alpha"] = st::Tensor::from_f32({static_cast<int64_t>(a.size())}, a);
}

void get_moments(const st::File& f, const std::string& pre, Network& n, std::vector<float>& a, const std::string& path) {
  auto l = n.layers();
  auto load = [&](const std::string& name, float* dst, Eigen::Index size) {
    const auto v = f.at(name, path).as_f32(name);
    if (static_cast<Eigen::Index>(v.size()) != size)
      fail("{}: tensor {} has {} values, expected {} (checkpoint of another architecture?)", path, name, v.size(), size);
    std::copy(v.begin(), v.end(), dst);
  };
  for (size_t i = 0; i < l.size(); ++i) {
    load(fmt::format("{}.{}.W", pre, i), l[i]->W.data(), l[i]->W.size());
    load(fmt::format("{}.{}.b", pre, i), l[i]->b.data(), l[i]->b.size());
  }
  load(pre + ".alpha", a.data(), static_cast<Eigen::Index>(a.size()));
}

// The encoded evaluation samples (midpoints, occupancy grid `g`) of `lambda_init_rays` training
// rays picked by the counter-based hash: what the λ start and the feature unfold look at.
void init_samples(const nerf::Model& m, const std::vector<float>& all_o, const std::vector<float>& all_d,
                  const TrainSpec& sp, const nerf::OccupancyGrid* g, MatrixXf& gx, MatrixXf& gd) {
  const uint64_t n_pix = all_o.size() / 3;
  nerf::SampleSet s;
  std::vector<float> o, d, t(static_cast<size_t>(m.n_coarse));
  for (int r = 0; r < sp.lambda_init_rays; ++r) {
    const uint64_t px = nerf::splitmix64(sp.seed * 0x51ed270b27a1ull ^ nerf::splitmix64(static_cast<uint64_t>(r))) % n_pix;
    o.insert(o.end(), all_o.begin() + static_cast<std::ptrdiff_t>(3 * px), all_o.begin() + static_cast<std::ptrdiff_t>(3 * px + 3));
    d.insert(d.end(), all_d.begin() + static_cast<std::ptrdiff_t>(3 * px), all_d.begin() + static_cast<std::ptrdiff_t>(3 * px + 3));
  }
  for (int r = 0; r < sp.lambda_init_rays; ++r) {
    nerf::coarse_t(m.near, m.far, m.n_coarse, false, sp.seed, static_cast<uint64_t>(r), t.data());
    nerf::append_ray(s, &o[3 * static_cast<size_t>(r)], &d[3 * static_cast<size_t>(r)], t.data(), m.n_coarse, m.near,
                     m.far, g);
  }
  if (s.size() == 0) fail("train: --init: no sample of {} rays reaches the network", sp.lambda_init_rays);
  nerf::encode_samples(s, o.data(), d.data(), m.pe, gx, gd);
}

// The QCFS λ of every clipped layer of every network of `m`, from its current weights: the
// `lambda_init_pct` percentile of the layer's positive activations on the init samples.
// Sets α = λ and returns {coarse: [...], fine: [...]}.
nlohmann::json init_qcfs_lambda(nerf::Model& m, const MatrixXf& gx, const MatrixXf& gd, const TrainSpec& sp) {
  nlohmann::json out;
  auto one = [&](Network& net, const char* name) {
    std::vector<MatrixXf> h;
    nerf::forward(net, gx, gd, &h);
    std::vector<float> lam;
    for (size_t l = 0; l < h.size(); ++l) {
      std::vector<float> pos;
      for (Eigen::Index i = 0; i < h[l].size(); ++i)
        if (h[l].data()[i] > 0) pos.push_back(h[l].data()[i]);
      float v = 1.f;  // a layer that never activates
      if (!pos.empty()) {
        const size_t k = std::min(pos.size() - 1, static_cast<size_t>(sp.lambda_init_pct / 100.0 * static_cast<double>(pos.size())));
        std::nth_element(pos.begin(), pos.begin() + static_cast<std::ptrdiff_t>(k), pos.end());
        v = std::max(pos[k], 1e-3f);
      }
      net.alpha[l] = v;
      lam.push_back(v);
    }
    out[name] = lam;
  };
  one(m.coarse, "coarse");
  if (m.fine) one(*m.fine, "fine");
  out["percentile"] = sp.lambda_init_pct;
  out["rays"] = sp.lambda_init_rays;
  out["samples"] = gx.rows();
  return out;
}

}  // namespace

nlohmann::json unfold_feature(Network& net, const MatrixXf& gx, const MatrixXf& gd) {
  if (net.cfg.relu_feature) fail("unfold_feature: the feature layer is already clipped");
  if (net.cfg.levels != 0) fail("unfold_feature: needs a float (ReLU + TCL) network, not QCFS L = {}", net.cfg.levels);
  if (gx.rows() == 0) fail("unfold_feature: no samples");
  nerf::MlpCache<float> c;
  nerf::mlp_forward(net, gx, gd, c);
  const MatrixXf& f = c.feature;  // n × W, linear
  const Eigen::Index W = f.cols();
  Eigen::VectorXf off(W);
  for (Eigen::Index j = 0; j < W; ++j) off[j] = std::max(0.f, -f.col(j).minCoeff());
  float alpha = 1e-3f;
  for (Eigen::Index j = 0; j < W; ++j) alpha = std::max(alpha, f.col(j).maxCoeff() + off[j]);
  net.feature.b += off;
  net.view.b -= net.view.W.leftCols(W) * off;
  net.cfg.relu_feature = true;
  net.alpha.insert(net.alpha.begin() + static_cast<std::ptrdiff_t>(net.trunk.size()), alpha);
  return {{"offset_mean", off.mean()}, {"offset_max", off.maxCoeff()}, {"alpha", alpha}};
}

TrainData load_train_data(const std::string& dir, int downscale, bool want_test) {
  TrainData d;
  d.dir = dir;
  d.downscale = downscale;
  d.train = dataset::load_dataset(dir, "train", downscale);
  namespace fs = std::filesystem;
  if (fs::exists(fs::path(dir) / "transforms_val.json")) {
    d.val = dataset::load_dataset(dir, "val", downscale);
    d.has_val = true;
  }
  if (want_test && fs::exists(fs::path(dir) / "transforms_test.json")) {
    d.test = dataset::load_dataset(dir, "test", downscale);
    d.has_test = true;
  }
  return d;
}

EvalResult evaluate(const nerf::Model& m, const dataset::Dataset& d, int n_views, int threads,
                    std::vector<Image>* renders) {
  const auto t0 = Clock::now();
  const int nv = n_views < 0 ? static_cast<int>(d.size()) : std::min<int>(n_views, static_cast<int>(d.size()));
  EvalResult r;
  r.psnr.assign(static_cast<size_t>(nv), 0);
  r.ssim.assign(static_cast<size_t>(nv), 0);
  if (renders) renders->assign(static_cast<size_t>(nv), Image());
  const auto eval = nerf::ann_eval(m);
  std::atomic<int> next{0};
  parallel_for(threads, threads, [&](int, int, int) {
    for (int v = next++; v < nv; v = next++) {
      const auto rays = dataset::get_rays(d.cams[static_cast<size_t>(v)]);
      Image img(d.width(), d.height(), 3);
      nerf::render_rays(m, rays.o.data(), rays.d.data(), static_cast<int>(rays.size()), img.pixels.data(), eval);
      r.psnr[static_cast<size_t>(v)] = psnr(img, d.images[static_cast<size_t>(v)]);
      r.ssim[static_cast<size_t>(v)] = ssim(img, d.images[static_cast<size_t>(v)]);
      if (renders) (*renders)[static_cast<size_t>(v)] = std::move(img);
    }
  });
  for (int v = 0; v < nv; ++v) {
    r.mean_psnr += r.psnr[static_cast<size_t>(v)] / nv;
    r.mean_ssim += r.ssim[static_cast<size_t>(v)] / nv;
  }
  r.wall_s = seconds_since(t0);
  return r;
}

TrainResult train(const TrainData& data, const TrainSpec& sp, const std::function<void(const IterStats&)>& on_iter) {
  const auto t0 = Clock::now();
  const auto& ds = data.train;
  if (ds.size() == 0) fail("train: {}: no training views", data.dir);
  if (sp.iters < 1 || sp.batch_rays < 1 || sp.n_coarse < 3 || sp.n_fine < 0 || sp.threads < 1)
    fail("train: iters {}, batch_rays {}, n_coarse {}, n_fine {}, threads {} (expected >= 1, >= 1, >= 3, >= 0, >= 1)",
         sp.iters, sp.batch_rays, sp.n_coarse, sp.n_fine, sp.threads);
  if (sp.n_coarse + sp.n_fine > 4096) fail("train: n_coarse + n_fine = {} (at most 4096)", sp.n_coarse + sp.n_fine);

  // All training rays and colours, flat.
  std::vector<float> all_o, all_d, all_rgb;
  for (size_t v = 0; v < ds.size(); ++v) {
    const auto rays = dataset::get_rays(ds.cams[v]);
    all_o.insert(all_o.end(), rays.o.begin(), rays.o.end());
    all_d.insert(all_d.end(), rays.d.begin(), rays.d.end());
    const auto& img = ds.images[v];
    if (img.channels != 3) fail("train: {}: view {} has {} channels, expected RGB", data.dir, v, img.channels);
    all_rgb.insert(all_rgb.end(), img.pixels.begin(), img.pixels.end());
  }
  const uint64_t n_pix = all_o.size() / 3;

  TrainResult res;
  nerf::Model& m = res.model;
  int start_iter = 0;
  nerf::OccupancyGrid grid0(sp.grid_res, {-sp.aabb, -sp.aabb, -sp.aabb}, {sp.aabb, sp.aabb, sp.aabb}, true);
  nerf::OccupancyEstimator est(grid0, sp.seed ^ 0x6772696400ull);
  est.decay = sp.grid_decay;
  est.threshold = sp.grid_threshold;
  if (sp.grid_dilate < 0 || sp.grid_dilate >= sp.grid_res)
    fail("train: --grid-dilate {} (expected 0 .. grid res - 1 = {})", sp.grid_dilate, sp.grid_res - 1);
  est.dilate = sp.grid_dilate;
  std::optional<nerf::OccupancyGrid> prior;
  if (!sp.grid_from.empty()) {
    const auto pm = nerf::load_model(sp.grid_from);
    if (!pm.grid) fail("train: --grid-from {}: the model has no occupancy grid", sp.grid_from);
    if (pm.grid->res != grid0.res || pm.grid->lo != grid0.lo || pm.grid->hi != grid0.hi)
      fail("train: --grid-from {}: grid {}^3 over [{}, {}] differs from --grid-res {} --aabb {}", sp.grid_from,
           pm.grid->res, pm.grid->lo[0], pm.grid->hi[0], sp.grid_res, sp.aabb);
    prior = *pm.grid;
  }
  if (!sp.resume.empty() && !sp.init.empty()) fail("train: give --resume or --init, not both");
  if (sp.act != "" && sp.act != "relu" && sp.act != "qcfs") fail("train: --act '{}' (expected relu or qcfs)", sp.act);
  if (sp.act == "qcfs" && (sp.levels < 1 || sp.levels > nerf::kMaxLevels))
    fail("train: --act qcfs needs --levels in 1..{} (got {})", nerf::kMaxLevels, sp.levels);
  if (!sp.init.empty()) {
    m = nerf::load_model(sp.init);
    if (m.n_fine != sp.n_fine || m.preset != sp.preset)
      fail("train: --init {}: preset {} n_fine {} differ from the command line ({}, {})", sp.init, m.preset, m.n_fine,
           sp.preset, sp.n_fine);
    m.n_coarse = sp.n_coarse;
    if (m.grid) {
      if (m.grid->res != sp.grid_res) fail("train: --init {}: grid res {} differs from --grid-res {}", sp.init, m.grid->res, sp.grid_res);
      est.grid = *m.grid;
      // The estimator restarts from the init model's grid: a cell is kept while σ·δ_ref of the
      // current weights stays above the threshold (the first refresh is at --grid-warmup).
      std::fill(est.value.begin(), est.value.end(), 0.f);
    }
  } else if (!sp.resume.empty()) {
    m = nerf::load_model(sp.resume);
    if (m.n_fine != sp.n_fine || m.preset != sp.preset)
      fail("train: --resume {}: preset {} n_fine {} differ from the command line ({}, {})", sp.resume, m.preset,
           m.n_fine, sp.preset, sp.n_fine);
    // Nc is a sampling choice, not part of the weights: a resumed leg may sample more densely
    // (the shipped spheres model was fine-tuned from Nc=64 to Nc=128 this way).
    m.n_coarse = sp.n_coarse;
  } else {
    m.preset = sp.preset;
    m.pe.lx = sp.pe_lx;
    m.pe.ld = sp.pe_ld;
    m.near = static_cast<float>(ds.near);
    m.far = static_cast<float>(ds.far);
    m.white_bkgd = true;
    m.n_coarse = sp.n_coarse;
    m.n_fine = sp.n_fine;
    m.alpha_init = sp.alpha_init;
    auto cfg = nerf::preset(sp.preset);
    cfg.relu_feature = sp.relu_feature;
    m.coarse = nerf::make_network(cfg, m.pe, sp.alpha_init, sp.seed);
    if (sp.n_fine > 0) m.fine = nerf::make_network(cfg, m.pe, sp.alpha_init, sp.seed + 1);
    if (!std::isnan(sp.sigma_bias_init)) {
      m.coarse.sigma.b.setConstant(sp.sigma_bias_init);
      if (m.fine) m.fine->sigma.b.setConstant(sp.sigma_bias_init);
    }
  }
  nlohmann::json lambda_init, unfold;
  MatrixXf init_gx, init_gd;
  auto samples = [&]() {
    if (init_gx.rows() == 0) init_samples(m, all_o, all_d, sp, m.grid ? &*m.grid : nullptr, init_gx, init_gd);
  };
  if (!sp.init.empty() && sp.relu_feature && !m.coarse.cfg.relu_feature) {
    if (m.coarse.cfg.levels != 0) fail("train: --init {} --relu-feature: unfolds only a float model (this one is QCFS)", sp.init);
    samples();
    unfold["coarse"] = unfold_feature(m.coarse, init_gx, init_gd);
    if (m.fine) unfold["fine"] = unfold_feature(*m.fine, init_gx, init_gd);
  }
  if (sp.act == "relu" || sp.act == "qcfs") {
    const int want = sp.act == "qcfs" ? sp.levels : 0;
    if (!sp.resume.empty() && m.coarse.cfg.levels != want)
      fail("train: --resume {} has levels {} (--act {} --levels {} asks for {})", sp.resume, m.coarse.cfg.levels, sp.act,
           sp.levels, want);
    if (want > 0 && m.coarse.cfg.levels == 0) {
      samples();
      lambda_init = init_qcfs_lambda(m, init_gx, init_gd, sp);
    }
    m.coarse.cfg.levels = want;
    if (m.fine) m.fine->cfg.levels = want;
  }
  std::optional<SnnForwardSpec> tandem;
  if (sp.tandem_T > 0) {
    if (sp.tandem_T > 65535) fail("train: --tandem-T {} (expected 1..65535)", sp.tandem_T);
    if (m.coarse.cfg.levels <= 0)
      fail("train: --tandem-T needs a QCFS model (--act qcfs --levels L, or an --init/--resume QCFS model)");
    if (sp.coding != "deterministic" && sp.coding != "poisson")
      fail("train: --coding '{}' (expected deterministic or poisson)", sp.coding);
    if (sp.input_layer != "spiking" && sp.input_layer != "direct")
      fail("train: --input-layer '{}' (expected spiking or direct)", sp.input_layer);
    tandem.emplace();
    tandem->T = sp.tandem_T;
    tandem->poisson = sp.coding == "poisson";
    tandem->direct_input = sp.input_layer == "direct";
    if (sp.neuron != "if" && sp.neuron != "signed") fail("train: --neuron '{}' (expected if or signed)", sp.neuron);
    tandem->signed_spikes = sp.neuron == "signed";
    samples();
    input_lambdas(m.pe, init_gx, init_gd, *tandem);
    if (!(sp.tandem_ann_weight >= 0)) fail("train: --tandem-ann-weight {} (expected >= 0)", sp.tandem_ann_weight);
  } else if (sp.coding != "deterministic" || sp.input_layer != "spiking" || sp.neuron != "if" || sp.tandem_ann_weight != 0) {
    fail("train: --coding, --input-layer, --neuron and --tandem-ann-weight shape the tandem forward: they need --tandem-T");
  }
  Adam adam_c(m.coarse);
  std::optional<Adam> adam_f;
  if (m.fine) adam_f.emplace(*m.fine);
  if (!sp.resume.empty()) {
    const std::string op = sp.resume + ".opt";
    const auto f = st::read(op);
    auto it = f.metadata.find("iter");
    if (it == f.metadata.end()) fail("{}: no 'iter' in metadata (not a spikenerf checkpoint?)", op);
    start_iter = std::stoi(it->second);
    get_moments(f, "m.coarse", adam_c.m, adam_c.ma, op);
    get_moments(f, "v.coarse", adam_c.v, adam_c.va, op);
    if (adam_f) {
      get_moments(f, "m.fine", adam_f->m, adam_f->ma, op);
      get_moments(f, "v.fine", adam_f->v, adam_f->va, op);
    }
    if (m.grid) est.grid = *m.grid;
    const auto gv = f.at("grid.value", op).as_f32("grid.value");
    if (gv.size() != est.value.size()) fail("{}: grid.value has {} cells, expected {}", op, gv.size(), est.value.size());
    est.value = gv;
    est.cursor = static_cast<size_t>(std::stoull(f.metadata.at("grid.cursor"))) % est.order.size();
  }

  const int T = sp.threads;
  std::vector<Work> work(static_cast<size_t>(T));
  for (auto& w : work) {
    w.gc = nerf::zeros_like(m.coarse);
    if (m.fine) w.gf = nerf::zeros_like(*m.fine);
    w.tc.resize(static_cast<size_t>(sp.n_coarse));
    w.tf.resize(static_cast<size_t>(sp.n_coarse + sp.n_fine));
    w.wdense.resize(static_cast<size_t>(sp.n_coarse));
  }
  Network gsum_c = nerf::zeros_like(m.coarse);
  std::optional<Network> gsum_f;
  if (m.fine) gsum_f = nerf::zeros_like(*m.fine);
  const float scale = 1.f / (3.f * static_cast<float>(sp.batch_rays));
  const float dref = (m.far - m.near) / static_cast<float>(m.n_coarse);
  const double fl_c = train_flops_per_sample(m.coarse);
  const double fl_f = m.fine ? train_flops_per_sample(*m.fine) : 0.0;

  auto update_grid = [&](int it, bool full) {
    const size_t n = full ? est.grid.n_cells() : (est.grid.n_cells() + sp.grid_chunks - 1) / sp.grid_chunks;
    const auto cells = est.next_cells(n);
    std::vector<float> sd(cells.size());
    parallel_for(T, static_cast<int>(cells.size()), [&](int, int a, int b) {
      const int chunk = 8192;
      std::vector<float> pts;
      for (int c0 = a; c0 < b; c0 += chunk) {
        const int nc = std::min(chunk, b - c0);
        pts.resize(static_cast<size_t>(nc) * 3);
        for (int i = 0; i < nc; ++i) {
          const uint32_t c = cells[static_cast<size_t>(c0 + i)];
          const float u[3] = {nerf::uniform01(sp.seed + static_cast<uint64_t>(it), c, 0),
                              nerf::uniform01(sp.seed + static_cast<uint64_t>(it), c, 1),
                              nerf::uniform01(sp.seed + static_cast<uint64_t>(it), c, 2)};
          est.grid.cell_point(c, u, pts.data() + 3 * i);
        }
        const MatrixXf gx = nerf::encode_batch(pts.data(), nc, m.pe.lx, m.pe.identity);
        Eigen::VectorXf s = nerf::mlp_density(m.coarse, gx);
        if (m.fine) s = s.cwiseMax(nerf::mlp_density(*m.fine, gx));
        for (int i = 0; i < nc; ++i) sd[static_cast<size_t>(c0 + i)] = std::max(0.f, s[i]) * dref;
      }
    });
    est.update(cells, sd);
    // A --grid-from prior bounds the estimated grid: the model never had a sample in a cell the
    // prior marks empty, so its density there is untrained (with a positive σ bias, > 0 almost
    // everywhere) and would flood the grid at the first refresh (the vanilla lego leg of issue 17:
    // samples per ray 3 -> 43 at --grid-warmup, PSNR 21 -> 12 dB). Cells inside it are still
    // pruned and regrown from the model's density.
    if (prior)
      for (size_t c = 0; c < est.grid.occ.size(); ++c) est.grid.occ[c] = est.grid.occ[c] && prior->occ[c];
  };

  // The grid a file stores is the one the last iteration sampled with: the estimator's, or
  // before --grid-warmup the --grid-from prior (or every cell), so rendering the file skips
  // exactly what training skipped.
  auto used_grid = [&](int iters_done) -> const nerf::OccupancyGrid& {
    return iters_done > sp.grid_warmup || !prior ? est.grid : *prior;
  };
  auto save_checkpoint = [&](int it) {
    m.grid = used_grid(it);
    m.provenance = {{"command_line", sp.command_line}, {"seed", sp.seed}, {"iterations", it}, {"checkpoint", true}};
    nerf::save_model(sp.checkpoint, m);
    st::File f;
    f.metadata["iter"] = std::to_string(it);
    f.metadata["grid.cursor"] = std::to_string(est.cursor);
    put_moments(f, "m.coarse", adam_c.m, adam_c.ma);
    put_moments(f, "v.coarse", adam_c.v, adam_c.va);
    if (adam_f) {
      put_moments(f, "m.fine", adam_f->m, adam_f->ma);
      put_moments(f, "v.fine", adam_f->v, adam_f->va);
    }
    f.tensors["grid.value"] = st::Tensor::from_f32({static_cast<int64_t>(est.value.size())}, est.value);
    st::write(sp.checkpoint + ".opt", f);
  };

  auto last_print = Clock::now() - std::chrono::seconds(10);
  const auto train_t0 = Clock::now();
  double loss_ema = -1;
  for (int it = start_iter; it < sp.iters; ++it) {
    const float frac = static_cast<float>(it) / static_cast<float>(sp.iters);
    const float lr = sp.lr * std::pow(sp.lr_final / sp.lr, frac);
    const bool use_grid = sp.use_grid && it >= sp.grid_warmup;
    if (sp.use_grid && it == sp.grid_warmup) update_grid(it, true);
    else if (use_grid && it % sp.grid_every == 0) update_grid(it, false);
    const nerf::OccupancyGrid* grid = use_grid ? &est.grid : (sp.use_grid && prior ? &*prior : nullptr);

    parallel_for(T, sp.batch_rays, [&](int th, int a, int b) {
      Work& w = work[static_cast<size_t>(th)];
      const int nr = b - a;
      w.o.resize(static_cast<size_t>(nr) * 3);
      w.d.resize(static_cast<size_t>(nr) * 3);
      w.gt.resize(static_cast<size_t>(nr) * 3);
      w.sc.clear();
      for (int r = 0; r < nr; ++r) {
        const uint64_t rid = static_cast<uint64_t>(it) * static_cast<uint64_t>(sp.batch_rays) + static_cast<uint64_t>(a + r);
        const uint64_t px = nerf::splitmix64(sp.seed * 0x9e3779b97f4a7c15ull ^ nerf::splitmix64(rid)) % n_pix;
        for (int k = 0; k < 3; ++k) {
          w.o[3 * r + k] = all_o[3 * px + k];
          w.d[3 * r + k] = all_d[3 * px + k];
          w.gt[3 * r + k] = all_rgb[3 * px + k];
        }
        nerf::coarse_t(m.near, m.far, m.n_coarse, true, sp.seed, rid, w.tc.data());
        nerf::append_ray(w.sc, &w.o[3 * r], &w.d[3 * r], w.tc.data(), m.n_coarse, m.near, m.far, grid);
      }
      nerf::encode_samples(w.sc, w.o.data(), w.d.data(), m.pe, w.gx, w.gd);
      set_zero(w.gc);
      std::optional<SnnForwardSpec> tw = tandem;
      if (tw) tw->noise_seed = nerf::splitmix64(sp.seed ^ (static_cast<uint64_t>(it) << 8) ^ static_cast<uint64_t>(th));
      if (tw && sp.tandem_ann_weight > 0)
        render_loss(m.coarse, w.sc, w.gx, w.gd, w.gt.data(), m.white_bkgd, scale * sp.tandem_ann_weight, &w.gc,
                    &w.gc.alpha, w.lw_ann);
      w.loss_c = render_loss(m.coarse, w.sc, w.gx, w.gd, w.gt.data(), m.white_bkgd, scale, &w.gc, &w.gc.alpha, w.lw,
                             tw ? &*tw : nullptr);
      w.samples_c = w.sc.size();
      w.loss_f = 0;
      w.samples_f = 0;
      if (!m.fine) return;
      w.wc = w.lw.w;
      w.sf.clear();
      for (int r = 0; r < nr; ++r) {
        const uint64_t rid = static_cast<uint64_t>(it) * static_cast<uint64_t>(sp.batch_rays) + static_cast<uint64_t>(a + r);
        nerf::coarse_t(m.near, m.far, m.n_coarse, true, sp.seed, rid, w.tc.data());
        std::fill(w.wdense.begin(), w.wdense.end(), 0.f);
        for (int i = w.sc.start[static_cast<size_t>(r)]; i < w.sc.start[static_cast<size_t>(r) + 1]; ++i)
          w.wdense[static_cast<size_t>(w.sc.k[static_cast<size_t>(i)])] = w.wc[static_cast<size_t>(i)];
        nerf::fine_t(w.tc.data(), w.wdense.data(), m.n_coarse, m.n_fine, true, sp.seed, rid, w.tf.data());
        nerf::append_ray(w.sf, &w.o[3 * r], &w.d[3 * r], w.tf.data(), m.n_coarse + m.n_fine, m.near, m.far, grid);
      }
      nerf::encode_samples(w.sf, w.o.data(), w.d.data(), m.pe, w.gx, w.gd);
      set_zero(w.gf);
      if (tw && sp.tandem_ann_weight > 0)
        render_loss(*m.fine, w.sf, w.gx, w.gd, w.gt.data(), m.white_bkgd, scale * sp.tandem_ann_weight, &w.gf,
                    &w.gf.alpha, w.lw_ann);
      w.loss_f = render_loss(*m.fine, w.sf, w.gx, w.gd, w.gt.data(), m.white_bkgd, scale, &w.gf, &w.gf.alpha, w.lw,
                             tw ? &*tw : nullptr);
      w.samples_f = w.sf.size();
    });

    set_zero(gsum_c);
    if (gsum_f) set_zero(*gsum_f);
    double loss_c = 0, loss_f = 0;
    uint64_t sc = 0, sf = 0;
    for (auto& w : work) {
      add_into(gsum_c, w.gc);
      if (gsum_f) add_into(*gsum_f, w.gf);
      loss_c += w.loss_c;
      loss_f += w.loss_f;
      sc += w.samples_c;
      sf += w.samples_f;
    }
    // σ = max(0, raw σ): if no sample of the first batch has raw σ > 0, no weight gets a
    // gradient (colours are weighted by σ too) and the net stays where it started.
    if (it == start_iter && sp.init.empty() && sp.resume.empty() && sc > 0 && gsum_c.sigma.W.squaredNorm() == 0.f &&
        gsum_c.sigma.b.squaredNorm() == 0.f)
      fail("train: iteration {}: no sample of {} has density > 0 (raw σ < 0 everywhere, so nothing gets a gradient); "
           "start the σ bias above 0 with --sigma-bias-init (e.g. 0.1) or use another --seed", it + 1, sc);
    alpha_reg_loss(m.coarse.alpha, sp.alpha_reg, &gsum_c.alpha);
    adam_step(m.coarse, gsum_c, gsum_c.alpha, adam_c, sp, lr, it + 1);
    if (m.fine) {
      alpha_reg_loss(m.fine->alpha, sp.alpha_reg, &gsum_f->alpha);
      adam_step(*m.fine, *gsum_f, gsum_f->alpha, *adam_f, sp, lr, it + 1);
    }
    res.samples += sc + sf;
    res.flops += static_cast<double>(sc) * fl_c + static_cast<double>(sf) * fl_f;

    IterStats s;
    s.iter = it + 1;
    s.loss = m.fine ? loss_f : loss_c;
    s.psnr = -10.0 * std::log10(std::max(s.loss, 1e-12));
    s.samples_per_ray = static_cast<double>(sc + sf) / sp.batch_rays;
    s.occupied = grid ? grid->fraction_occupied() : 1.0;
    s.lr = lr;
    res.history.push_back(s);
    if (on_iter) on_iter(s);
    loss_ema = loss_ema < 0 ? s.loss : 0.95 * loss_ema + 0.05 * s.loss;
    if (!sp.checkpoint.empty() && (it + 1) % sp.checkpoint_every == 0 && it + 1 < sp.iters) save_checkpoint(it + 1);
    if (sp.progress && (seconds_since(last_print) > 0.5 || it + 1 == sp.iters)) {
      last_print = Clock::now();
      const double el = seconds_since(train_t0);
      const double eta = el / (it + 1 - start_iter) * (sp.iters - it - 1);
      const int bar = 24, fill = static_cast<int>(bar * static_cast<double>(it + 1) / sp.iters);
      fmt::print(stderr, "\rtrain [{}{}] {}/{} loss {:.5f} psnr {:.2f} dB  spr {:.1f} occ {:.1f}%  {:.0f}s ETA {:.0f}s ",
                 std::string(static_cast<size_t>(fill), '#'), std::string(static_cast<size_t>(bar - fill), '.'), it + 1,
                 sp.iters, loss_ema, -10.0 * std::log10(std::max(loss_ema, 1e-12)), s.samples_per_ray,
                 100.0 * s.occupied, el, eta);
    }
  }
  if (sp.progress) fmt::print(stderr, "\n");
  res.wall_s = seconds_since(train_t0);
  const size_t nh = res.history.size(), k = std::min<size_t>(10, nh);
  for (size_t i = 0; i < k; ++i) {
    res.first_loss += res.history[i].loss / static_cast<double>(k);
    res.last_loss += res.history[nh - 1 - i].loss / static_cast<double>(k);
  }
  m.grid = sp.use_grid ? std::optional<nerf::OccupancyGrid>(used_grid(sp.iters)) : std::nullopt;

  nlohmann::json prov{{"command_line", sp.command_line},
                      {"seed", sp.seed},
                      {"iterations", sp.iters},
                      {"batch_rays", sp.batch_rays},
                      {"lr", sp.lr},
                      {"lr_final", sp.lr_final},
                      {"alpha_reg", sp.alpha_reg},
                      {"threads", sp.threads},
                      {"data", data.dir},
                      {"downscale", data.downscale},
                      {"train_views", ds.size()},
                      {"width", ds.width()},
                      {"height", ds.height()},
                      {"train_wall_s", res.wall_s},
                      {"final_train_loss", res.last_loss},
                      {"samples", res.samples}};
  if (!sp.resume.empty()) prov["resumed_from"] = sp.resume;
  if (!sp.init.empty()) prov["init_from"] = sp.init;
  prov["act"] = m.coarse.cfg.levels > 0 ? "qcfs" : "relu";
  if (m.coarse.cfg.levels > 0) prov["levels"] = m.coarse.cfg.levels;
  if (!lambda_init.is_null()) prov["lambda_init"] = lambda_init;
  if (!unfold.is_null()) prov["unfold_feature"] = unfold;
  if (tandem)
    prov["tandem"] = {{"T", tandem->T}, {"coding", sp.coding}, {"input_layer", sp.input_layer}, {"neuron", sp.neuron},
                      {"lambda_x", tandem->lambda_x}, {"lambda_d", tandem->lambda_d}, {"ann_weight", sp.tandem_ann_weight},
                      {"method", "tandem learning: SNN forward, QCFS straight-through backward at the SNN's activations"}};
  if (data.has_val) {
    if (sp.progress) fmt::print(stderr, "evaluating {} val views...\n", sp.eval_views < 0 ? data.val.size() : sp.eval_views);
    res.val = evaluate(m, data.val, sp.eval_views, sp.threads);
    prov["psnr_val"] = res.val.mean_psnr;
    prov["ssim_val"] = res.val.mean_ssim;
    prov["val_views"] = res.val.psnr.size();
    prov["psnr_val_per_view"] = res.val.psnr;
  }
  if (data.has_test && sp.eval_test) {
    if (sp.progress) fmt::print(stderr, "evaluating {} test views...\n", sp.eval_views < 0 ? data.test.size() : sp.eval_views);
    res.test = evaluate(m, data.test, sp.eval_views, sp.threads);
    prov["psnr_test"] = res.test.mean_psnr;
    prov["ssim_test"] = res.test.mean_ssim;
    prov["test_views"] = res.test.psnr.size();
    prov["psnr_test_per_view"] = res.test.psnr;
  }
  res.wall_s = seconds_since(t0);
  prov["wall_s"] = res.wall_s;
  m.provenance = prov;
  return res;
}

}  // namespace spikenerf::train
