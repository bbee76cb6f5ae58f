#include "compiler/frontends/lower.hpp"

#include "compiler/passes/fold_linear.hpp"
#include "workloads/io/error.hpp"

#include <cmath>
#include <functional>

namespace spikenerf::frontends {

using ir::OpKind;

void mark_spiking(ir::Graph& g) {
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    if (g.nodes[i].kind != OpKind::LINEAR) continue;
    const auto u = g.users(static_cast<int>(i));
    const std::string at = fmt::format("{}: linear '{}'", g.name, g.nodes[i].name);
    if (u.size() == 1 && g.nodes[static_cast<size_t>(u[0])].kind == OpKind::HEAD) {
      g.nodes[i].kind = OpKind::OUT;  // Eq. 14: integrate-only output layer
      continue;
    }
    if (u.size() != 1 || g.nodes[static_cast<size_t>(u[0])].kind != OpKind::RELU)
      fail("{}: has no ReLU and no head after it, so it cannot become an IF or OUT layer (run fold_linear)", at);
    const int relu = u[0];
    int last = relu;
    double alpha = std::numeric_limits<double>::infinity();
    const auto ur = g.users(relu);
    if (ur.size() == 1 && g.nodes[static_cast<size_t>(ur[0])].kind == OpKind::CLIP) {
      const auto& c = g.nodes[static_cast<size_t>(ur[0])];
      if (c.lo > 0) fail("{}: clip [{}, {}] after ReLU: only [0, α] (TCL) is supported", at, c.lo, c.hi);
      alpha = c.hi;
      last = ur[0];
    }
    // The IF node takes the place of the last node of the pattern; the others become dead.
    ir::GNode& L = g.nodes[static_cast<size_t>(last)];
    ir::GNode lin = g.nodes[i];
    lin.kind = OpKind::IF;
    lin.alpha = alpha;
    lin.name = g.nodes[i].name;
    L = std::move(lin);
    (void)L;
    // Operands of the moved node still point before it (the pattern is a chain).
  }
  passes::remove_dead(g);
  ir::verify(g, g.name);
}

passes::AnnGraph to_ann_graph(const ir::Graph& g, const std::string& prefix, bool folded) {
  ir::verify(g, g.name);
  passes::AnnGraph a;
  a.folded_feature = folded;
  ir::SnnNetwork& n = a.net;
  n.n_inputs = g.n_inputs;
  std::vector<int> layer_of(g.nodes.size(), -1);
  for (size_t i = 0; i < g.nodes.size(); ++i)
    if (g.nodes[i].kind == OpKind::INPUT)
      n.groups.push_back({g.nodes[i].name, g.nodes[i].input_begin, g.nodes[i].width, 1.0});
  std::sort(n.groups.begin(), n.groups.end(), [](const auto& x, const auto& y) { return x.begin < y.begin; });
  // Which nodes the σ head depends on (the trunk).
  std::vector<char> trunk(g.nodes.size(), 0);
  const int sh = g.head("sigma"), rh = g.head("rgb");
  trunk[static_cast<size_t>(sh)] = 1;
  for (size_t i = g.nodes.size(); i-- > 0;)
    if (trunk[i])
      for (int x : g.nodes[i].in) trunk[static_cast<size_t>(x)] = 1;
  // Segments of columns [b, b+k) of node id.
  std::function<void(int, int, int, std::vector<ir::SnnSegment>&)> resolve = [&](int id, int b, int k,
                                                                                 std::vector<ir::SnnSegment>& out) {
    const ir::GNode& x = g.nodes[static_cast<size_t>(id)];
    switch (x.kind) {
      case OpKind::INPUT: out.push_back({ir::SegSource::INPUT, 0, x.input_begin + b, k, ""}); break;
      case OpKind::IF: out.push_back({ir::SegSource::LAYER, layer_of[static_cast<size_t>(id)], b, k, ""}); break;
      case OpKind::SLICE: resolve(x.in[0], x.slice_begin + b, k, out); break;
      case OpKind::CONCAT: {
        int c0 = 0;
        for (int op : x.in) {
          const int w = g.nodes[static_cast<size_t>(op)].width;
          const int lo = std::max(b, c0), hi = std::min(b + k, c0 + w);
          if (lo < hi) resolve(op, lo - c0, hi - lo, out);
          c0 += w;
        }
        break;
      }
      default:
        fail("{}: '{}' ({}) feeds a layer but is not an input, IF layer, slice or concat", g.name, x.name,
             ir::to_string(x.kind));
    }
  };
  int n_trunk = 0, n_view = 0;
  for (size_t i = 0; i < g.nodes.size(); ++i) if (g.nodes[i].kind == OpKind::IF && !trunk[i]) ++n_view;
  int k_view = 0;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const ir::GNode& x = g.nodes[i];
    if (x.kind != OpKind::IF && x.kind != OpKind::OUT) continue;
    ir::SnnLayer L;
    if (x.kind == OpKind::IF) {
      L.kind = ir::SnnLayerKind::IF;
      L.name = trunk[i] ? fmt::format("trunk{}", n_trunk++) : (n_view == 1 ? "view" : fmt::format("view{}", k_view++));
    } else {
      L.kind = ir::SnnLayerKind::OUT;
      const int h = g.users(static_cast<int>(i))[0];
      L.name = g.nodes[static_cast<size_t>(h)].head;
    }
    L.name = prefix + "." + L.name;
    L.n_out = x.width;
    // Split the input into per-group / per-layer segments, ignoring pure concats.
    resolve(x.in[0], 0, g.nodes[static_cast<size_t>(x.in[0])].width, L.src);
    L.W = x.W.transpose();  // fan_in × n_out, rows in segment order
    L.b = x.b;
    L.lambda = 1.0;
    layer_of[i] = static_cast<int>(n.layers.size());
    n.layers.push_back(std::move(L));
    a.alpha.push_back(x.kind == OpKind::IF ? x.alpha : std::numeric_limits<double>::infinity());
  }
  n.out.sigma_layer = layer_of[static_cast<size_t>(g.nodes[static_cast<size_t>(sh)].in[0])];
  n.out.rgb_layer = layer_of[static_cast<size_t>(g.nodes[static_cast<size_t>(rh)].in[0])];
  n.out.sigma_neuron = 0;
  n.out.rgb_neuron = 0;
  if (n.out.sigma_layer < 0 || n.out.rgb_layer < 0) fail("{}: a head does not sit on an OUT layer", g.name);
  ir::verify(n, "to_ann_graph " + prefix);
  return a;
}

uint64_t graph_macs(const ir::Graph& g) {
  uint64_t m = 0;
  for (const auto& x : g.nodes)
    if (x.kind == OpKind::LINEAR || x.kind == OpKind::IF || x.kind == OpKind::OUT)
      m += static_cast<uint64_t>(x.W.rows()) * static_cast<uint64_t>(x.W.cols());
  return m;
}

nerf::NetEval graph_eval(const std::vector<ir::Graph>& graphs) {
  std::vector<passes::AnnGraph> nets;
  for (size_t k = 0; k < graphs.size(); ++k) {
    ir::Graph g = graphs[k];
    const int folds = passes::fold_linear(g);
    mark_spiking(g);
    nets.push_back(to_ann_graph(g, k == 0 ? "coarse" : "fine", folds > 0));
  }
  return [nets](int net, const nerf::MatrixXf& gx, const nerf::MatrixXf& gd) {
    if (net < 0 || static_cast<size_t>(net) >= nets.size()) fail("graph_eval: network {} requested, {} given", net, nets.size());
    const passes::AnnGraph& a = nets[static_cast<size_t>(net)];
    Eigen::MatrixXd in(gx.rows(), gx.cols() + gd.cols());
    in << gx.cast<double>(), gd.cast<double>();
    const auto act = passes::ann_forward(a, in);
    nerf::MatrixXf out(in.rows(), 4);
    out.col(0) = act[static_cast<size_t>(a.net.out.sigma_layer)].col(a.net.out.sigma_neuron).cast<float>();
    out.rightCols(3) = act[static_cast<size_t>(a.net.out.rgb_layer)].middleCols(a.net.out.rgb_neuron, 3).cast<float>();
    return out;
  };
}

FrontendResult convert_graphs(std::vector<ir::Graph> graphs, const std::vector<Eigen::MatrixXd>& calib_inputs,
                              const passes::ConvertSpec& spec, const nlohmann::json& meta) {
  if (graphs.empty() || graphs.size() > 2) fail("convert_graphs: {} networks (expected 1 or 2)", graphs.size());
  if (calib_inputs.size() < graphs.size())
    fail("convert_graphs: {} calibration sets for {} networks", calib_inputs.size(), graphs.size());
  FrontendResult r;
  r.snn.T = spec.T;
  r.snn.t_temp = spec.t_temp;
  r.snn.coding = spec.coding;
  r.snn.seed = spec.seed;
  r.snn.tau = spec.tau;
  r.snn.meta = meta;
  nlohmann::json conv = nlohmann::json::array();
  for (size_t k = 0; k < graphs.size(); ++k) {
    ir::Graph& g = graphs[k];
    ir::verify(g, g.name);
    const int folds = passes::fold_linear(g);
    mark_spiking(g);
    const auto a = to_ann_graph(g, k == 0 ? "coarse" : "fine", folds > 0);
    const auto cal = passes::calibrate(a, calib_inputs[k], spec.method, spec.T);
    r.snn.nets.push_back(passes::convert_network(a, cal, spec.custom_norm));
    if (spec.bias_shift) passes::shift_biases(r.snn.nets.back(), spec.T);
    nlohmann::json cj = passes::to_json(cal);
    cj["folded_feature"] = folds > 0;
    conv.push_back(cj);
    r.folds.push_back(folds);
    r.graphs.push_back(g);
  }
  r.snn.meta["lambda_method"] = passes::lambda_method_name(spec.method);
  r.snn.meta["custom_norm"] = spec.custom_norm;
  r.snn.meta["bias_shift"] = spec.bias_shift;
  r.snn.meta["v_th"] = 1.0;
  r.snn.meta["calibration"] = conv;
  return r;
}

}  // namespace spikenerf::frontends
