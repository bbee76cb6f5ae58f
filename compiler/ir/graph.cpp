#include "compiler/ir/graph.hpp"

#include "workloads/io/error.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace spikenerf::ir {

const char* to_string(OpKind k) {
  switch (k) {
    case OpKind::INPUT: return "input";
    case OpKind::LINEAR: return "linear";
    case OpKind::RELU: return "relu";
    case OpKind::CLIP: return "clip";
    case OpKind::CONCAT: return "concat";
    case OpKind::SLICE: return "slice";
    case OpKind::IF: return "if";
    case OpKind::OUT: return "out";
    case OpKind::HEAD: return "head";
  }
  return "?";
}

int Graph::add(GNode n) {
  nodes.push_back(std::move(n));
  return static_cast<int>(nodes.size()) - 1;
}

std::vector<int> Graph::users(int id) const {
  std::vector<int> u;
  for (size_t i = 0; i < nodes.size(); ++i)
    for (int x : nodes[i].in)
      if (x == id) {
        u.push_back(static_cast<int>(i));
        break;
      }
  return u;
}

int Graph::head(const std::string& which) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].kind == OpKind::HEAD && nodes[i].head == which) return static_cast<int>(i);
  return -1;
}

void verify(const Graph& g, const std::string& where) {
  std::vector<int> covered(static_cast<size_t>(std::max(g.n_inputs, 0)), 0);
  int sigma = 0, rgb = 0;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const GNode& n = g.nodes[i];
    const std::string at = fmt::format("{}: node {} '{}' ({})", where, i, n.name, to_string(n.kind));
    for (int x : n.in)
      if (x < 0 || x >= static_cast<int>(i)) fail("{}: operand {} is not an earlier node", at, x);
    auto in_w = [&](size_t k) { return g.nodes[static_cast<size_t>(n.in[k])].width; };
    auto arity = [&](size_t k) {
      if (n.in.size() != k) fail("{}: {} operands (expected {})", at, n.in.size(), k);
    };
    if (n.width <= 0) fail("{}: width {} (expected > 0)", at, n.width);
    switch (n.kind) {
      case OpKind::INPUT:
        arity(0);
        if (n.input_begin < 0 || n.input_begin + n.width > g.n_inputs)
          fail("{}: inputs [{}, {}) outside [0, {})", at, n.input_begin, n.input_begin + n.width, g.n_inputs);
        for (int k = n.input_begin; k < n.input_begin + n.width; ++k)
          if (covered[static_cast<size_t>(k)]++) fail("{}: input {} is already in another group", at, k);
        break;
      case OpKind::LINEAR:
      case OpKind::IF:
      case OpKind::OUT:
        arity(1);
        if (n.W.rows() != n.width || n.W.cols() != in_w(0) || n.b.size() != n.width)
          fail("{}: W is {}x{}, b {} (expected {}x{}, {})", at, n.W.rows(), n.W.cols(), n.b.size(), n.width, in_w(0),
               n.width);
        if (!n.W.allFinite() || !n.b.allFinite()) fail("{}: non-finite weight or bias", at);
        break;
      case OpKind::RELU:
      case OpKind::CLIP:
      case OpKind::HEAD:
        arity(1);
        if (in_w(0) != n.width) fail("{}: width {} but its operand has {}", at, n.width, in_w(0));
        if (n.kind == OpKind::CLIP && !(n.lo <= n.hi)) fail("{}: clip range [{}, {}]", at, n.lo, n.hi);
        if (n.kind == OpKind::HEAD) {
          if (n.head == "sigma") {
            ++sigma;
            if (n.width != 1) fail("{}: sigma head has width {} (expected 1)", at, n.width);
          } else if (n.head == "rgb") {
            ++rgb;
            if (n.width != 3) fail("{}: rgb head has width {} (expected 3)", at, n.width);
          } else {
            fail("{}: head '{}' (expected sigma or rgb)", at, n.head);
          }
        }
        break;
      case OpKind::CONCAT: {
        if (n.in.empty()) fail("{}: no operands", at);
        int w = 0;
        for (size_t k = 0; k < n.in.size(); ++k) w += in_w(k);
        if (w != n.width) fail("{}: width {} but its operands sum to {}", at, n.width, w);
        break;
      }
      case OpKind::SLICE:
        arity(1);
        if (n.slice_begin < 0 || n.slice_begin + n.width > in_w(0))
          fail("{}: columns [{}, {}) outside its operand's {}", at, n.slice_begin, n.slice_begin + n.width, in_w(0));
        break;
    }
  }
  for (int k = 0; k < g.n_inputs; ++k)
    if (!covered[static_cast<size_t>(k)]) fail("{}: input {} is in no input group", where, k);
  if (sigma != 1 || rgb != 1) fail("{}: {} sigma and {} rgb heads (expected one each)", where, sigma, rgb);
}

std::string to_text(const Graph& g) {
  std::string s = fmt::format("graph {} inputs {}\n", g.name, g.n_inputs);
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const GNode& n = g.nodes[i];
    std::string ops;
    for (int x : n.in) ops += (ops.empty() ? "%" : ", %") + std::to_string(x);
    s += fmt::format("  %{} = {} {}({}) width {}", i, to_string(n.kind), n.name, ops, n.width);
    switch (n.kind) {
      case OpKind::INPUT: s += fmt::format(" inputs [{}, {})", n.input_begin, n.input_begin + n.width); break;
      case OpKind::LINEAR:
      case OpKind::IF:
      case OpKind::OUT:
        s += fmt::format(" W {}x{} max|W| {:.6g}", n.W.rows(), n.W.cols(), n.W.size() ? n.W.cwiseAbs().maxCoeff() : 0.0);
        if (n.kind == OpKind::IF) s += fmt::format(" alpha {}", n.alpha);
        break;
      case OpKind::CLIP: s += fmt::format(" [{}, {}]", n.lo, n.hi); break;
      case OpKind::SLICE: s += fmt::format(" cols [{}, {})", n.slice_begin, n.slice_begin + n.width); break;
      case OpKind::HEAD: s += fmt::format(" {} (host applies {})", n.head, n.activation); break;
      default: break;
    }
    s += '\n';
  }
  return s;
}

}  // namespace spikenerf::ir
