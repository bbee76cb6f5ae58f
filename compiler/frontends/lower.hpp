#pragma once
// From the frontend graph IR to the SNN: mark_spiking (linear+ReLU(+clip) → IF, linear under a
// head → OUT), to_ann_graph (the calibrate/convert input), and the frontend pipeline
// fold_linear → mark_spiking → calibrate → convert that ends in an ir::SnnModel.
#include "compiler/ir/graph.hpp"
#include "compiler/ir/snn.hpp"
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "workloads/nerf/render.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace spikenerf::frontends {

// Fails naming the node when a linear layer has neither an activation nor a head (fold first).
void mark_spiking(ir::Graph& g);

// Layers in node order, named by role: IF layers on the σ path "trunk<k>", the others
// "view<k>" ("view" when there is one), OUT layers "sigma" and "rgb", prefixed "<prefix>.".
// Input segments follow the INPUT groups (one segment per group). W becomes fan_in × n_out.
passes::AnnGraph to_ann_graph(const ir::Graph& g, const std::string& prefix, bool folded);

struct FrontendResult {
  ir::SnnModel snn;
  std::vector<ir::Graph> graphs;  // after mark_spiking
  std::vector<int> folds;
};

// Eq. 22 MACs per sample of a frontend graph as given (before fold_linear): Σ in × out of its
// linear layers, the source ANN's work.
uint64_t graph_macs(const ir::Graph& g);

// Raw outputs (n × 4: σ pre-ReLU, rgb pre-sigmoid) of graphs [coarse(, fine)] through the
// converter's float64 ANN forward (folded, TCL-clipped): what calibration renders with when the
// network came from ONNX and there is no native model to evaluate.
nerf::NetEval graph_eval(const std::vector<ir::Graph>& graphs);

// One graph per network ([0] coarse, [1] fine), calibrated on calib_inputs[k].
FrontendResult convert_graphs(std::vector<ir::Graph> graphs, const std::vector<Eigen::MatrixXd>& calib_inputs,
                              const passes::ConvertSpec& spec, const nlohmann::json& meta);

}  // namespace spikenerf::frontends
