#include "sim/ann/ann_backend.hpp"

#include "workloads/io/error.hpp"

namespace spikenerf::sim {

AnnBackend::AnnBackend(const nerf::Model& model) : model_(model) {}

BackendResult AnnBackend::run(const SampleBatch& batch) {
  if (batch.net != 0 && batch.net != 1) fail("ann backend: batch.net = {} (expected 0 coarse or 1 fine)", batch.net);
  if (batch.net == 1 && !model_.fine) fail("ann backend: fine batch but the model has no fine network");
  const nerf::Network& net = batch.net == 1 ? *model_.fine : model_.coarse;
  const int nx = model_.pe.n_x(), nd = model_.pe.n_d();
  if (batch.n_inputs != nx + nd)
    fail("ann backend: batch has {} inputs per sample, the model expects n_x + n_d = {} + {}", batch.n_inputs, nx, nd);
  const int n = batch.n_samples();
  if (n < 0 || batch.inputs.size() != static_cast<size_t>(n) * static_cast<size_t>(batch.n_inputs))
    fail("ann backend: batch has {} input values, expected {} samples × {}", batch.inputs.size(), n, batch.n_inputs);
  using RowMap = Eigen::Map<const nerf::MatrixXf, 0, Eigen::OuterStride<>>;
  const RowMap all(batch.inputs.data(), n, nx + nd, Eigen::OuterStride<>(nx + nd));
  const nerf::MatrixXf gx = all.leftCols(nx), gd = all.rightCols(nd);
  const nerf::MatrixXf out = n > 0 ? nerf::forward(net, gx, gd) : nerf::MatrixXf(0, 4);
  BackendResult r;
  r.n_outputs = 4;
  r.values.assign(out.data(), out.data() + out.size());
  r.t_actual.assign(static_cast<size_t>(n), 0);
  r.counters.samples = static_cast<uint64_t>(n);
  r.counters.mac = static_cast<uint64_t>(n) * nerf::macs_per_sample(net);
  return r;
}

}  // namespace spikenerf::sim
