#include "compiler/passes/fold_linear.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>

namespace spikenerf::passes {

using ir::OpKind;

void remove_dead(ir::Graph& g) {
  std::vector<char> live(g.nodes.size(), 0);
  for (size_t i = g.nodes.size(); i-- > 0;) {
    if (g.nodes[i].kind == OpKind::HEAD) live[i] = 1;
    if (live[i])
      for (int x : g.nodes[i].in) live[static_cast<size_t>(x)] = 1;
  }
  std::vector<int> remap(g.nodes.size(), -1);
  std::vector<ir::GNode> kept;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    // Input groups stay even when unused: they define the input vector.
    if (!live[i] && g.nodes[i].kind != OpKind::INPUT) continue;
    remap[i] = static_cast<int>(kept.size());
    kept.push_back(std::move(g.nodes[i]));
  }
  for (auto& n : kept)
    for (int& x : n.in) x = remap[static_cast<size_t>(x)];
  g.nodes = std::move(kept);
}

int fold_linear(ir::Graph& g) {
  int folds = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t a = 0; a < g.nodes.size() && !changed; ++a) {
      if (g.nodes[a].kind != OpKind::LINEAR) continue;
      const auto ua = g.users(static_cast<int>(a));
      if (ua.size() != 1) continue;
      ir::GNode& u = g.nodes[static_cast<size_t>(ua[0])];
      if (u.kind == OpKind::LINEAR) {
        ir::GNode& A = g.nodes[a];
        const Eigen::MatrixXd Wb = u.W;
        u.b = Wb * A.b + u.b;
        u.W = Wb * A.W;
        u.in = A.in;
      } else if (u.kind == OpKind::CONCAT && std::count(u.in.begin(), u.in.end(), static_cast<int>(a)) == 1) {
        const auto uc = g.users(ua[0]);
        if (uc.size() != 1 || g.nodes[static_cast<size_t>(uc[0])].kind != OpKind::LINEAR) continue;
        ir::GNode& B = g.nodes[static_cast<size_t>(uc[0])];
        const ir::GNode& A = g.nodes[a];
        const int wu = g.nodes[static_cast<size_t>(A.in[0])].width;
        // Columns of A inside the concat.
        int c0 = 0;
        size_t k = 0;
        for (; u.in[k] != static_cast<int>(a); ++k) c0 += g.nodes[static_cast<size_t>(u.in[k])].width;
        const Eigen::MatrixXd Wba = B.W.middleCols(c0, A.width);
        Eigen::MatrixXd W(B.W.rows(), B.W.cols() - A.width + wu);
        W << B.W.leftCols(c0), Wba * A.W, B.W.rightCols(B.W.cols() - c0 - A.width);
        B.b = Wba * A.b + B.b;
        B.W = std::move(W);
        u.in[k] = A.in[0];
        u.width += wu - A.width;
      } else {
        continue;
      }
      ++folds;
      changed = true;
      remove_dead(g);
    }
  }
  return folds;
}

}  // namespace spikenerf::passes
