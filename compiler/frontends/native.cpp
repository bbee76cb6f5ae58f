#include "compiler/frontends/native.hpp"

#include "workloads/io/error.hpp"

namespace spikenerf::frontends {

using ir::GNode;
using ir::OpKind;

void add_input_groups(ir::Graph& g, const nerf::PEConfig& pe, int& gx, int& gd) {
  const int nx = pe.n_x(), nd = pe.n_d();
  g.n_inputs = nx + nd;
  auto input = [&](const char* name, int begin, int n) {
    GNode x;
    x.kind = OpKind::INPUT;
    x.name = name;
    x.input_begin = begin;
    x.width = n;
    return g.add(std::move(x));
  };
  auto concat = [&](const char* name, std::vector<int> in) {
    GNode c;
    c.kind = OpKind::CONCAT;
    c.name = name;
    for (int i : in) c.width += g.nodes[static_cast<size_t>(i)].width;
    c.in = std::move(in);
    return g.add(std::move(c));
  };
  if (pe.identity) {
    std::vector<int> xs{input("x_id", 0, 3)}, ds{input("d_id", nx, 3)};
    if (pe.lx > 0) xs.push_back(input("x_pe", 3, nx - 3));
    if (pe.ld > 0) ds.push_back(input("d_pe", nx + 3, nd - 3));
    gx = concat("gamma_x", xs);
    gd = concat("gamma_d", ds);
  } else {
    gx = input("gx", 0, nx);
    gd = input("gd", nx, nd);
  }
}

ir::Graph graph_from_network(const nerf::Network& net, const nerf::PEConfig& pe, const std::string& name) {
  ir::Graph g;
  g.name = name;
  int gx = -1, gd = -1;
  add_input_groups(g, pe, gx, gd);
  auto linear = [&](const std::string& nm, const nerf::Dense& d, int in) {
    GNode l;
    l.kind = OpKind::LINEAR;
    l.name = nm;
    l.in = {in};
    l.width = d.out();
    l.W = d.W.cast<double>();
    l.b = d.b.cast<double>();
    return g.add(std::move(l));
  };
  auto unary = [&](OpKind k, const std::string& nm, int in, double hi = 0) {
    GNode u;
    u.kind = k;
    u.name = nm;
    u.in = {in};
    u.width = g.nodes[static_cast<size_t>(in)].width;
    if (k == OpKind::CLIP) {
      u.lo = 0;
      u.hi = hi;
    }
    return g.add(std::move(u));
  };
  auto concat = [&](const std::string& nm, std::vector<int> in) {
    GNode c;
    c.kind = OpKind::CONCAT;
    c.name = nm;
    for (int i : in) c.width += g.nodes[static_cast<size_t>(i)].width;
    c.in = std::move(in);
    return g.add(std::move(c));
  };
  auto head = [&](const char* which, const char* act, int in) {
    GNode h;
    h.kind = OpKind::HEAD;
    h.name = which;
    h.head = which;
    h.activation = act;
    h.in = {in};
    h.width = g.nodes[static_cast<size_t>(in)].width;
    return g.add(std::move(h));
  };
  // TCL: ReLU then clip to [0, α] on every clipped layer (Network::alpha order).
  size_t ai = 0;
  auto act = [&](const std::string& nm, int x) {
    if (ai >= net.alpha.size()) fail("{}: fewer TCL alphas than clipped layers", name);
    const int r = unary(OpKind::RELU, nm + ".relu", x);
    return unary(OpKind::CLIP, nm + ".clip", r, static_cast<double>(net.alpha[ai++]));
  };
  int h = gx;
  for (size_t t = 0; t < net.trunk.size(); ++t) {
    const std::string nm = fmt::format("trunk{}", t);
    if (t > 0 && static_cast<int>(t) == net.cfg.d1) h = concat(nm + ".skip", {gx, h});  // nerf-pytorch: [γ(x), h]
    h = act(nm, linear(nm, net.trunk[t], h));
  }
  head("sigma", "relu", linear("sigma", net.sigma, h));
  int f = linear("feature", net.feature, h);
  if (net.cfg.relu_feature) f = act("feature", f);
  const int v = act("view", linear("view", net.view, concat("view.in", {f, gd})));
  head("rgb", "sigmoid", linear("rgb", net.rgb, v));
  ir::verify(g, name);
  return g;
}

}  // namespace spikenerf::frontends
