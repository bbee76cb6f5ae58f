#pragma once
// Native frontend: a nerf::Network (the model file, workloads/nerf/model.hpp) as the graph IR,
// node for node what torch.onnx.export writes for the same nerf-pytorch MLP.
#include "compiler/ir/graph.hpp"
#include "workloads/nerf/model.hpp"

#include <string>

namespace spikenerf::frontends {

// Input groups x_id, x_pe, d_id, d_pe (gx, gd without the identity term), as calibrate expects.
void add_input_groups(ir::Graph& g, const nerf::PEConfig& pe, int& gx, int& gd);

ir::Graph graph_from_network(const nerf::Network& net, const nerf::PEConfig& pe, const std::string& name);

}  // namespace spikenerf::frontends
