#pragma once
// Every layer of a converted SNN read on the float reference backend (`spikenerf layers`, and
// the tandem trainer's equivalence test): IF layers decoded as λ_l·count/T, OUT layers as acc/T
// (Eq. 14), through probe OUT layers (4 neurons per run, Eq. 15 with W = λ_l·one-hot). No ETS.
#include "compiler/ir/snn.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <functional>
#include <vector>

namespace spikenerf::sim {

// The decoded output (n × n_out) of every layer of net 0 of `snn` on the inputs x (n × raw
// inputs): a direct input layer first (read from the inputs its currents are coded as), then
// every layer in order, as passes::ann_graph lists them. `on_probe(samples)` is called after
// each probe run (a progress bar).
std::vector<Eigen::MatrixXd> snn_layer_outputs(const ir::SnnModel& snn, const Eigen::MatrixXd& x,
                                               const std::function<void(uint64_t)>& on_probe = {});

// Probe runs snn_layer_outputs makes (one per 4 neurons of every layer).
uint64_t snn_layer_probe_runs(const ir::SnnModel& snn);

}  // namespace spikenerf::sim
