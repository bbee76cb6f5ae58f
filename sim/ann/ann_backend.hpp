#pragma once
// The `ann` backend: the trained float MLP itself, run on the host with Eigen. It is the
// baseline every SNN backend is compared against (same batches, same compositing).
#include "sim/backend.hpp"
#include "workloads/nerf/model.hpp"

namespace spikenerf::sim {

class AnnBackend : public Backend {
 public:
  explicit AnnBackend(const nerf::Model& model);
  std::string name() const override { return "ann"; }
  // batch.net: 0 coarse, 1 fine. inputs: n × (n_x + n_d) = [γ(x), γ(d)]. values: n × 4,
  // σ pre-ReLU and rgb pre-sigmoid. counters.mac = Eq. 22 × samples.
  BackendResult run(const SampleBatch& batch) override;

 private:
  const nerf::Model& model_;
};

}  // namespace spikenerf::sim
