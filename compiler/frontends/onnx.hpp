#pragma once
// ONNX frontend (Debian libonnx 1.12 + protobuf): the MLP that torch.onnx.export writes for a
// nerf-pytorch NeRF. Supported: Gemm, MatMul + Add, Relu, Clip (TCL), Concat, Split, Slice,
// Sigmoid, plus Constant and Identity. The graph has one input [N, n_x + n_d] (γ(x) then
// γ(d), the PE layout given) and either one output [N, 4] = Concat(rgb, σ) (nerf-pytorch) or
// two outputs of widths 3 and 1. A Sigmoid on rgb and a Relu on σ are the host's activations.
// Tensors stored as external data are read only from inside the model's folder.
#include "compiler/ir/graph.hpp"
#include "workloads/nerf/model.hpp"

#include <string>

namespace onnx {
class ModelProto;
}

namespace spikenerf::frontends {

// `model_dir` resolves external data; "" forbids external data.
ir::Graph graph_from_onnx(const onnx::ModelProto& m, const nerf::PEConfig& pe, const std::string& name,
                          const std::string& model_dir);
ir::Graph load_onnx(const std::string& path, const nerf::PEConfig& pe);

}  // namespace spikenerf::frontends
