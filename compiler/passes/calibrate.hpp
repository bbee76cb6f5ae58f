#pragma once
// Calibration: the λ of every hidden layer and of every input group (docs/numerics.md,
// "Conversion"). It runs the source ANN in float64 over calibration samples and keeps, per
// layer, the statistic the chosen method asks for.
//
// The ANN is first written as an ir::SnnNetwork in ANN units (`AnnGraph`): the same layers,
// segments and weight layout the SNN will have, but with the trained weights, ReLU+TCL on the
// IF layers and identity on the OUT layers. The feature layer, which has no activation in
// NeRF, is folded into the stage-3 layer here (exact; see `ann_graph`). Conversion
// (convert.hpp) then only rescales blocks of this graph.
#include "compiler/ir/snn.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/nerf/render.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace spikenerf::passes {

// A network of the IR in ANN units; alpha[l] is layer l's TCL clip (+inf when unclipped or OUT).
struct AnnGraph {
  ir::SnnNetwork net;
  std::vector<double> alpha;
  bool folded_feature = true;  // false when the model has a ReLU feature layer
  int levels = 0;              // > 0: QCFS model (alpha = λ), IF layers use the QCFS staircase
};

// Layers, in order: trunk0..trunk{d1+d2-1}, sigma (OUT, 1), [feature (IF) if relu_feature],
// view (IF), rgb (OUT, 3). Input groups: x_id, x_pe, d_id, d_pe (gx, gd without the identity
// term). Without relu_feature the view layer is the fold of feature and view:
// W' = W_view[:, feat]·W_feat, b' = W_view[:, feat]·b_feat + b_view, sourcing the top trunk layer.
// `prefix` names the layers ("coarse", "fine").
AnnGraph ann_graph(const nerf::Network& net, const nerf::PEConfig& pe, const std::string& prefix);

// Eq. 4/5 in float64 over `inputs` (n × n_inputs): the output of every layer (n × n_out),
// clipped by TCL on IF layers exactly as the trained ANN (QCFS staircase when g.levels > 0).
std::vector<Eigen::MatrixXd> ann_forward(const AnnGraph& g, const Eigen::MatrixXd& inputs);

// Eq. 22 for one sample of the source ANN (feature layer counted as trained, unfolded).
uint64_t ann_macs_per_sample(const nerf::Network& net);
// Σ fan_in × n_out over the layers of an IR network (the folded graph's MACs).
uint64_t graph_macs_per_sample(const ir::SnnNetwork& net);

enum class LambdaMethod { MAX, P99_9, P99_99, TCL };
LambdaMethod parse_lambda_method(const std::string& s);  // "max", "p99.9", "p99.99", "tcl"
std::string lambda_method_name(LambdaMethod m);

struct LayerCalib {
  std::string name;
  bool hidden = true;       // IF layer (false: OUT, λ = 1)
  double max = 0;           // max activation over the calibration set
  double p99_9 = 0, p99_99 = 0;  // percentiles of the non-zero activations (Rueckauer et al.)
  double alpha = 0;         // trained TCL α (inf if none)
  double lambda = 1;        // the λ chosen by the method
  double frac_nonzero = 0;  // fraction of (sample, neuron) activations > 0
  double frac_saturated = 0;  // fraction with f > λ: they fire at rate 1 and lose f − λ
  double frac_sub_step = 0;   // fraction with 0 < f/λ < 1/T: below one spike in T steps
  bool silent_at_T = false;   // every activation is below λ/T: the layer fires nothing
};

struct GroupCalib {
  std::string name;
  double max_abs = 0;
  double lambda = 1;
};

struct Calibration {
  LambdaMethod method = LambdaMethod::MAX;
  int T = 256;
  int n_samples = 0;
  std::vector<LayerCalib> layers;  // one per graph layer
  std::vector<GroupCalib> groups;  // one per input group
};

// λ_l per IF layer by `method`; λ_g = max |x| of identity groups (1 if the group is all 0),
// exactly 1 for sin/cos groups. A λ_l of 0 (a layer that never activates) becomes 1.
Calibration calibrate(const AnnGraph& g, const Eigen::MatrixXd& inputs, LambdaMethod method, int T);
nlohmann::json to_json(const Calibration& c);

// Calibration samples from a dataset: `n_rays` random pixels (counter-based, `seed`) of the
// train split, rendered with the model's own evaluation procedure (workloads/nerf/render.hpp:
// midpoint coarse samples, the occupancy grid, hierarchical fine samples). Returns, per
// network (coarse, fine), the encoded inputs [γ(x), γ(d)] that reached it, thinned evenly
// to at most `max_samples` rows.
std::vector<Eigen::MatrixXd> calibration_inputs(const nerf::Model& m, const std::string& data_dir, int downscale,
                                                int n_rays, int max_samples, uint32_t seed);
// The same with the networks given as `eval` (n_nets of them, e.g. an ONNX graph through
// frontends::graph_eval); `settings` supplies only PE, near/far, sample counts and the grid.
std::vector<Eigen::MatrixXd> calibration_inputs(const nerf::Model& settings, const nerf::NetEval& eval, int n_nets,
                                                const std::string& data_dir, int downscale, int n_rays, int max_samples,
                                                uint32_t seed);

}  // namespace spikenerf::passes
