// `spikenerf convert`: a trained ANN → the float Spiking-NeRF (paper section 4.1). Calibration
// samples are the evaluation samples (coarse and fine, after the occupancy grid) of random
// pixels of the training views, so λ is measured on exactly the points the SNN will see.
#include "cli/registry.hpp"
#include "compiler/ir/snn.hpp"
#include "compiler/passes/convert.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>

#include <memory>

namespace spikenerf::cli {
namespace {

void print_conversion(const ir::SnnModel& snn, const passes::ConvertStats& st) {
  for (size_t k = 0; k < snn.nets.size(); ++k) {
    const auto& c = st.calib[k];
    fmt::print("{} net: {} calibration samples, λ by {}\n", k == 0 ? "coarse" : "fine", c.n_samples,
               passes::lambda_method_name(c.method));
    for (const auto& g : c.groups) fmt::print("  input {:<6} max|x| {:8.4f}  λ_g {:8.4f}\n", g.name, g.max_abs, g.lambda);
    for (const auto& l : c.layers) {
      if (!l.hidden) continue;
      fmt::print("  {:<16} λ {:9.4f}  max {:9.4f}  p99.9 {:9.4f}  α {:9.4g}  active {:5.1f}%  sat {:6.3f}%  <1/T {:6.3f}%{}\n",
                 l.name, l.lambda, l.max, l.p99_9, l.alpha, 100 * l.frac_nonzero, 100 * l.frac_saturated,
                 100 * l.frac_sub_step, l.silent_at_T ? "  SILENT at T" : "");
    }
    fmt::print("  ops per sample: ANN {} MACs (Eq. 22); SNN graph {} synapses ({})\n", st.ann_macs[k],
               st.snn_synapses[k], snn.meta.value("relu_feature", false) ? "ReLU feature layer" : "feature layer folded");
  }
}

struct Flags {
  std::string model, data, out, lambda = "max", coding = "poisson", report;
  int T = 256, t_temp = -1, rays = 512, max_samples = 32768, downscale = 1;
  uint32_t seed = 0, calib_seed = 1;
  double tau = 9.210340371976184;
  bool no_custom_norm = false;
};

Registrar reg("convert", "convert a trained ANN into a Spiking-NeRF SNN (calibrate λ, normalise, write the SNN file)",
              [](CLI::App& sub) {
                auto f = std::make_shared<Flags>();
                sub.add_option("--model", f->model, "the trained ANN model (safetensors)")->required();
                sub.add_option("--data", f->data, "the dataset folder (calibration uses its train split)")->required();
                sub.add_option("--out", f->out, "the SNN file to write")->required();
                sub.add_option("--lambda", f->lambda, "λ per layer: max (paper), p99.9, p99.99, tcl (trained α)")
                    ->check(CLI::IsMember({"max", "p99.9", "p99.99", "tcl"}))
                    ->capture_default_str();
                sub.add_option("--T", f->T, "time steps")->check(CLI::Range(1, 8191))->capture_default_str();
                sub.add_option("--t-temp", f->t_temp, "ETS phase-1 steps (default: T, no ETS)")->check(CLI::Range(1, 8191));
                sub.add_option("--coding", f->coding, "input coding: poisson (paper) or deterministic")
                    ->check(CLI::IsMember({"poisson", "deterministic"}))
                    ->capture_default_str();
                sub.add_option("--seed", f->seed, "encoder seed")->capture_default_str();
                sub.add_option("--tau", f->tau, "hardware ETS log-transmittance cut")->capture_default_str();
                sub.add_flag("--no-custom-norm", f->no_custom_norm,
                             "scale inserted γ(x)/γ(d) as the previous layer (Fig. 11 ablation)");
                sub.add_option("--calib-rays", f->rays, "random training rays for calibration")->capture_default_str();
                sub.add_option("--calib-samples", f->max_samples, "at most this many samples per network")
                    ->capture_default_str();
                sub.add_option("--calib-seed", f->calib_seed, "seed of the calibration rays")->capture_default_str();
                sub.add_option("--downscale", f->downscale, "dataset downscale (as the loader)")->capture_default_str();
                sub.add_option("--report", f->report, "also write the calibration as JSON here");
                return [f]() -> int {
                  const auto& F = *f;
                  const int t_temp = F.t_temp < 0 ? F.T : F.t_temp;
                  if (t_temp > F.T) fail("convert: --t-temp {} exceeds --T {}", t_temp, F.T);
                  const auto ann = nerf::load_model(F.model);
                  const auto calib = passes::calibration_inputs(ann, F.data, F.downscale, F.rays, F.max_samples, F.calib_seed);
                  passes::ConvertSpec spec;
                  spec.method = passes::parse_lambda_method(F.lambda);
                  spec.T = F.T;
                  spec.t_temp = t_temp;
                  spec.coding = F.coding;
                  spec.seed = F.seed;
                  spec.tau = F.tau;
                  spec.custom_norm = !F.no_custom_norm;
                  passes::ConvertStats st;
                  auto snn = passes::convert(ann, calib, spec, &st);
                  snn.meta["source_model"] = F.model;
                  snn.meta["calibration_rays"] = F.rays;
                  ir::save_snn(F.out, snn);
                  print_conversion(snn, st);
                  if (!F.report.empty()) write_file_atomic(F.report, snn.meta["calibration"].dump(2) + "\n");
                  fmt::print("wrote {}\n", F.out);
                  return 0;
                };
              });

}  // namespace
}  // namespace spikenerf::cli
