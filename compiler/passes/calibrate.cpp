#include "compiler/passes/calibrate.hpp"
// Eigen's AVX-512 GEMM kernels trip GCC 12's -Wmaybe-uninitialized (a known false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "compiler/isa/numerics.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/error.hpp"
#include "workloads/nerf/mlp.hpp"
#include "workloads/nerf/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

namespace spikenerf::passes {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// nerf::Dense is out × in (y = W x + b); the IR stores fan_in × n_out rows by presynaptic neuron.
ir::MatrixXd rows_of(const nerf::Dense& d, int col0, int ncols) {
  return d.W.middleCols(col0, ncols).cast<double>().transpose();
}

// acc += a·b in one fixed order: for each row of a and each k, the row k of b scaled by a(n, k)
// is added element-wise. Every output is then the same sequence of rounded products and sums on
// every build (-ffp-contract=off: no FMA; vectorisation runs across j and never reassociates a
// sum), unlike Eigen's GEMM, whose blocking and FMA use follow the build's SIMD width. λ and the
// folded weights feed the quantiser, so they must not depend on -march (issue 15).
void add_product(RowMatrixXd& acc, const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b) {
  const RowMatrixXd br = b;
  for (Eigen::Index n = 0; n < a.rows(); ++n) {
    double* o = acc.row(n).data();
    for (Eigen::Index k = 0; k < a.cols(); ++k) {
      const double x = a(n, k);
      if (x == 0) continue;  // ReLU outputs: adding ±0 changes no sum that counts (λ takes x > 0)
      const double* w = br.row(k).data();
      for (Eigen::Index j = 0; j < br.cols(); ++j) o[j] += x * w[j];
    }
  }
}

ir::SnnSegment input_seg(const ir::InputGroup& g) { return {ir::SegSource::INPUT, 0, g.begin, g.n, ""}; }
ir::SnnSegment layer_seg(int layer, int n) { return {ir::SegSource::LAYER, layer, 0, n, ""}; }

void check_dense(const nerf::Dense& d, int in, int out, const std::string& what) {
  if (d.in() != in || d.out() != out)
    fail("ann_graph: {}: weight is {}x{} (expected out x in = {}x{})", what, d.out(), d.in(), out, in);
  if (d.b.size() != out) fail("ann_graph: {}: bias has {} entries (expected {})", what, d.b.size(), out);
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0;
  // Nearest-rank on the sorted non-zero activations.
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size()))) -
                                              (p > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

AnnGraph ann_graph(const nerf::Network& net, const nerf::PEConfig& pe, const std::string& prefix) {
  const auto& cfg = net.cfg;
  const int nx = pe.n_x(), nd = pe.n_d(), W = cfg.width;
  const int n_trunk = cfg.d1 + cfg.d2;
  if (static_cast<int>(net.trunk.size()) != n_trunk)
    fail("ann_graph: {} trunk layers (expected d1 + d2 = {})", net.trunk.size(), n_trunk);
  const size_t n_alpha = static_cast<size_t>(n_trunk + (cfg.relu_feature ? 2 : 1));
  if (net.alpha.size() != n_alpha) fail("ann_graph: {} TCL alphas (expected {})", net.alpha.size(), n_alpha);

  AnnGraph g;
  g.folded_feature = !cfg.relu_feature;
  g.levels = cfg.levels;
  auto& n = g.net;
  n.n_inputs = nx + nd;
  if (pe.identity) {
    n.groups = {{"x_id", 0, 3, 1.0}, {"x_pe", 3, nx - 3, 1.0}, {"d_id", nx, 3, 1.0}, {"d_pe", nx + 3, nd - 3, 1.0}};
    if (pe.lx == 0) n.groups.erase(n.groups.begin() + 1);
    if (pe.ld == 0) n.groups.pop_back();
  } else {
    n.groups = {{"gx", 0, nx, 1.0}, {"gd", nx, nd, 1.0}};
  }
  std::vector<ir::InputGroup> gx, gd;
  for (const auto& gr : n.groups) (gr.begin < nx ? gx : gd).push_back(gr);

  auto add = [&](std::string name, ir::SnnLayerKind kind, int n_out, double alpha) {
    ir::SnnLayer L;
    L.name = prefix + "." + std::move(name);
    L.kind = kind;
    L.n_out = n_out;
    n.layers.push_back(std::move(L));
    g.alpha.push_back(alpha);
    return static_cast<int>(n.layers.size()) - 1;
  };
  // Rows for a list of input groups from columns col0.. of d.
  auto input_rows = [&](const nerf::Dense& d, int col0, const std::vector<ir::InputGroup>& grs,
                        std::vector<ir::MatrixXd>& blocks, ir::SnnLayer& L) {
    for (const auto& gr : grs) {
      L.src.push_back(input_seg(gr));
      blocks.push_back(rows_of(d, col0 + (gr.begin - grs.front().begin), gr.n));
    }
  };
  auto stack = [](const std::vector<ir::MatrixXd>& blocks) {
    Eigen::Index rows = 0;
    for (const auto& b : blocks) rows += b.rows();
    ir::MatrixXd m(rows, blocks.front().cols());
    Eigen::Index r = 0;
    for (const auto& b : blocks) {
      m.middleRows(r, b.rows()) = b;
      r += b.rows();
    }
    return m;
  };

  int prev = -1;
  for (int t = 0; t < n_trunk; ++t) {
    const auto& d = net.trunk[static_cast<size_t>(t)];
    const bool first = t == 0, skip = t > 0 && t == cfg.d1;
    check_dense(d, first ? nx : (skip ? nx + W : W), W, fmt::format("trunk{}", t));
    const int l = add(fmt::format("trunk{}", t), ir::SnnLayerKind::IF, W, net.alpha[static_cast<size_t>(t)]);
    auto& L = n.layers[static_cast<size_t>(l)];
    std::vector<ir::MatrixXd> blocks;
    if (first || skip) input_rows(d, 0, gx, blocks, L);  // nerf-pytorch order: [γ(x), h]
    if (!first) {
      L.src.push_back(layer_seg(prev, W));
      blocks.push_back(rows_of(d, skip ? nx : 0, W));
    }
    L.W = stack(blocks);
    L.b = d.b.cast<double>();
    prev = l;
  }
  const int top = prev;
  {
    check_dense(net.sigma, W, 1, "sigma");
    const int l = add("sigma", ir::SnnLayerKind::OUT, 1, kInf);
    auto& L = n.layers[static_cast<size_t>(l)];
    L.src.push_back(layer_seg(top, W));
    L.W = rows_of(net.sigma, 0, W);
    L.b = net.sigma.b.cast<double>();
    n.out.sigma_layer = l;
    n.out.sigma_neuron = 0;
  }
  check_dense(net.feature, W, W, "feature");
  check_dense(net.view, W + nd, cfg.view_width, "view");
  int view_src = top;
  ir::MatrixXd view_feat = rows_of(net.view, 0, W);  // W × view_width
  Eigen::VectorXd view_b = net.view.b.cast<double>();
  if (cfg.relu_feature) {
    const int l = add("feature", ir::SnnLayerKind::IF, W, net.alpha[static_cast<size_t>(n_trunk)]);
    auto& L = n.layers[static_cast<size_t>(l)];
    L.src.push_back(layer_seg(top, W));
    L.W = rows_of(net.feature, 0, W);
    L.b = net.feature.b.cast<double>();
    view_src = l;
  } else {
    // Fold (exact): view(feature(h)) = W_vf (W_f h + b_f) + b_v = (W_vf W_f) h + (W_vf b_f + b_v).
    // In the fan_in × n_out layout: rows' = W_fᵀ·rows_vf.
    const ir::MatrixXd Wf = net.feature.W.cast<double>();  // out × in
    RowMatrixXd b = view_b.transpose(), f = RowMatrixXd::Zero(Wf.cols(), view_feat.cols());
    add_product(b, net.feature.b.cast<double>().transpose(), view_feat);
    add_product(f, Wf.transpose(), view_feat);
    view_b = b.transpose();
    view_feat = f;
  }
  {
    const int l = add("view", ir::SnnLayerKind::IF, cfg.view_width, net.alpha.back());
    auto& L = n.layers[static_cast<size_t>(l)];
    std::vector<ir::MatrixXd> blocks;
    L.src.push_back(layer_seg(view_src, W));  // [feature, γ(d)]
    blocks.push_back(view_feat);
    input_rows(net.view, W, gd, blocks, L);
    L.W = stack(blocks);
    L.b = view_b;
    check_dense(net.rgb, cfg.view_width, 3, "rgb");
    const int r = add("rgb", ir::SnnLayerKind::OUT, 3, kInf);
    auto& R = n.layers[static_cast<size_t>(r)];
    R.src.push_back(layer_seg(l, cfg.view_width));
    R.W = rows_of(net.rgb, 0, cfg.view_width);
    R.b = net.rgb.b.cast<double>();
    n.out.rgb_layer = r;
    n.out.rgb_neuron = 0;
  }
  for (auto& L : n.layers) L.lambda = 1.0;
  ir::verify(n, "ann_graph " + prefix);
  return g;
}

std::vector<Eigen::MatrixXd> ann_forward(const AnnGraph& g, const Eigen::MatrixXd& inputs) {
  const auto& n = g.net;
  if (inputs.cols() != n.n_inputs) fail("ann_forward: inputs have {} columns (expected {})", inputs.cols(), n.n_inputs);
  std::vector<Eigen::MatrixXd> out(n.layers.size());
  for (size_t l = 0; l < n.layers.size(); ++l) {
    const auto& L = n.layers[l];
    RowMatrixXd acc = RowMatrixXd::Zero(inputs.rows(), L.n_out);
    int row = 0;
    for (const auto& s : L.src) {
      const Eigen::MatrixXd& x = s.src == ir::SegSource::INPUT ? inputs : out[static_cast<size_t>(s.layer)];
      add_product(acc, x.middleCols(s.begin, s.n), L.W.middleRows(row, s.n));
      row += s.n;
    }
    Eigen::MatrixXd y = acc;
    y.rowwise() += L.b.transpose();
    if (L.kind == ir::SnnLayerKind::IF && g.levels > 0) {
      for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] = nerf::qcfs_unit(y.data()[i], g.alpha[l], g.levels, false);
    } else if (L.kind == ir::SnnLayerKind::IF) {
      y = y.array().max(0.0).min(g.alpha[l]).matrix();  // Eq. 4 + TCL
    }
    out[l] = std::move(y);
  }
  return out;
}

uint64_t ann_macs_per_sample(const nerf::Network& net) {
  auto macs = [](const nerf::Dense& d) { return static_cast<uint64_t>(d.in()) * static_cast<uint64_t>(d.out()); };
  uint64_t m = macs(net.sigma) + macs(net.feature) + macs(net.view) + macs(net.rgb);
  for (const auto& d : net.trunk) m += macs(d);
  return m;
}

uint64_t graph_macs_per_sample(const ir::SnnNetwork& net) {
  uint64_t m = 0;
  for (const auto& L : net.layers) m += static_cast<uint64_t>(L.fan_in()) * static_cast<uint64_t>(L.n_out);
  return m;
}

LambdaMethod parse_lambda_method(const std::string& s) {
  if (s == "max") return LambdaMethod::MAX;
  if (s == "p99.9") return LambdaMethod::P99_9;
  if (s == "p99.99") return LambdaMethod::P99_99;
  if (s == "tcl") return LambdaMethod::TCL;
  fail("--lambda '{}': expected max, p99.9, p99.99 or tcl", s);
}

std::string lambda_method_name(LambdaMethod m) {
  switch (m) {
    case LambdaMethod::MAX: return "max";
    case LambdaMethod::P99_9: return "p99.9";
    case LambdaMethod::P99_99: return "p99.99";
    case LambdaMethod::TCL: return "tcl";
  }
  return "?";
}

Calibration calibrate(const AnnGraph& g, const Eigen::MatrixXd& inputs, LambdaMethod method, int T) {
  if (inputs.rows() == 0) fail("calibrate: no calibration samples");
  if (T < 1) fail("calibrate: T = {} (expected >= 1)", T);
  if (!inputs.allFinite()) fail("calibrate: a calibration input is not finite");
  Calibration c;
  c.method = method;
  c.T = T;
  c.n_samples = static_cast<int>(inputs.rows());
  const auto act = ann_forward(g, inputs);
  for (size_t l = 0; l < g.net.layers.size(); ++l) {
    const auto& L = g.net.layers[l];
    LayerCalib lc;
    lc.name = L.name;
    lc.hidden = L.kind == ir::SnnLayerKind::IF;
    lc.alpha = g.alpha[l];
    if (!lc.hidden) {
      c.layers.push_back(lc);
      continue;
    }
    const auto& a = act[l];
    std::vector<double> nz;
    nz.reserve(static_cast<size_t>(a.size()));
    for (Eigen::Index i = 0; i < a.size(); ++i)
      if (a.data()[i] > 0) nz.push_back(a.data()[i]);
    lc.max = nz.empty() ? 0 : *std::max_element(nz.begin(), nz.end());
    lc.frac_nonzero = static_cast<double>(nz.size()) / static_cast<double>(a.size());
    lc.p99_99 = percentile(nz, 99.99);
    lc.p99_9 = percentile(nz, 99.9);
    switch (method) {
      case LambdaMethod::MAX: lc.lambda = lc.max; break;
      case LambdaMethod::P99_9: lc.lambda = lc.p99_9; break;
      case LambdaMethod::P99_99: lc.lambda = lc.p99_99; break;
      case LambdaMethod::TCL:
        if (!std::isfinite(lc.alpha)) fail("calibrate: layer {} has no TCL alpha for --lambda tcl", L.name);
        lc.lambda = lc.alpha;
        break;
    }
    if (!(lc.lambda > 0)) lc.lambda = 1.0;  // a layer that never activates: any λ is exact
    size_t sat = 0, sub = 0;
    for (double x : nz) {
      if (x > lc.lambda) ++sat;
      if (x / lc.lambda < 1.0 / T) ++sub;
    }
    lc.frac_saturated = static_cast<double>(sat) / static_cast<double>(a.size());
    lc.frac_sub_step = static_cast<double>(sub) / static_cast<double>(a.size());
    lc.silent_at_T = lc.max / lc.lambda < 1.0 / T;
    c.layers.push_back(lc);
  }
  for (const auto& gr : g.net.groups) {
    GroupCalib gc;
    gc.name = gr.name;
    gc.max_abs = inputs.middleCols(gr.begin, gr.n).cwiseAbs().maxCoeff();
    const bool identity = gr.name == "x_id" || gr.name == "d_id";
    // sin/cos are bounded by 1 (Eq. 1), so the paper's λ_in = 1; the identity term is not.
    gc.lambda = identity ? (gc.max_abs > 0 ? gc.max_abs : 1.0) : 1.0;
    if (!identity && gr.name != "x_pe" && gr.name != "d_pe") gc.lambda = std::max(1.0, gc.max_abs);
    c.groups.push_back(gc);
  }
  return c;
}

nlohmann::json to_json(const Calibration& c) {
  nlohmann::json j;
  j["method"] = lambda_method_name(c.method);
  j["T"] = c.T;
  j["n_samples"] = c.n_samples;
  const auto num = [](double x) -> nlohmann::json { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  for (const auto& l : c.layers) {
    if (!l.hidden) continue;
    j["layers"].push_back({{"name", l.name},
                           {"lambda", l.lambda},
                           {"max", l.max},
                           {"p99.9", l.p99_9},
                           {"p99.99", l.p99_99},
                           {"alpha", num(l.alpha)},
                           {"frac_nonzero", l.frac_nonzero},
                           {"frac_saturated", l.frac_saturated},
                           {"frac_sub_step", l.frac_sub_step},
                           {"silent_at_T", l.silent_at_T}});
  }
  for (const auto& g : c.groups) j["groups"].push_back({{"name", g.name}, {"max_abs", g.max_abs}, {"lambda", g.lambda}});
  return j;
}

std::vector<Eigen::MatrixXd> calibration_inputs(const nerf::Model& m, const std::string& data_dir, int downscale,
                                                int n_rays, int max_samples, uint32_t seed) {
  return calibration_inputs(m, nerf::ann_eval(m), m.fine ? 2 : 1, data_dir, downscale, n_rays, max_samples, seed);
}

std::vector<Eigen::MatrixXd> calibration_inputs(const nerf::Model& m, const nerf::NetEval& ann, int nets,
                                                const std::string& data_dir, int downscale, int n_rays, int max_samples,
                                                uint32_t seed) {
  if (nets < 1 || nets > 2 || (m.n_fine > 0 && nets < 2))
    fail("calibration: {} network(s) for n_fine = {} (fine samples need a fine network)", nets, m.n_fine);
  if (n_rays < 1 || max_samples < 1) fail("calibration: {} rays, {} samples (expected >= 1)", n_rays, max_samples);
  const auto ds = dataset::load_dataset(data_dir, "train", downscale);
  if (ds.size() == 0) fail("{}: the train split has no views", data_dir);
  std::vector<float> o, d;
  for (int r = 0; r < n_rays; ++r) {
    const uint32_t h = num::hash(seed, 0xca11u, static_cast<uint32_t>(r), 0);
    const auto& cam = ds.cams[h % ds.size()];
    const uint32_t px = num::hash(seed, 0xca11u, static_cast<uint32_t>(r), 1) %
                        static_cast<uint32_t>(cam.width * cam.height);
    float ro[3], rd[3];
    dataset::get_ray(cam, static_cast<double>(px % static_cast<uint32_t>(cam.width)),
                     static_cast<double>(px / static_cast<uint32_t>(cam.width)), ro, rd);
    o.insert(o.end(), ro, ro + 3);
    d.insert(d.end(), rd, rd + 3);
  }
  std::vector<std::vector<nerf::MatrixXf>> seen(static_cast<size_t>(nets));
  std::mutex mu;
  const nerf::NetEval capture = [&](int net, const nerf::MatrixXf& gx, const nerf::MatrixXf& gd) {
    nerf::MatrixXf x(gx.rows(), gx.cols() + gd.cols());
    x << gx, gd;
    {
      std::lock_guard<std::mutex> lock(mu);
      seen.at(static_cast<size_t>(net)).push_back(std::move(x));
    }
    return ann(net, gx, gd);
  };
  std::vector<float> rgb(3 * static_cast<size_t>(n_rays));
  nerf::render_rays(m, o.data(), d.data(), n_rays, rgb.data(), capture);
  std::vector<Eigen::MatrixXd> out;
  const int ni = m.pe.n_x() + m.pe.n_d();
  for (int k = 0; k < nets; ++k) {
    Eigen::Index total = 0;
    for (const auto& b : seen[static_cast<size_t>(k)]) total += b.rows();
    if (total == 0) fail("{}: no calibration sample reached network {} (all rays in empty space?)", data_dir, k);
    const Eigen::Index keep = std::min<Eigen::Index>(total, max_samples);
    Eigen::MatrixXd x(keep, ni);
    // Evenly thinned: row i of the kept set is sample floor(i·total/keep) of all samples.
    Eigen::Index next = 0, base = 0;
    for (const auto& b : seen[static_cast<size_t>(k)]) {
      for (; next < keep; ++next) {
        const Eigen::Index src = next * total / keep;
        if (src >= base + b.rows()) break;
        x.row(next) = b.row(src - base).cast<double>();
      }
      base += b.rows();
    }
    out.push_back(std::move(x));
  }
  return out;
}

}  // namespace spikenerf::passes
