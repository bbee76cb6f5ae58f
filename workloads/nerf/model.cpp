#include "workloads/nerf/model.hpp"

#include "workloads/io/error.hpp"
#include "workloads/io/safetensors.hpp"
#include "workloads/nerf/mlp.hpp"

#include <cmath>
#include <random>

namespace spikenerf::nerf {

void encode(const float p[3], int L, bool identity, float* out) {
  int k = 0;
  if (identity)
    for (int a = 0; a < 3; ++a) out[k++] = p[a];
  // nerf-pytorch: for each frequency 2^f, sin over the 3 coordinates, then cos over the 3.
  for (int f = 0; f < L; ++f) {
    const float s = std::ldexp(1.0f, f);
    for (int a = 0; a < 3; ++a) out[k++] = std::sin(s * p[a]);
    for (int a = 0; a < 3; ++a) out[k++] = std::cos(s * p[a]);
  }
}

MatrixXf encode_batch(const float* p, int n, int L, bool identity) {
  const int w = (identity ? 3 : 0) + 6 * L;
  MatrixXf m(n, w);
  for (int i = 0; i < n; ++i) encode(p + 3 * i, L, identity, m.data() + static_cast<size_t>(i) * w);
  return m;
}

MlpConfig preset(const std::string& name) {
  MlpConfig c;  // vanilla: W=256, 5 + 3 layers, view 128
  if (name == "vanilla") return c;
  if (name == "case_a") {
    c.width = 384;
    c.view_width = 192;
  } else if (name == "case_b") {
    c.width = 128;
    c.view_width = 64;
  } else if (name == "case_c") {
    c.d1 = 6;
    c.d2 = 4;
  } else if (name == "case_d") {
    c.d1 = 4;
    c.d2 = 2;
  } else if (name == "small") {
    c.width = 128;
    c.d1 = 3;
    c.d2 = 2;
    c.view_width = 64;
  } else if (name == "tiny") {
    c.width = 32;
    c.d1 = 2;
    c.d2 = 1;
    c.view_width = 32;
  } else {
    std::string all;
    for (auto& n : preset_names()) all += (all.empty() ? "" : ", ") + n;
    fail("unknown preset '{}' (expected one of: {})", name, all);
  }
  return c;
}

std::vector<std::string> preset_names() {
  return {"vanilla", "case_a", "case_b", "case_c", "case_d", "small", "tiny"};
}

namespace {
// PyTorch's nn.Linear default (kaiming_uniform with a=√5): W and b ~ U(-1/√in, 1/√in).
Dense make_dense(int in, int out, std::mt19937_64& rng) {
  Dense d;
  d.W.resize(out, in);
  d.b.resize(out);
  const float k = 1.0f / std::sqrt(static_cast<float>(in));
  std::uniform_real_distribution<float> u(-k, k);
  for (Eigen::Index i = 0; i < d.W.size(); ++i) d.W.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < d.b.size(); ++i) d.b[i] = u(rng);
  return d;
}
}  // namespace

Network make_network(const MlpConfig& cfg, const PEConfig& pe, float alpha_init, uint64_t seed) {
  if (cfg.width < 1 || cfg.d1 < 1 || cfg.d2 < 0 || cfg.view_width < 1)
    fail("network config: width {}, d1 {}, d2 {}, view_width {} (expected width, d1, view_width >= 1, d2 >= 0)",
         cfg.width, cfg.d1, cfg.d2, cfg.view_width);
  if (!(alpha_init > 0) || !std::isfinite(alpha_init)) fail("network config: alpha_init {} must be > 0", alpha_init);
  std::mt19937_64 rng(seed);
  Network n;
  n.cfg = cfg;
  const int W = cfg.width;
  for (int l = 0; l < cfg.d1 + cfg.d2; ++l) {
    const int in = l == 0 ? pe.n_x() : (l == cfg.d1 ? pe.n_x() + W : W);
    n.trunk.push_back(make_dense(in, W, rng));
  }
  n.sigma = make_dense(W, 1, rng);
  n.feature = make_dense(W, W, rng);
  n.view = make_dense(W + pe.n_d(), cfg.view_width, rng);
  n.rgb = make_dense(cfg.view_width, 3, rng);
  n.alpha.assign(static_cast<size_t>(cfg.d1 + cfg.d2 + (cfg.relu_feature ? 1 : 0) + 1), alpha_init);
  return n;
}

MatrixXf forward(const Network& net, const MatrixXf& gx, const MatrixXf& gd, std::vector<MatrixXf>* hidden) {
  if (gx.cols() != net.n_x() || gd.cols() != net.n_d() || gx.rows() != gd.rows())
    fail("forward: inputs {}x{} and {}x{} do not fit the network (n_x {}, n_d {})", gx.rows(), gx.cols(),
         gd.rows(), gd.cols(), net.n_x(), net.n_d());
  MlpCache<float> c;
  mlp_forward(net, gx, gd, c);
  if (hidden) *hidden = std::move(c.h);
  return std::move(c.out);
}

uint64_t macs_per_sample(const Network& net) {
  uint64_t m = 0;
  for (const auto* d : net.layers()) m += static_cast<uint64_t>(d->in()) * static_cast<uint64_t>(d->out());
  return m;
}

void validate_network(const Network& net, const PEConfig& pe, const std::string& where) {
  const auto& c = net.cfg;
  if (c.width < 1 || c.d1 < 1 || c.d2 < 0 || c.view_width < 1)
    fail("{}: bad dimensions width {} d1 {} d2 {} view_width {}", where, c.width, c.d1, c.d2, c.view_width);
  if (static_cast<int>(net.trunk.size()) != c.d1 + c.d2)
    fail("{}: {} trunk layers, expected d1 + d2 = {}", where, net.trunk.size(), c.d1 + c.d2);
  auto shape = [&](const Dense& d, int out, int in, const std::string& name) {
    if (d.out() != out || d.in() != in || d.b.size() != out)
      fail("{}: layer {}: shape {}x{} (bias {}), expected {}x{}", where, name, d.out(), d.in(), d.b.size(), out, in);
    if (!d.W.allFinite() || !d.b.allFinite()) fail("{}: layer {}: non-finite weight", where, name);
  };
  for (int l = 0; l < c.d1 + c.d2; ++l)
    shape(net.trunk[static_cast<size_t>(l)], c.width, l == 0 ? pe.n_x() : (l == c.d1 ? pe.n_x() + c.width : c.width),
          fmt::format("trunk.{}", l));
  shape(net.sigma, 1, c.width, "sigma");
  shape(net.feature, c.width, c.width, "feature");
  shape(net.view, c.view_width, c.width + pe.n_d(), "view");
  shape(net.rgb, 3, c.view_width, "rgb");
  if (c.levels < 0 || c.levels > kMaxLevels)
    fail("{}: levels {} out of range (0 = ReLU + TCL, 1..{} = QCFS)", where, c.levels, kMaxLevels);
  const size_t na = static_cast<size_t>(c.d1 + c.d2 + (c.relu_feature ? 1 : 0) + 1);
  if (net.alpha.size() != na) fail("{}: {} TCL alphas, expected {}", where, net.alpha.size(), na);
  for (size_t i = 0; i < na; ++i)
    if (!(net.alpha[i] > 0) || !std::isfinite(net.alpha[i]))
      fail("{}: alpha[{}] = {} (expected finite and > 0)", where, i, net.alpha[i]);
}

// ---- safetensors ------------------------------------------------------------------------

namespace {
using nlohmann::json;
namespace st = safetensors;

json net_meta(const Network& n) {
  json j{{"width", n.cfg.width},
         {"d1", n.cfg.d1},
         {"d2", n.cfg.d2},
         {"view_width", n.cfg.view_width},
         {"relu_feature", n.cfg.relu_feature},
         {"alpha", n.alpha},
         {"macs_per_sample", macs_per_sample(n)}};
  // Only QCFS models carry the key (a TCL model's file is unchanged): the levels L, and the
  // activation's name so a reader sees that `alpha` holds QCFS λ.
  if (n.cfg.levels > 0) {
    j["act"] = "qcfs";
    j["levels"] = n.cfg.levels;
  }
  return j;
}

void put_net(st::File& f, const std::string& pre, const Network& n) {
  auto put = [&](const std::string& name, const Dense& d) {
    f.tensors[pre + name + ".weight"] =
        st::Tensor::from_f32({d.out(), d.in()}, std::vector<float>(d.W.data(), d.W.data() + d.W.size()));
    f.tensors[pre + name + ".bias"] = st::Tensor::from_f32({d.out()}, std::vector<float>(d.b.data(), d.b.data() + d.b.size()));
  };
  for (size_t l = 0; l < n.trunk.size(); ++l) put(fmt::format("trunk.{}", l), n.trunk[l]);
  put("sigma", n.sigma);
  put("feature", n.feature);
  put("view", n.view);
  put("rgb", n.rgb);
  f.tensors[pre + "alpha"] = st::Tensor::from_f32({static_cast<int64_t>(n.alpha.size())}, n.alpha);
}

template <typename T>
T get(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) fail("{}: metadata field '{}' is missing", where, key);
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    fail("{}: metadata field '{}': {}", where, key, e.what());
  }
}

Network get_net(const st::File& f, const std::string& pre, const json& m, const PEConfig& pe, const std::string& path) {
  const std::string where = path + ": " + pre.substr(0, pre.size() - 1);
  Network n;
  n.cfg.width = get<int>(m, "width", where);
  n.cfg.d1 = get<int>(m, "d1", where);
  n.cfg.d2 = get<int>(m, "d2", where);
  n.cfg.view_width = get<int>(m, "view_width", where);
  n.cfg.relu_feature = get<bool>(m, "relu_feature", where);
  if (m.contains("levels") || m.contains("act")) {
    const auto act = get<std::string>(m, "act", where);
    if (act != "qcfs") fail("{}: metadata act '{}' (expected qcfs, or no act for ReLU + TCL)", where, act);
    n.cfg.levels = get<int>(m, "levels", where);
    if (n.cfg.levels < 1) fail("{}: metadata levels {} (a QCFS model needs L >= 1)", where, n.cfg.levels);
  }
  if (n.cfg.width < 1 || n.cfg.width > 4096 || n.cfg.d1 < 1 || n.cfg.d2 < 0 || n.cfg.d1 + n.cfg.d2 > 64 ||
      n.cfg.view_width < 1 || n.cfg.view_width > 4096)
    fail("{}: dimensions out of range (width {}, d1 {}, d2 {}, view_width {})", where, n.cfg.width, n.cfg.d1,
         n.cfg.d2, n.cfg.view_width);
  auto get_dense = [&](const std::string& name, int out, int in) {
    Dense d;
    const auto& w = f.at(pre + name + ".weight", path);
    const auto& b = f.at(pre + name + ".bias", path);
    if (w.shape != std::vector<int64_t>{out, in})
      fail("{}: tensor {}{}.weight has shape [{}], expected [{}, {}]", path, pre, name, fmt::join(w.shape, ", "), out, in);
    if (b.shape != std::vector<int64_t>{out})
      fail("{}: tensor {}{}.bias has shape [{}], expected [{}]", path, pre, name, fmt::join(b.shape, ", "), out);
    const auto wv = w.as_f32(pre + name + ".weight");
    const auto bv = b.as_f32(pre + name + ".bias");
    d.W = Eigen::Map<const MatrixXf>(wv.data(), out, in);
    d.b = Eigen::Map<const Eigen::VectorXf>(bv.data(), out);
    for (float v : wv)
      if (!std::isfinite(v)) fail("{}: tensor {}{}.weight holds a non-finite value", path, pre, name);
    for (float v : bv)
      if (!std::isfinite(v)) fail("{}: tensor {}{}.bias holds a non-finite value", path, pre, name);
    return d;
  };
  const int W = n.cfg.width;
  for (int l = 0; l < n.cfg.d1 + n.cfg.d2; ++l)
    n.trunk.push_back(get_dense(fmt::format("trunk.{}", l), W, l == 0 ? pe.n_x() : (l == n.cfg.d1 ? pe.n_x() + W : W)));
  n.sigma = get_dense("sigma", 1, W);
  n.feature = get_dense("feature", W, W);
  n.view = get_dense("view", n.cfg.view_width, W + pe.n_d());
  n.rgb = get_dense("rgb", 3, n.cfg.view_width);
  const auto& a = f.at(pre + "alpha", path);
  n.alpha = a.as_f32(pre + "alpha");
  const auto meta_alpha = get<std::vector<float>>(m, "alpha", where);
  if (meta_alpha != n.alpha) fail("{}: metadata alpha does not match tensor {}alpha", where, pre);
  validate_network(n, pe, where);
  return n;
}
}  // namespace

void save_model(const std::string& path, const Model& m) {
  validate_network(m.coarse, m.pe, path + ": coarse");
  if (m.fine) validate_network(*m.fine, m.pe, path + ": fine");
  if ((m.n_fine > 0) != m.fine.has_value())
    fail("{}: n_fine = {} but the model {} a fine network", path, m.n_fine, m.fine ? "has" : "has no");
  st::File f;
  json j{{"preset", m.preset},
         {"pe", {{"lx", m.pe.lx}, {"ld", m.pe.ld}, {"identity", m.pe.identity}, {"n_x", m.pe.n_x()}, {"n_d", m.pe.n_d()}}},
         {"near", m.near},
         {"far", m.far},
         {"white_bkgd", m.white_bkgd},
         {"n_coarse", m.n_coarse},
         {"n_fine", m.n_fine},
         {"alpha_init", m.alpha_init},
         {"coarse", net_meta(m.coarse)}};
  if (m.fine) j["fine"] = net_meta(*m.fine);
  if (m.grid) {
    const auto& g = *m.grid;
    j["grid"] = {{"res", g.res}, {"lo", g.lo}, {"hi", g.hi}, {"fraction_occupied", g.fraction_occupied()}};
    std::vector<int64_t> shape{g.res, g.res, g.res};
    st::Tensor t;
    t.dtype = st::DType::U8;
    t.shape = shape;
    t.data = g.occ;
    f.tensors["occupancy"] = std::move(t);
  }
  f.metadata["format"] = "spikenerf.nerf";
  f.metadata["version"] = std::to_string(kModelVersion);
  f.metadata["model"] = j.dump();
  f.metadata["provenance"] = m.provenance.is_null() ? "{}" : m.provenance.dump();
  put_net(f, "coarse.", m.coarse);
  if (m.fine) put_net(f, "fine.", *m.fine);
  st::write(path, f);
}

Model load_model(const std::string& path) {
  const st::File f = st::read(path);
  auto meta = [&](const char* k) -> const std::string& {
    auto it = f.metadata.find(k);
    if (it == f.metadata.end()) fail("{}: __metadata__ has no '{}' (not a spikenerf NeRF model?)", path, k);
    return it->second;
  };
  if (meta("format") != "spikenerf.nerf")
    fail("{}: __metadata__ format is '{}', expected 'spikenerf.nerf'", path, meta("format"));
  if (meta("version") != std::to_string(kModelVersion))
    fail("{}: model version '{}' is not supported (expected {})", path, meta("version"), kModelVersion);
  json j, prov;
  try {
    j = json::parse(meta("model"));
    prov = json::parse(meta("provenance"));
  } catch (const json::exception& e) {
    fail("{}: __metadata__ model/provenance is not valid JSON: {}", path, e.what());
  }
  if (!j.is_object()) fail("{}: __metadata__ model is not a JSON object", path);
  Model m;
  const std::string w = path + ": metadata";
  m.preset = get<std::string>(j, "preset", w);
  const json pe = j.contains("pe") ? j["pe"] : json();
  if (!pe.is_object()) fail("{}: field 'pe' is missing or not an object", w);
  m.pe.lx = get<int>(pe, "lx", w + ".pe");
  m.pe.ld = get<int>(pe, "ld", w + ".pe");
  m.pe.identity = get<bool>(pe, "identity", w + ".pe");
  if (m.pe.lx < 0 || m.pe.lx > 32 || m.pe.ld < 0 || m.pe.ld > 32) fail("{}.pe: lx {} / ld {} out of [0, 32]", w, m.pe.lx, m.pe.ld);
  if (get<int>(pe, "n_x", w + ".pe") != m.pe.n_x() || get<int>(pe, "n_d", w + ".pe") != m.pe.n_d())
    fail("{}.pe: n_x/n_d do not match lx/ld/identity", w);
  m.near = get<float>(j, "near", w);
  m.far = get<float>(j, "far", w);
  if (!(m.near >= 0) || !(m.far > m.near) || !std::isfinite(m.far)) fail("{}: near {} / far {} (expected 0 <= near < far)", w, m.near, m.far);
  m.white_bkgd = get<bool>(j, "white_bkgd", w);
  m.n_coarse = get<int>(j, "n_coarse", w);
  m.n_fine = get<int>(j, "n_fine", w);
  m.alpha_init = get<float>(j, "alpha_init", w);
  if (m.n_coarse < 1 || m.n_coarse > 4096 || m.n_fine < 0 || m.n_fine > 4096)
    fail("{}: n_coarse {} / n_fine {} out of range", w, m.n_coarse, m.n_fine);
  if (!j.contains("coarse") || !j["coarse"].is_object()) fail("{}: field 'coarse' is missing", w);
  m.coarse = get_net(f, "coarse.", j["coarse"], m.pe, path);
  if (m.n_fine > 0) {
    if (!j.contains("fine") || !j["fine"].is_object()) fail("{}: n_fine = {} but field 'fine' is missing", w, m.n_fine);
    m.fine = get_net(f, "fine.", j["fine"], m.pe, path);
  } else if (j.contains("fine")) {
    fail("{}: n_fine = 0 but a fine network is present", w);
  }
  if (j.contains("grid")) {
    const json& g = j["grid"];
    const int res = get<int>(g, "res", w + ".grid");
    OccupancyGrid grid(res, get<std::array<float, 3>>(g, "lo", w + ".grid"), get<std::array<float, 3>>(g, "hi", w + ".grid"));
    const auto& t = f.at("occupancy", path);
    if (t.dtype != st::DType::U8 || t.shape != std::vector<int64_t>{res, res, res})
      fail("{}: tensor occupancy must be U8 [{}, {}, {}]", path, res, res, res);
    for (auto v : t.data)
      if (v > 1) fail("{}: tensor occupancy holds {} (expected 0 or 1)", path, v);
    grid.occ = t.data;
    m.grid = std::move(grid);
  }
  size_t expected = (m.coarse.trunk.size() + 4) * 2 + 1;
  if (m.fine) expected += (m.fine->trunk.size() + 4) * 2 + 1;
  if (m.grid) expected += 1;
  if (f.tensors.size() != expected)
    fail("{}: {} tensors, expected {} for this architecture (unknown extra tensors?)", path, f.tensors.size(), expected);
  m.provenance = prov;
  return m;
}

}  // namespace spikenerf::nerf
