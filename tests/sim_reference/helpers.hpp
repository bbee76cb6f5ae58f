#pragma once
// Small hand-made networks for the reference-backend tests.
#include "compiler/ir/snn.hpp"
#include "sim/backend.hpp"

#include <random>
#include <vector>

namespace spikenerf::testing {

inline ir::SnnSegment in_seg(int begin, int n) { return {ir::SegSource::INPUT, 0, begin, n, "test"}; }
inline ir::SnnSegment layer_seg(int layer, int begin, int n) { return {ir::SegSource::LAYER, layer, begin, n, "test"}; }

inline ir::SnnLayer layer(std::string name, ir::SnnLayerKind kind, int n_out, std::vector<ir::SnnSegment> src) {
  ir::SnnLayer L;
  L.name = std::move(name);
  L.kind = kind;
  L.n_out = n_out;
  L.src = std::move(src);
  L.W = ir::MatrixXd::Zero(L.fan_in(), n_out);
  L.b = Eigen::VectorXd::Zero(n_out);
  return L;
}

inline ir::SnnModel model_of(ir::SnnNetwork n, int T, int t_temp, const std::string& coding) {
  ir::SnnModel m;
  m.nets.push_back(std::move(n));
  m.T = T;
  m.t_temp = t_temp;
  m.coding = coding;
  m.seed = 7;
  return m;
}

// One ray of `inputs.size() / n_inputs` samples.
inline sim::SampleBatch batch_of(int n_inputs, const std::vector<float>& inputs, std::vector<float> delta,
                                 int n_rays = 1) {
  sim::SampleBatch b;
  b.n_inputs = n_inputs;
  b.inputs = inputs;
  const int ns = static_cast<int>(inputs.size()) / n_inputs;
  b.n_rays = n_rays;
  b.samples_per_ray = ns / n_rays;
  b.delta = delta.empty() ? std::vector<float>(static_cast<size_t>(ns), 0.01f) : std::move(delta);
  for (int i = 0; i < ns; ++i) b.sample_id.push_back(static_cast<uint32_t>(1000 + i));
  return b;
}

}  // namespace spikenerf::testing
