#include "compiler/passes/convert.hpp"

#include "workloads/io/error.hpp"

#include <cmath>

namespace spikenerf::passes {

namespace {

struct BlockRule {
  double scale = 1;
  std::string rule;
};

const ir::InputGroup& group_of(const ir::SnnNetwork& n, const ir::SnnSegment& s) {
  for (const auto& g : n.groups)
    if (s.begin >= g.begin && s.begin + s.n <= g.begin + g.n) return g;
  fail("convert: input segment [{}, {}) spans more than one input group", s.begin, s.begin + s.n);
}

}  // namespace

ir::SnnNetwork convert_network(const AnnGraph& ann, const Calibration& cal, bool custom_norm) {
  const auto& a = ann.net;
  if (cal.layers.size() != a.layers.size() || cal.groups.size() != a.groups.size())
    fail("convert: calibration has {} layers and {} groups (expected {} and {})", cal.layers.size(), cal.groups.size(),
         a.layers.size(), a.groups.size());
  ir::SnnNetwork s = a;
  for (size_t g = 0; g < s.groups.size(); ++g) s.groups[g].lambda = cal.groups[g].lambda;
  for (size_t l = 0; l < s.layers.size(); ++l)
    s.layers[l].lambda = s.layers[l].kind == ir::SnnLayerKind::IF ? cal.layers[l].lambda : 1.0;

  for (size_t l = 0; l < s.layers.size(); ++l) {
    auto& L = s.layers[l];
    const bool out = L.kind == ir::SnnLayerKind::OUT;
    const double lam = L.lambda;  // 1 for OUT: Eq. 15 is Eq. 13 with λ_L = 1
    bool has_layer_src = false, has_input_src = false;
    double lam_prev = 1;
    for (const auto& seg : L.src) {
      if (seg.src == ir::SegSource::LAYER) {
        has_layer_src = true;
        lam_prev = s.layers[static_cast<size_t>(seg.layer)].lambda;
      } else {
        has_input_src = true;
      }
    }
    const bool concat = has_layer_src && has_input_src;  // stage-2 / stage-3 layer of Fig. 2
    int row = 0;
    for (auto& seg : L.src) {
      BlockRule r;
      if (seg.src == ir::SegSource::LAYER) {
        const double lp = s.layers[static_cast<size_t>(seg.layer)].lambda;
        r.scale = lp / lam;
        r.rule = out ? "Eq.15 W*l_prev" : (concat ? "Eq.19 W*l_prev/l" : "Eq.13 W*l_prev/l");
      } else {
        const double lg = group_of(s, seg).lambda;
        if (concat && !custom_norm) {
          r.scale = lam_prev / lam;  // Fig. 11 ablation: inserted inputs treated as the previous layer
          r.rule = "no-custom-norm W*l_prev/l";
        } else {
          r.scale = lg / lam;
          r.rule = out ? "Eq.15 W*l_in" : (concat ? "Eq.20 W*l_in/l" : "Eq.18 W*l_in/l");
        }
      }
      L.W.middleRows(row, seg.n) *= r.scale;
      seg.rule = fmt::format("{} = {:.9g}", r.rule, r.scale);
      row += seg.n;
    }
    if (!out) L.b /= lam;  // Eq. 13/18/19/20: b/λ_l; Eq. 15: output bias unchanged
  }
  ir::verify(s, "convert");
  return s;
}

void shift_biases(ir::SnnNetwork& n, int T) {
  if (T < 1) fail("convert: bias shift for T = {} (expected T >= 1)", T);
  for (auto& L : n.layers)
    if (L.kind == ir::SnnLayerKind::IF) L.b.array() += 0.5 / T;
}

void make_direct_input(ir::SnnNetwork& n) {
  if (n.has_direct()) fail("convert: the network already has a direct input layer");
  const ir::SnnLayer& L0 = n.layers.at(0);
  if (L0.kind != ir::SnnLayerKind::IF) fail("convert: direct input layer: layer 0 '{}' is not an IF layer", L0.name);
  for (const auto& s : L0.src)
    if (s.src != ir::SegSource::INPUT)
      fail("convert: direct input layer: layer 0 '{}' reads a layer (expected raw inputs only)", L0.name);
  const int raw = n.n_inputs, h = L0.n_out;
  n.direct = L0;
  n.layers.erase(n.layers.begin());
  // The first layer's spikes are now inputs [raw, raw + h), rates in threshold units (λ = 1).
  for (auto& L : n.layers)
    for (auto& s : L.src) {
      if (s.src != ir::SegSource::LAYER) continue;
      if (s.layer == 0) {
        s.src = ir::SegSource::INPUT;
        s.begin += raw;
        s.layer = 0;
      } else {
        --s.layer;
      }
    }
  n.groups.push_back({"direct", raw, h, 1.0});
  n.n_inputs = raw + h;
  --n.out.sigma_layer;
  --n.out.rgb_layer;
  ir::verify(n, "convert: direct input layer");
}

ConvertSpec effective_spec(const nerf::Model& m, const ConvertSpec& spec) {
  ConvertSpec s = spec;
  const int L = m.coarse.cfg.levels;
  if (m.fine && m.fine->cfg.levels != L)
    fail("convert: coarse levels {} and fine levels {} differ (one activation per model)", L, m.fine->cfg.levels);
  if (L > 0) {
    s.method = LambdaMethod::TCL;
    s.bias_shift = true;
  }
  return s;
}

ir::SnnModel convert(const nerf::Model& m, const std::vector<Eigen::MatrixXd>& calib_inputs, const ConvertSpec& spec_in,
                     ConvertStats* stats) {
  const ConvertSpec spec = effective_spec(m, spec_in);
  if (spec.T < 1 || spec.t_temp < 1 || spec.t_temp > spec.T)
    fail("convert: T = {}, t_temp = {} (expected 1 <= t_temp <= T)", spec.T, spec.t_temp);
  if (spec.coding != "poisson" && spec.coding != "deterministic")
    fail("convert: coding '{}' (expected poisson or deterministic)", spec.coding);
  std::vector<const nerf::Network*> nets{&m.coarse};
  if (m.fine) nets.push_back(&*m.fine);
  if (calib_inputs.size() < nets.size())
    fail("convert: {} calibration sets for {} networks", calib_inputs.size(), nets.size());
  ir::SnnModel out;
  out.T = spec.T;
  out.t_temp = spec.t_temp;
  out.coding = spec.coding;
  out.seed = spec.seed;
  out.tau = spec.tau;
  ConvertStats st;
  nlohmann::json conv = nlohmann::json::array();
  for (size_t k = 0; k < nets.size(); ++k) {
    const auto g = ann_graph(*nets[k], m.pe, k == 0 ? "coarse" : "fine");
    const auto cal = calibrate(g, calib_inputs[k], spec.method, spec.T);
    out.nets.push_back(convert_network(g, cal, spec.custom_norm));
    if (spec.bias_shift) shift_biases(out.nets.back(), spec.T);
    if (spec.direct_input) make_direct_input(out.nets.back());
    if (spec.signed_spikes)
      for (auto& L : out.nets.back().layers) L.signed_spikes = L.kind == ir::SnnLayerKind::IF;
    st.calib.push_back(cal);
    st.ann_macs.push_back(ann_macs_per_sample(*nets[k]));
    st.snn_synapses.push_back(graph_macs_per_sample(out.nets.back()));
    nlohmann::json cj = to_json(cal);
    cj["folded_feature"] = g.folded_feature;
    cj["ann_macs_per_sample"] = st.ann_macs.back();
    cj["snn_synapses_per_sample"] = st.snn_synapses.back();
    conv.push_back(cj);
  }
  auto& meta = out.meta;
  meta["preset"] = m.preset;
  meta["pe"] = {{"lx", m.pe.lx}, {"ld", m.pe.ld}, {"identity", m.pe.identity}};
  meta["near"] = m.near;
  meta["far"] = m.far;
  meta["white_bkgd"] = m.white_bkgd;
  meta["n_coarse"] = m.n_coarse;
  meta["n_fine"] = m.fine ? m.n_fine : 0;
  meta["macs_per_sample"] = st.ann_macs;
  meta["relu_feature"] = m.coarse.cfg.relu_feature;
  meta["lambda_method"] = lambda_method_name(spec.method);
  meta["custom_norm"] = spec.custom_norm;
  meta["bias_shift"] = spec.bias_shift;
  if (spec.direct_input) meta["input_layer"] = "direct";  // absent: spiking (older files unchanged)
  if (spec.signed_spikes) meta["neuron"] = "signed";  // absent: the paper's IF neuron
  if (m.coarse.cfg.levels > 0)
    meta["qcfs"] = {{"levels", m.coarse.cfg.levels},
                    {"lambda", "trained QCFS lambda (tcl)"},
                    {"initial_membrane", "V_th/2 as the bias shift V_th/(2T) per step"}};
  meta["v_th"] = 1.0;
  meta["calibration"] = conv;
  if (!m.provenance.is_null()) meta["ann_provenance"] = m.provenance;
  if (stats) *stats = std::move(st);
  return out;
}

}  // namespace spikenerf::passes
