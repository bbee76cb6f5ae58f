// `spikenerf convert`: a trained ANN → the float Spiking-NeRF (paper section 4.1). Calibration
// samples are the evaluation samples (coarse and fine, after the occupancy grid) of random
// pixels of the training views, so λ is measured on exactly the points the SNN will see.
// The ANN is a native model file (--model) or the coarse MLP as ONNX (--onnx, what
// torch.onnx.export writes); with --onnx the render settings come from --model if given,
// otherwise from --pe/--near/--far/--n-coarse.
#include "cli/registry.hpp"
#include "compiler/frontends/lower.hpp"
#include "compiler/frontends/onnx.hpp"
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

// The render settings an ONNX network is converted with: the native model's, or the flags'.
nerf::Model onnx_settings(const std::string& model, const std::vector<int>& pe, float near, float far, int n_coarse,
                          bool black) {
  nerf::Model m;
  if (!model.empty()) {
    m = nerf::load_model(model);
    if (m.fine || m.n_fine > 0)
      fail("convert --onnx: {} has a fine network, --onnx gives only one (coarse-only models are supported)", model);
    return m;
  }
  m.preset = "onnx";
  m.pe.lx = pe.at(0);
  m.pe.ld = pe.at(1);
  m.near = near;
  m.far = far;
  m.n_coarse = n_coarse;
  m.white_bkgd = !black;
  return m;
}

// --onnx: the frontend pipeline (fold_linear, mark_spiking, calibrate, convert) on the ONNX graph,
// calibrated on samples rendered with that same graph.
ir::SnnModel convert_onnx(const std::string& path, const nerf::Model& m, const std::string& data, int downscale,
                          int rays, int max_samples, uint32_t calib_seed, const passes::ConvertSpec& spec) {
  std::vector<ir::Graph> graphs{frontends::load_onnx(path, m.pe)};
  const auto calib = passes::calibration_inputs(m, frontends::graph_eval(graphs), 1, data, downscale, rays, max_samples,
                                                calib_seed);
  nlohmann::json meta{{"preset", m.preset},
                      {"pe", {{"lx", m.pe.lx}, {"ld", m.pe.ld}, {"identity", m.pe.identity}}},
                      {"near", m.near},
                      {"far", m.far},
                      {"white_bkgd", m.white_bkgd},
                      {"n_coarse", m.n_coarse},
                      {"n_fine", 0},
                      {"macs_per_sample", {frontends::graph_macs(graphs[0])}},
                      {"source_onnx", path}};
  auto r = frontends::convert_graphs(std::move(graphs), calib, spec, meta);
  r.snn.meta["relu_feature"] = r.folds.at(0) == 0;
  return std::move(r.snn);
}

struct Flags {
  std::string model, onnx, data, out, lambda = "max", coding = "poisson", report;
  std::vector<int> pe{10, 4};
  float near = 2.f, far = 6.f;
  int n_coarse = 64;
  bool black_bkgd = false;
  int T = 256, t_temp = -1, rays = 512, max_samples = 32768, downscale = 1;
  uint32_t seed = 0, calib_seed = 1;
  double tau = 9.210340371976184;
  bool no_custom_norm = false;
  bool bias_shift = false;
  std::string input_layer = "spiking";
  std::string neuron;  // empty: the model's tandem neuron if it records one, else if
};

Registrar reg("convert", "convert a trained ANN into a Spiking-NeRF SNN (calibrate λ, normalise, write the SNN file)",
              [](CLI::App& sub) {
                auto f = std::make_shared<Flags>();
                sub.add_option("--model", f->model, "the trained ANN model (safetensors); with --onnx: only its render settings");
                sub.add_option("--onnx", f->onnx, "the coarse MLP as ONNX (torch.onnx.export of a nerf-pytorch NeRF) instead of --model's network");
                sub.add_option("--pe", f->pe, "with --onnx and no --model: PE frequencies LX,LD")->delimiter(',')->expected(2)->capture_default_str();
                sub.add_option("--near", f->near, "with --onnx and no --model: near bound")->capture_default_str();
                sub.add_option("--far", f->far, "with --onnx and no --model: far bound")->capture_default_str();
                sub.add_option("--n-coarse", f->n_coarse, "with --onnx and no --model: samples per ray")->check(CLI::Range(1, 4096))->capture_default_str();
                sub.add_flag("--black-bkgd", f->black_bkgd, "with --onnx and no --model: composite over black");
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
                sub.add_flag("--bias-shift", f->bias_shift,
                             "add V_th/(2T) to every IF bias: spike counts round instead of floor (not in the paper)");
                sub.add_option("--input-layer", f->input_layer,
                               "spiking (paper: the encoder codes γ(x), γ(d)) or direct: the first layer runs on the "
                               "host as MACs on the analog γ(x) and the encoder codes its current (issue 13)")
                    ->check(CLI::IsMember({"spiking", "direct"}))
                    ->capture_default_str();
                sub.add_option("--neuron", f->neuron,
                               "if (paper: reset by subtraction, +1 spikes) or signed: an IF neuron that also fires −1 "
                               "while its count is positive and v < 0, taking back an early spike; reference backend "
                               "only (issue 13). Default: what a tandem fine-tune recorded (train --neuron), else if")
                    ->check(CLI::IsMember({"if", "signed"}));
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
                  if (F.model.empty() && F.onnx.empty()) fail("convert: give --model ANN and/or --onnx FILE");
                  passes::ConvertSpec spec;
                  spec.method = passes::parse_lambda_method(F.lambda);
                  spec.T = F.T;
                  spec.t_temp = t_temp;
                  spec.coding = F.coding;
                  spec.seed = F.seed;
                  spec.tau = F.tau;
                  spec.custom_norm = !F.no_custom_norm;
                  spec.bias_shift = F.bias_shift;
                  spec.direct_input = F.input_layer == "direct";
                  ir::SnnModel snn;
                  if (!F.onnx.empty()) {
                    if (spec.direct_input) fail("convert: --input-layer direct needs --model (not --onnx)");
                    spec.signed_spikes = F.neuron == "signed";
                    const auto m = onnx_settings(F.model, F.pe, F.near, F.far, F.n_coarse, F.black_bkgd);
                    snn = convert_onnx(F.onnx, m, F.data, F.downscale, F.rays, F.max_samples, F.calib_seed, spec);
                    if (!F.model.empty()) snn.meta["settings_model"] = F.model;
                    for (const auto& l : snn.meta["calibration"][0]["layers"])
                      fmt::print("  {:<16} λ {:9.4f}\n", l["name"].get<std::string>(), l["lambda"].get<double>());
                    fmt::print("  ops per sample: ANN {} MACs (Eq. 22), from {}\n", snn.meta["macs_per_sample"][0].get<uint64_t>(), F.onnx);
                  } else {
                    const auto ann = nerf::load_model(F.model);
                    if (ann.coarse.cfg.levels > 0)
                      fmt::print("{}: QCFS model (L = {}): λ = the trained QCFS λ, V_th/2 start as the bias shift "
                                 "(--lambda and --bias-shift are implied)\n",
                                 F.model, ann.coarse.cfg.levels);
                    std::string neuron = F.neuron;
                    if (neuron.empty()) {
                      const auto& p = ann.provenance;
                      neuron = p.is_object() && p.contains("tandem") && p["tandem"].is_object() && p["tandem"].contains("neuron") &&
                                           p["tandem"]["neuron"].is_string()
                                   ? p["tandem"]["neuron"].get<std::string>()
                                   : "if";
                      if (neuron == "signed") fmt::print("{}: tuned with signed neurons (train --neuron signed): --neuron signed\n", F.model);
                    }
                    spec.signed_spikes = neuron == "signed";
                    const auto calib = passes::calibration_inputs(ann, F.data, F.downscale, F.rays, F.max_samples, F.calib_seed);
                    passes::ConvertStats st;
                    snn = passes::convert(ann, calib, spec, &st);
                    snn.meta["source_model"] = F.model;
                    print_conversion(snn, st);
                  }
                  snn.meta["calibration_rays"] = F.rays;
                  ir::save_snn(F.out, snn);
                  if (!F.report.empty()) write_file_atomic(F.report, snn.meta["calibration"].dump(2) + "\n");
                  fmt::print("wrote {}\n", F.out);
                  return 0;
                };
              });

}  // namespace
}  // namespace spikenerf::cli
