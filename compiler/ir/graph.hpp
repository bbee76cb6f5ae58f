#pragma once
// The typed graph IR the frontends produce (native model file, ONNX): input groups, linear
// layers, ReLU/clip, concat and slice, and output heads. `fold_linear` (compiler/passes)
// folds activation-free linear layers; `mark_spiking` turns linear+ReLU(+clip) into IF
// nodes and the linear layer under a head into an integrate-only OUT node; `to_ann_graph`
// (compiler/frontends/lower.hpp) hands the result to calibrate/convert.
#include <Eigen/Dense>

#include <limits>
#include <string>
#include <vector>

namespace spikenerf::ir {

enum class OpKind { INPUT, LINEAR, RELU, CLIP, CONCAT, SLICE, IF, OUT, HEAD };
const char* to_string(OpKind k);

struct GNode {
  OpKind kind = OpKind::INPUT;
  std::string name;
  std::vector<int> in;  // operand node ids
  int width = 0;        // output width
  // INPUT: a group [begin, begin+width) of the flat input vector [γ(x), γ(d)].
  int input_begin = 0;
  // LINEAR, IF, OUT: y = W x + b, W is out × in (nn.Linear layout).
  Eigen::MatrixXd W;
  Eigen::VectorXd b;
  // CLIP: clamp to [lo, hi] (TCL: [0, α]); IF: alpha = α of the clip it absorbed (+inf if none).
  double lo = 0, hi = std::numeric_limits<double>::infinity(), alpha = std::numeric_limits<double>::infinity();
  // SLICE: columns [slice_begin, slice_begin + width) of its operand.
  int slice_begin = 0;
  // HEAD: "sigma" or "rgb"; `activation` is what the host applies (relu, sigmoid).
  std::string head, activation;
};

struct Graph {
  std::string name;
  int n_inputs = 0;
  std::vector<GNode> nodes;  // topological: operands precede users
  int add(GNode n);
  std::vector<int> users(int id) const;
  int head(const std::string& which) const;  // node id of the HEAD, or −1
};

// Operand ids in range and earlier, widths consistent (linear in = operand width, concat sums,
// slice in range, relu/clip/head keep the width), inputs cover [0, n_inputs) without overlap,
// exactly one sigma (width 1) and one rgb (width 3) head. Throws Error naming the node.
void verify(const Graph& g, const std::string& where);
std::string to_text(const Graph& g);

}  // namespace spikenerf::ir
