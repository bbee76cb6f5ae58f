#include "compiler/ir/snn.hpp"

#include "compiler/isa/numerics.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/safetensors.hpp"

#include <fmt/ranges.h>

#include <cmath>
#include <set>

namespace spikenerf::ir {

namespace {

constexpr const char* kFormat = "spikenerf.snn";
constexpr int kVersion = 1;
// Version 2: a layer may carry "neuron": "signed" (issue 13). Files without signed layers are
// still written as version 1, so every reader of version 1 keeps reading them; a version-1
// reader refuses a version-2 file instead of running signed layers as IF.
constexpr int kVersionSigned = 2;
constexpr int kMaxSegments = 4;  // docs/isa.md: a layer descriptor has up to 4 source segments
constexpr int kMaxT = 8191;      // SETT holds 13-bit step numbers

const char* kind_name(SnnLayerKind k) { return k == SnnLayerKind::IF ? "IF" : "OUT"; }
const char* src_name(SegSource s) { return s == SegSource::INPUT ? "input" : "layer"; }

std::string tensor_name(size_t net, size_t layer, const char* what) {
  return fmt::format("net{}.layer{}.{}", net, layer, what);
}

bool finite_positive(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

int SnnLayer::fan_in() const {
  int f = 0;
  for (const auto& s : src) f += s.n;
  return f;
}

void verify(const SnnNetwork& n, const std::string& where) {
  if (n.n_inputs <= 0) fail("{}: n_inputs = {} (expected > 0)", where, n.n_inputs);
  // Input groups partition [0, n_inputs) in order: the encoder scales each input by its λ_g.
  int next = 0;
  for (size_t g = 0; g < n.groups.size(); ++g) {
    const auto& gr = n.groups[g];
    if (gr.begin != next || gr.n <= 0)
      fail("{}: input group {} '{}': covers [{}, {}) (expected to start at {} with n > 0)", where, g, gr.name,
           gr.begin, gr.begin + gr.n, next);
    if (!finite_positive(gr.lambda))
      fail("{}: input group {} '{}': lambda = {} (expected finite and > 0)", where, g, gr.name, gr.lambda);
    next += gr.n;
  }
  if (next != n.n_inputs) fail("{}: input groups cover {} inputs (expected n_inputs = {})", where, next, n.n_inputs);
  if (n.layers.empty()) fail("{}: no layers", where);
  if (n.has_direct()) {
    const auto& D = n.direct;
    const std::string at = fmt::format("{}: direct input layer '{}'", where, D.name);
    if (D.kind != SnnLayerKind::IF) fail("{}: kind {} (expected IF)", at, kind_name(D.kind));
    if (n.n_raw_inputs() <= 0) fail("{}: n_out {} leaves no raw inputs of n_inputs = {}", at, D.n_out, n.n_inputs);
    if (D.src.empty()) fail("{}: no source segments", at);
    for (size_t s = 0; s < D.src.size(); ++s) {
      const auto& S = D.src[s];
      if (S.src != SegSource::INPUT || S.n <= 0 || S.begin < 0 || S.begin + S.n > n.n_raw_inputs())
        fail("{}: segment {}: expected raw inputs inside [0, {}), got {} [{}, {})", at, s, n.n_raw_inputs(),
             src_name(S.src), S.begin, S.begin + S.n);
    }
    if (D.W.rows() != D.fan_in() || D.W.cols() != D.n_out || D.b.size() != D.n_out)
      fail("{}: W is {}x{}, b has {} (expected {}x{}, {})", at, D.W.rows(), D.W.cols(), D.b.size(), D.fan_in(), D.n_out,
           D.n_out);
    if (!D.W.allFinite() || !D.b.allFinite()) fail("{}: a non-finite weight or bias", at);
    if (!finite_positive(D.lambda)) fail("{}: lambda = {} (expected finite and > 0)", at, D.lambda);
  }
  for (size_t l = 0; l < n.layers.size(); ++l) {
    const auto& L = n.layers[l];
    const std::string at = fmt::format("{}: layer {} '{}'", where, l, L.name);
    if (L.n_out <= 0) fail("{}: n_out = {} (expected > 0)", at, L.n_out);
    if (L.src.empty() || static_cast<int>(L.src.size()) > kMaxSegments)
      fail("{}: {} source segments (expected 1..{})", at, L.src.size(), kMaxSegments);
    for (size_t s = 0; s < L.src.size(); ++s) {
      const auto& S = L.src[s];
      if (S.n <= 0 || S.begin < 0) fail("{}: segment {}: begin {} n {} (expected begin >= 0, n > 0)", at, s, S.begin, S.n);
      if (S.src == SegSource::INPUT) {
        if (S.begin + S.n > n.n_inputs)
          fail("{}: segment {}: inputs [{}, {}) exceed n_inputs = {}", at, s, S.begin, S.begin + S.n, n.n_inputs);
      } else {
        if (S.layer < 0 || S.layer >= static_cast<int>(l))
          fail("{}: segment {}: source layer {} (expected an earlier layer, 0..{})", at, s, S.layer,
               static_cast<int>(l) - 1);
        const auto& P = n.layers[static_cast<size_t>(S.layer)];
        if (P.kind != SnnLayerKind::IF)
          fail("{}: segment {}: source layer {} is {} (only IF layers spike)", at, s, S.layer, kind_name(P.kind));
        if (S.begin + S.n > P.n_out)
          fail("{}: segment {}: neurons [{}, {}) exceed source layer {} width {}", at, s, S.begin, S.begin + S.n,
               S.layer, P.n_out);
      }
    }
    const int fi = L.fan_in();
    if (fi > num::kMaxFanIn) fail("{}: fan-in {} (expected <= {})", at, fi, num::kMaxFanIn);
    if (L.W.rows() != fi || L.W.cols() != L.n_out)
      fail("{}: W is {}x{} (expected fan_in x n_out = {}x{})", at, L.W.rows(), L.W.cols(), fi, L.n_out);
    if (L.b.size() != L.n_out) fail("{}: b has {} entries (expected n_out = {})", at, L.b.size(), L.n_out);
    if (!L.W.allFinite()) fail("{}: W has a non-finite entry", at);
    if (!L.b.allFinite()) fail("{}: b has a non-finite entry", at);
    if (!finite_positive(L.lambda)) fail("{}: lambda = {} (expected finite and > 0)", at, L.lambda);
    if (L.signed_spikes && L.kind != SnnLayerKind::IF) fail("{}: signed spikes on an OUT layer (expected IF)", at);
  }
  const auto out_ok = [&](int layer, int neuron, int width, const char* what) {
    if (layer < 0 || layer >= static_cast<int>(n.layers.size()))
      fail("{}: output map: {} layer {} (expected 0..{})", where, what, layer, n.layers.size() - 1);
    const auto& L = n.layers[static_cast<size_t>(layer)];
    if (L.kind != SnnLayerKind::OUT) fail("{}: output map: {} layer {} '{}' is not an OUT layer", where, what, layer, L.name);
    if (neuron < 0 || neuron + width > L.n_out)
      fail("{}: output map: {} neurons [{}, {}) exceed layer {} width {}", where, what, neuron, neuron + width, layer,
           L.n_out);
  };
  out_ok(n.out.sigma_layer, n.out.sigma_neuron, 1, "sigma");
  out_ok(n.out.rgb_layer, n.out.rgb_neuron, 3, "rgb");
}

namespace {

nlohmann::json layer_json(const SnnLayer& L) {
  nlohmann::json lj{{"name", L.name}, {"kind", kind_name(L.kind)}, {"n_out", L.n_out}, {"lambda", L.lambda}};
  lj["src"] = nlohmann::json::array();
  for (const auto& s : L.src)
    lj["src"].push_back({{"src", src_name(s.src)}, {"layer", s.layer}, {"begin", s.begin}, {"n", s.n}, {"rule", s.rule}});
  if (L.signed_spikes) lj["neuron"] = "signed";
  return lj;
}

nlohmann::json net_json(const SnnNetwork& n) {
  nlohmann::json j;
  j["n_inputs"] = n.n_inputs;
  j["groups"] = nlohmann::json::array();
  for (const auto& g : n.groups) j["groups"].push_back({{"name", g.name}, {"begin", g.begin}, {"n", g.n}, {"lambda", g.lambda}});
  j["layers"] = nlohmann::json::array();
  for (const auto& L : n.layers) j["layers"].push_back(layer_json(L));
  if (n.has_direct()) j["direct"] = layer_json(n.direct);
  j["out"] = {{"sigma_layer", n.out.sigma_layer},
              {"sigma_neuron", n.out.sigma_neuron},
              {"rgb_layer", n.out.rgb_layer},
              {"rgb_neuron", n.out.rgb_neuron}};
  return j;
}

// Typed accessors that name the field on failure (nlohmann's own messages do not).
const nlohmann::json& field(const nlohmann::json& j, const char* key, const std::string& at) {
  if (!j.is_object() || !j.contains(key)) fail("{}: missing field '{}'", at, key);
  return j.at(key);
}
int get_int(const nlohmann::json& j, const char* key, const std::string& at) {
  const auto& v = field(j, key, at);
  if (!v.is_number_integer()) fail("{}: field '{}' is not an integer", at, key);
  const auto x = v.get<int64_t>();
  if (x < -(int64_t{1} << 31) || x >= (int64_t{1} << 31)) fail("{}: field '{}' = {} out of range", at, key, x);
  return static_cast<int>(x);
}
double get_num(const nlohmann::json& j, const char* key, const std::string& at) {
  const auto& v = field(j, key, at);
  if (!v.is_number()) fail("{}: field '{}' is not a number", at, key);
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail("{}: field '{}' is not finite", at, key);
  return x;
}
std::string get_str(const nlohmann::json& j, const char* key, const std::string& at) {
  const auto& v = field(j, key, at);
  if (!v.is_string()) fail("{}: field '{}' is not a string", at, key);
  return v.get<std::string>();
}
const nlohmann::json& get_arr(const nlohmann::json& j, const char* key, const std::string& at) {
  const auto& v = field(j, key, at);
  if (!v.is_array()) fail("{}: field '{}' is not an array", at, key);
  return v;
}

SnnLayer layer_from_json(const nlohmann::json& lj, const safetensors::File& f, const std::string& la,
                         const std::string& wn, const std::string& bn, const std::string& path,
                         std::set<std::string>& used) {
  SnnLayer L;
  L.name = get_str(lj, "name", la);
  const auto kind = get_str(lj, "kind", la);
  if (kind == "IF") L.kind = SnnLayerKind::IF;
  else if (kind == "OUT") L.kind = SnnLayerKind::OUT;
  else fail("{}: field 'kind' = '{}' (expected IF or OUT)", la, kind);
  L.n_out = get_int(lj, "n_out", la);
  L.lambda = get_num(lj, "lambda", la);
  if (lj.contains("neuron")) {
    const auto neuron = get_str(lj, "neuron", la);
    if (neuron != "signed") fail("{}: field 'neuron' = '{}' (expected signed, or no field for IF)", la, neuron);
    L.signed_spikes = true;
  }
  const auto& src = get_arr(lj, "src", la);
  for (size_t s = 0; s < src.size(); ++s) {
    const std::string sa = fmt::format("{}.src[{}]", la, s);
    SnnSegment S;
    const auto kind_s = get_str(src[s], "src", sa);
    if (kind_s == "input") S.src = SegSource::INPUT;
    else if (kind_s == "layer") S.src = SegSource::LAYER;
    else fail("{}: field 'src' = '{}' (expected input or layer)", sa, kind_s);
    S.layer = get_int(src[s], "layer", sa);
    S.begin = get_int(src[s], "begin", sa);
    S.n = get_int(src[s], "n", sa);
    S.rule = get_str(src[s], "rule", sa);
    L.src.push_back(S);
  }
  if (L.n_out <= 0) fail("{}: n_out = {} (expected > 0)", la, L.n_out);
  const auto& W = f.at(wn, path);
  const auto& b = f.at(bn, path);
  used.insert(wn);
  used.insert(bn);
  const int fi = L.fan_in();
  if (W.shape != std::vector<int64_t>{fi, L.n_out})
    fail("{}: tensor {}: shape [{}] (expected [{}, {}] = fan_in x n_out)", path, wn, fmt::join(W.shape, ", "), fi,
         L.n_out);
  if (b.shape != std::vector<int64_t>{L.n_out})
    fail("{}: tensor {}: shape [{}] (expected [{}])", path, bn, fmt::join(b.shape, ", "), L.n_out);
  const auto wv = W.as_f64(path + ": " + wn);
  const auto bv = b.as_f64(path + ": " + bn);
  for (size_t i = 0; i < wv.size(); ++i)
    if (!std::isfinite(wv[i])) fail("{}: tensor {}: element {} is not finite", path, wn, i);
  for (size_t i = 0; i < bv.size(); ++i)
    if (!std::isfinite(bv[i])) fail("{}: tensor {}: element {} is not finite", path, bn, i);
  L.W = Eigen::Map<const MatrixXd>(wv.data(), fi, L.n_out);
  L.b = Eigen::Map<const Eigen::VectorXd>(bv.data(), L.n_out);
  return L;
}

SnnNetwork net_from_json(const nlohmann::json& j, const safetensors::File& f, size_t k, const std::string& path,
                         std::set<std::string>& used) {
  const std::string at = fmt::format("{}: metadata nets[{}]", path, k);
  SnnNetwork n;
  n.n_inputs = get_int(j, "n_inputs", at);
  const auto& groups = get_arr(j, "groups", at);
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::string ga = fmt::format("{}.groups[{}]", at, g);
    n.groups.push_back({get_str(groups[g], "name", ga), get_int(groups[g], "begin", ga), get_int(groups[g], "n", ga),
                        get_num(groups[g], "lambda", ga)});
  }
  const auto& layers = get_arr(j, "layers", at);
  for (size_t l = 0; l < layers.size(); ++l)
    n.layers.push_back(layer_from_json(layers[l], f, fmt::format("{}.layers[{}]", at, l), tensor_name(k, l, "W"),
                                       tensor_name(k, l, "b"), path, used));
  if (j.contains("direct"))
    n.direct = layer_from_json(j["direct"], f, at + ".direct", fmt::format("net{}.direct.W", k),
                               fmt::format("net{}.direct.b", k), path, used);
  const auto& o = field(j, "out", at);
  const std::string oa = at + ".out";
  n.out.sigma_layer = get_int(o, "sigma_layer", oa);
  n.out.sigma_neuron = get_int(o, "sigma_neuron", oa);
  n.out.rgb_layer = get_int(o, "rgb_layer", oa);
  n.out.rgb_neuron = get_int(o, "rgb_neuron", oa);
  verify(n, at);
  return n;
}

void verify_model(const SnnModel& m, const std::string& at) {
  if (m.nets.empty() || m.nets.size() > 2) fail("{}: {} networks (expected 1 coarse, optionally 1 fine)", at, m.nets.size());
  if (m.T < 1 || m.T > kMaxT) fail("{}: T = {} (expected 1..{})", at, m.T, kMaxT);
  if (m.t_temp < 1 || m.t_temp > m.T) fail("{}: t_temp = {} (expected 1..T = {})", at, m.t_temp, m.T);
  if (m.coding != "poisson" && m.coding != "deterministic")
    fail("{}: coding = '{}' (expected poisson or deterministic)", at, m.coding);
  if (!std::isfinite(m.tau) || m.tau < 0) fail("{}: tau = {} (expected finite and >= 0)", at, m.tau);
}

bool has_signed(const SnnModel& m) {
  for (const auto& n : m.nets)
    for (const auto& L : n.layers)
      if (L.signed_spikes) return true;
  return false;
}

}  // namespace

void save_snn(const std::string& path, const SnnModel& m) {
  verify_model(m, path);
  const int version = has_signed(m) ? kVersionSigned : kVersion;
  safetensors::File f;
  nlohmann::json j;
  j["version"] = version;
  j["T"] = m.T;
  j["t_temp"] = m.t_temp;
  j["coding"] = m.coding;
  j["seed"] = m.seed;
  j["tau"] = m.tau;
  j["meta"] = m.meta;
  j["nets"] = nlohmann::json::array();
  for (size_t k = 0; k < m.nets.size(); ++k) {
    const auto& n = m.nets[k];
    verify(n, fmt::format("{}: net {}", path, k));
    j["nets"].push_back(net_json(n));
    for (size_t l = 0; l < n.layers.size(); ++l) {
      const auto& L = n.layers[l];
      std::vector<double> w(L.W.data(), L.W.data() + L.W.size());  // row-major: fan_in x n_out
      std::vector<double> b(L.b.data(), L.b.data() + L.b.size());
      f.tensors[tensor_name(k, l, "W")] = safetensors::Tensor::from_f64({L.W.rows(), L.W.cols()}, w);
      f.tensors[tensor_name(k, l, "b")] = safetensors::Tensor::from_f64({L.b.size()}, b);
    }
    if (n.has_direct()) {
      const auto& D = n.direct;
      std::vector<double> w(D.W.data(), D.W.data() + D.W.size());
      std::vector<double> b(D.b.data(), D.b.data() + D.b.size());
      f.tensors[fmt::format("net{}.direct.W", k)] = safetensors::Tensor::from_f64({D.W.rows(), D.W.cols()}, w);
      f.tensors[fmt::format("net{}.direct.b", k)] = safetensors::Tensor::from_f64({D.b.size()}, b);
    }
  }
  f.metadata["format"] = kFormat;
  f.metadata["version"] = std::to_string(version);
  f.metadata["snn"] = j.dump();
  safetensors::write(path, f);
}

SnnModel load_snn(const std::string& path) {
  const auto f = safetensors::read(path);
  const auto meta_at = [&](const char* k) -> const std::string& {
    auto it = f.metadata.find(k);
    if (it == f.metadata.end()) fail("{}: __metadata__ has no '{}' (not an SNN file; expected format {})", path, k, kFormat);
    return it->second;
  };
  if (meta_at("format") != kFormat)
    fail("{}: __metadata__ format = '{}' (expected {})", path, meta_at("format"), kFormat);
  const std::string& ver = meta_at("version");
  if (ver != std::to_string(kVersion) && ver != std::to_string(kVersionSigned))
    fail("{}: __metadata__ version = '{}' (expected {} or {})", path, ver, kVersion, kVersionSigned);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(meta_at("snn"));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: __metadata__ snn is not valid JSON: {}", path, e.what());
  }
  const std::string at = path + ": metadata";
  if (std::to_string(get_int(j, "version", at)) != ver) fail("{}: version (expected {}, as __metadata__)", at, ver);
  SnnModel m;
  m.T = get_int(j, "T", at);
  m.t_temp = get_int(j, "t_temp", at);
  m.coding = get_str(j, "coding", at);
  const auto& seed = field(j, "seed", at);
  if (!seed.is_number_unsigned() || seed.get<uint64_t>() > 0xFFFFFFFFu) fail("{}: field 'seed' is not a u32", at);
  m.seed = seed.get<uint32_t>();
  m.tau = get_num(j, "tau", at);
  if (j.contains("meta")) m.meta = j["meta"];
  std::set<std::string> used;
  const auto& nets = get_arr(j, "nets", at);
  for (size_t k = 0; k < nets.size(); ++k) m.nets.push_back(net_from_json(nets[k], f, k, path, used));
  verify_model(m, at);
  const bool sgn = has_signed(m);
  if (sgn != (ver == std::to_string(kVersionSigned)))
    fail("{}: version {} with{} signed layers (version {} is the one with them)", at, ver, sgn ? "" : "out", kVersionSigned);
  for (const auto& [name, t] : f.tensors)
    if (!used.count(name)) fail("{}: unexpected tensor '{}' (not named by the metadata)", path, name);
  return m;
}

}  // namespace spikenerf::ir
