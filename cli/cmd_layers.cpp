// `spikenerf layers`: the converted SNN against its source ANN, layer by layer, on real samples
// (issue 13's diagnosis of the QCFS T = L gap). Every IF layer's spike counts (decoded as
// λ_l·count/T) and every OUT layer's precise decoding are read with the float reference backend
// through probe OUT layers (4 neurons per run, Eq. 15 with W = λ_l·one-hot) and compared with
// the ANN's output of the same layer (passes::ann_forward: QCFS staircase or ReLU + TCL).
// "local" compares the SNN layer with the ANN layer applied to the SNN's own decoded inputs, so
// it separates the error a layer adds from the error it receives.
#include "cli/registry.hpp"
#include "compiler/ir/snn.hpp"
#include "compiler/passes/calibrate.hpp"
#include "sim/reference/layer_probe.hpp"
#include "sim/render/progress.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace spikenerf::cli {
namespace {

struct Flags {
  std::string snn, model, data, report;
  int rays = 64, samples = 400, downscale = 1;
  uint32_t seed = 7;
};

// The ANN layer k (QCFS staircase / TCL clip on IF layers) applied to the SNN's decoded inputs.
Eigen::MatrixXd ann_on(const passes::AnnGraph& g, size_t k, const Eigen::MatrixXd& x,
                       const std::vector<Eigen::MatrixXd>& in) {
  const auto& L = g.net.layers[k];
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(x.rows(), L.n_out);
  z.rowwise() += L.b.transpose();
  int row = 0;
  for (const auto& s : L.src) {
    const Eigen::MatrixXd a = s.src == ir::SegSource::INPUT ? Eigen::MatrixXd(x.middleCols(s.begin, s.n))
                                                            : Eigen::MatrixXd(in[static_cast<size_t>(s.layer)].middleCols(s.begin, s.n));
    z += a * L.W.middleRows(row, s.n);
    row += s.n;
  }
  if (L.kind != ir::SnnLayerKind::IF) return z;
  const double lam = g.alpha[k];
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    double& v = z.data()[i];
    if (g.levels > 0) {
      const double u = std::floor(v * g.levels / lam + 0.5);
      v = lam / g.levels * std::min(std::max(u, 0.0), static_cast<double>(g.levels));
    } else {
      v = std::min(std::max(v, 0.0), lam);
    }
  }
  return z;
}

Registrar reg("layers", "the converted SNN against its ANN layer by layer on real samples (float reference, no ETS)",
              [](CLI::App& sub) {
                auto f = std::make_shared<Flags>();
                sub.add_option("--snn", f->snn, "the SNN file (spikenerf convert)")->required();
                sub.add_option("--model", f->model, "the ANN it was converted from")->required();
                sub.add_option("--data", f->data, "dataset folder: samples from random train rays")->required();
                sub.add_option("--rays", f->rays, "random training rays")->capture_default_str();
                sub.add_option("--samples", f->samples, "at most this many of their samples, thinned evenly")
                    ->capture_default_str();
                sub.add_option("--seed", f->seed, "seed of the rays (convert calibrates with --calib-seed 1)")
                    ->capture_default_str();
                sub.add_option("--downscale", f->downscale, "dataset downscale (as the loader)")->capture_default_str();
                sub.add_option("--report", f->report, "also write the table as JSON here");
                return [f]() -> int {
                  const auto& F = *f;
                  const ir::SnnModel snn = ir::load_snn(F.snn);
                  const nerf::Model m = nerf::load_model(F.model);
                  const auto g = passes::ann_graph(m.coarse, m.pe, "coarse");
                  const size_t n_snn = snn.nets.at(0).layers.size() + (snn.nets[0].has_direct() ? 1 : 0);
                  if (n_snn != g.net.layers.size())
                    fail("layers: {} has {} coarse layers, the ANN graph of {} has {}", F.snn, n_snn, F.model,
                         g.net.layers.size());
                  const Eigen::MatrixXd x =
                      passes::calibration_inputs(m, F.data, F.downscale, F.rays, F.samples, F.seed).at(0);
                  const auto ann = passes::ann_forward(g, x);
                  render::Progress bar("layers", sim::snn_layer_probe_runs(snn), "probes");
                  const auto snn_out = sim::snn_layer_outputs(snn, x, [&](uint64_t n) { bar.add(1, n); });
                  bar.finish();
                  const int levels = g.levels > 0 ? g.levels : snn.T;
                  fmt::print("{} vs {}: {} samples, T = {}, {} input layer; errors in levels λ_l/{} (IF), in output "
                             "units (OUT)\n",
                             F.snn, F.model, x.rows(), snn.T, snn.nets[0].has_direct() ? "direct" : "spiking", levels);
                  fmt::print("| layer | kind | within 1 | mean | rms | max | local within 1 | local rms |\n|---|---|---|---|---|---|---|---|\n");
                  nlohmann::json rows = nlohmann::json::array();
                  for (size_t k = 0; k < g.net.layers.size(); ++k) {
                    const auto& L = g.net.layers[k];
                    const bool is_if = L.kind == ir::SnnLayerKind::IF;
                    const double unit = is_if ? g.alpha[k] / levels : 1.0;
                    const Eigen::MatrixXd loc = ann_on(g, k, x, snn_out);
                    const Eigen::ArrayXXd e = (snn_out[k] - ann[k]).array() / unit;
                    const Eigen::ArrayXXd el = (snn_out[k] - loc).array() / unit;
                    const double n = static_cast<double>(e.size());
                    const double w1 = (e.abs() <= 1 + 1e-6).cast<double>().sum() / n;
                    const double lw1 = (el.abs() <= 1 + 1e-6).cast<double>().sum() / n;
                    const double rms = std::sqrt(e.square().mean()), lrms = std::sqrt(el.square().mean());
                    fmt::print("| {} | {} | {:.1f}% | {:+.3f} | {:.3f} | {:.1f} | {:.1f}% | {:.3f} |\n", L.name,
                               is_if ? "IF" : "OUT", 100 * w1, e.mean(), rms, e.abs().maxCoeff(), 100 * lw1, lrms);
                    rows.push_back({{"layer", L.name}, {"kind", is_if ? "IF" : "OUT"}, {"unit", unit},
                                    {"within_one", w1}, {"mean", e.mean()}, {"rms", rms}, {"max", e.abs().maxCoeff()},
                                    {"local_within_one", lw1}, {"local_rms", lrms}});
                  }
                  if (!F.report.empty())
                    write_file_atomic(F.report, nlohmann::json{{"snn", F.snn}, {"model", F.model}, {"T", snn.T},
                                                               {"samples", x.rows()}, {"layers", rows}}
                                                        .dump(2) +
                                                    "\n");
                  return 0;
                };
              });

}  // namespace
}  // namespace spikenerf::cli
