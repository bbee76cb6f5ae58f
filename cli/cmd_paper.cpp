// `spikenerf paper`: the paper's section 5 experiments on one of our scenes, with the paper's
// numbers beside ours. Tables 1/2 (PSNR against T), Fig. 9 (T_temp sweep on train views and
// the paper's selection rule), Table 3 (ACs, energy, ratio with and without ETS), Tables 5/6
// (case_a..case_d, when their models are given), Figs. 10/11 (decodings, no custom
// normalisation). Everything runs on the float reference backend through the host renderer.
#include "cli/registry.hpp"
#include "compiler/ir/snn.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/ann/ann_backend.hpp"
#include "sim/common/energy_paper.hpp"
#include "sim/reference/reference_backend.hpp"
#include "sim/render/frame.hpp"
#include "sim/render/parse.hpp"
#include "sim/render/progress.hpp"
#include "sim/render/renderer.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/image.hpp"
#include "workloads/nerf/model.hpp"

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

namespace spikenerf::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// The paper's numbers (Tables 2, 3, 5, 6; synthetic scenes), printed beside ours.
const std::vector<int> kPaperT = {8, 16, 32, 64, 128, 256, 512, 1024};
struct PaperScene {
  const char* name;
  double nerf;
  double snn[8];  // Table 2, T = 8..1024 without ETS
  double ets256;  // Table 2, Spiking-NeRF (with ETS) at T = 256
  double ac_wo, e_wo, r_wo;  // Table 3 without ETS
  int t_temp;
  double ac_w, e_w, r_w;  // Table 3 with ETS
};
const PaperScene kPaper[] = {
    {"Mic", 33.28, {9.81, 14.37, 19.97, 26.11, 30.57, 32.37, 32.83, 32.96}, 32.37, 8.67e14, 86.7, 0.70, 16, 3.56e14, 35.6, 1.70},
    {"Materials", 29.33, {10.36, 14.26, 19.09, 23.56, 26.73, 28.37, 29.01, 29.23}, 28.36, 7.89e14, 78.9, 0.77, 16, 3.64e14, 36.4, 1.66},
    {"Lego", 31.63, {9.81, 13.59, 18.83, 24.50, 28.96, 30.95, 31.43, 31.65}, 30.98, 6.93e14, 69.3, 0.87, 32, 4.41e14, 44.1, 1.37},
    {"Hotdog", 36.79, {14.85, 18.95, 23.76, 26.33, 33.13, 35.84, 36.77, 37.02}, 35.83, 6.95e14, 69.5, 0.87, 24, 4.83e14, 48.3, 1.25},
    {"Ship", 29.37, {13.22, 17.33, 21.79, 25.49, 27.75, 28.74, 29.10, 29.21}, 28.77, 5.53e14, 55.3, 1.09, 16, 3.42e14, 34.2, 1.77},
    {"Drums", 25.54, {11.14, 14.56, 17.98, 21.59, 24.23, 25.23, 25.47, 25.52}, 25.23, 7.41e14, 71.4, 0.82, 16, 3.04e14, 30.4, 1.99},
    {"Ficus", 29.17, {13.98, 19.38, 24.14, 27.09, 28.44, 28.89, 29.06, 29.10}, 28.91, 7.72e14, 77.2, 0.78, 16, 2.67e14, 26.7, 2.27},
    {"Chair", 33.74, {12.24, 15.29, 20.40, 26.33, 30.47, 32.83, 33.56, 33.73}, 32.84, 8.23e14, 82.3, 0.73, 24, 4.10e14, 41.0, 1.48},
};
// Table 6 (Ship rows) and Table 5 (Ship): ANN PSNR, SNN-with-ETS PSNR, ACs/ratio w/o and with ETS.
struct PaperCase {
  const char* name;
  double ann, snn, ac_wo, r_wo;
  int t_temp;
  double ac_w, r_w;
};
const PaperCase kPaperCases[] = {
    {"vanilla", 29.37, 28.77, 5.53e14, 1.09, 16, 3.42e14, 1.77}, {"case_a", 29.80, 29.42, 1.05e15, 1.26, 16, 6.11e14, 2.15},
    {"case_b", 28.07, 27.37, 2.64e14, 0.62, 16, 1.37e14, 1.19},  {"case_c", 29.42, 28.57, 7.32e14, 1.06, 24, 4.35e14, 1.79},
    {"case_d", 28.94, 28.58, 4.76e14, 0.91, 16, 3.33e14, 1.30},
};

struct Flags {
  std::string scene, model, data, out, views_eval = "0-1", views_train = "0-1", crop, lambda = "max",
                                       coding = "poisson", cases, eval_split = "test", t_list = "8,16,32,64,128,256,512,1024";
  int downscale = 1, threads = 2, calib_rays = 512;
  uint32_t seed = 0;
  double tol_db = 0.05;       // T_temp rule
  double mono_tol_db = 0.05;  // "non-decreasing in T within noise" (issue 4, acceptance 2)
  bool bias_shift = false;
  bool shift_column = false;
};

struct ViewSet {
  const dataset::Dataset* ds = nullptr;
  std::vector<int> views;
  render::Crop crop;  // unresolved
};

struct RunResult {
  double psnr = 0;  // mean over views
  std::vector<double> psnr_views;
  double psnr_vs_ann = 0;
  std::vector<Image> images;
  render::RenderStats stats;
  double seconds = 0;
  uint64_t ann_macs = 0;  // Eq. 22 × samples evaluated, per rendered set
};

// Renders every view of `vs` through `be`; PSNR against ground truth (and the ANN images, if given).
RunResult render_set(const ViewSet& vs, const render::RenderSettings& s, sim::Backend& be, const nerf::Model& ann,
                     int threads, const std::string& label, const std::vector<Image>* ann_images) {
  RunResult r;
  render::RenderOptions opt;
  opt.threads = threads;
  if (ann.grid) {
    const nerf::OccupancyGrid* g = &*ann.grid;
    opt.occupied = [g](const float x[3]) { return g->occupied(x); };
  }
  std::vector<std::vector<render::RayIn>> rays;
  std::vector<render::Crop> crops;
  uint64_t packets = 0;
  for (int v : vs.views) {
    const auto& cam = vs.ds->cams[static_cast<size_t>(v)];
    crops.push_back(render::resolve_crop(vs.crop, cam.width, cam.height));
    rays.push_back(render::window_rays(cam, static_cast<uint32_t>(v), crops.back()));
    packets += static_cast<uint64_t>(render::n_packets(rays.back().size(), opt));
  }
  render::Progress prog(label, packets, "packets");
  opt.progress = &prog;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<sim::Backend*> prim(static_cast<size_t>(threads), &be);
  double ann_psnr_sum = 0;
  for (size_t i = 0; i < vs.views.size(); ++i) {
    const auto out = render::render_rays(rays[i], s, prim, {}, opt);
    const auto& c = crops[i];
    Image img = render::color_image(out.pixels, c.w, c.h);
    const Image gt = crop(vs.ds->images[static_cast<size_t>(vs.views[i])], c.x, c.y, c.w, c.h);
    r.psnr_views.push_back(psnr(img, gt));
    if (ann_images) ann_psnr_sum += psnr(img, (*ann_images)[i]);
    r.stats.add(out.stats);
    r.images.push_back(std::move(img));
  }
  prog.finish();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (double p : r.psnr_views) r.psnr += p / static_cast<double>(r.psnr_views.size());
  r.psnr_vs_ann = ann_images ? ann_psnr_sum / static_cast<double>(vs.views.size()) : 0;
  for (int k = 0; k < 2; ++k) r.ann_macs += r.stats.per_net[k].samples * s.macs_per_sample[k];
  return r;
}

json run_json(const RunResult& r, size_t n_views) {
  const auto e = sim::paper_energy(r.ann_macs, r.stats.counters);
  const double nv = static_cast<double>(n_views);
  json j{{"psnr_db", r.psnr},
         {"psnr_views_db", r.psnr_views},
         {"seconds", r.seconds},
         {"samples", r.stats.counters.samples},
         {"sample_steps", r.stats.counters.sample_steps},
         {"ops", {{"ac", r.stats.counters.ac}, {"bias_add", r.stats.counters.bias_add}, {"mac_ann", r.ann_macs}}},
         {"ac_per_image", static_cast<double>(r.stats.counters.ac) / nv},
         {"energy_j", {{"snn_paper", e.snn_j / nv}, {"ann_paper", e.ann_j / nv}}},
         {"energy_ratio_paper", e.ratio},
         {"samples_stopped_ets", r.stats.counters.ets_stopped},
         {"samples_continued_ets", r.stats.counters.ets_continued},
         {"spikes", r.stats.counters.spikes},
         {"input_spikes", r.stats.counters.input_spikes}};
  if (r.psnr_vs_ann != 0) j["psnr_vs_ann_db"] = r.psnr_vs_ann;
  return j;
}

// Each value at least the previous one minus `tol` (PSNR non-decreasing in T within noise).
bool non_decreasing(const std::vector<double>& v, double tol) {
  for (size_t i = 1; i < v.size(); ++i)
    if (v[i] < v[i - 1] - tol) return false;
  return true;
}

std::vector<int> parse_int_list(const std::string& s, const char* flag) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t pos = 0;
      const int x = std::stoi(item, &pos);
      if (pos != item.size() || x < 1) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      fail("{} '{}': '{}' is not a positive integer", flag, s, item);
    }
  }
  if (v.empty()) fail("{}: empty list", flag);
  return v;
}

std::string fmt_e(double x) { return fmt::format("{:.2e}", x); }

// The paper's rule (section 5.2): among the T_temp after which PSNR has stabilised (every larger
// T_temp within tol of the no-ETS PSNR), the one with the largest energy ratio.
int select_t_temp(const std::vector<int>& tt, const std::vector<double>& psnr, const std::vector<double>& ratio,
                  double ref_psnr, double tol) {
  size_t first = tt.size() - 1;
  for (size_t i = tt.size(); i-- > 0;) {
    if (psnr[i] < ref_psnr - tol) break;
    first = i;
  }
  size_t best = first;
  for (size_t i = first; i < tt.size(); ++i)
    if (ratio[i] > ratio[best]) best = i;
  return tt[best];
}

Registrar reg("paper", "reproduce the paper's tables and figures (Tables 1/2, 3, 5/6, Figs. 9-11) on a scene", [](CLI::App& sub) {
  auto f = std::make_shared<Flags>();
  sub.add_option("--scene", f->scene, "scene name for the report (e.g. spheres, lego)")->required();
  sub.add_option("--model", f->model, "the trained ANN (vanilla-shaped or any preset)")->required();
  sub.add_option("--data", f->data, "the dataset folder (train split for calibration and Fig. 9, test split for evaluation)")
      ->required();
  sub.add_option("--out", f->out, "report folder (report.md, report.json, img/)")->required();
  sub.add_option("--views-eval", f->views_eval, "views of the evaluation split")->capture_default_str();
  sub.add_option("--eval-split", f->eval_split, "evaluation split: test (paper) or val")->capture_default_str();
  sub.add_option("--views-train", f->views_train, "train-split views for the T_temp sweep")->capture_default_str();
  sub.add_option("--crop", f->crop, "X,Y,W,H pixel window of every view (default: whole frame)");
  sub.add_option("--downscale", f->downscale, "dataset downscale")->capture_default_str();
  sub.add_option("--threads", f->threads, "render threads")->capture_default_str();
  sub.add_option("--lambda", f->lambda, "calibration: max, p99.9, p99.99, tcl")->capture_default_str();
  sub.add_option("--coding", f->coding, "input coding: poisson or deterministic")->capture_default_str();
  sub.add_option("--seed", f->seed, "encoder seed")->capture_default_str();
  sub.add_option("--calib-rays", f->calib_rays, "calibration rays")->capture_default_str();
  sub.add_option("--T-list", f->t_list, "time steps of Tables 1/2")->capture_default_str();
  sub.add_option("--cases", f->cases, "NAME=MODEL,... ANN models for Tables 5/6 (e.g. case_a=a.safetensors)");
  sub.add_option("--tol-db", f->tol_db, "PSNR tolerance of the T_temp rule")->capture_default_str();
  sub.add_option("--monotone-tol-db", f->mono_tol_db, "noise allowed when checking PSNR non-decreasing in T")->capture_default_str();
  sub.add_flag("--bias-shift", f->bias_shift, "convert with + V_th/(2T) on every IF bias, re-applied for each T (not in the paper)");
  sub.add_flag("--shift-column", f->shift_column,
               "Tables 1/2 also with the bias shift at every T, as extra columns (the rest stays the paper's conversion)");
  return [f]() -> int {
    const auto& F = *f;
    const auto wall0 = std::chrono::steady_clock::now();
    const auto ann = nerf::load_model(F.model);
    const auto test = dataset::load_dataset(F.data, F.eval_split, F.downscale);
    const auto train = dataset::load_dataset(F.data, "train", F.downscale);
    const render::Crop crop = render::parse_crop(F.crop);
    ViewSet ev{&test, render::parse_views(F.views_eval, static_cast<int>(test.size())), crop};
    ViewSet tr{&train, render::parse_views(F.views_train, static_cast<int>(train.size())), crop};
    const auto t_list = parse_int_list(F.t_list, "--T-list");
    make_dirs(F.out + "/img");
    const std::string img = F.out + "/img/";
    const int th = std::max(1, F.threads);

    auto convert_model = [&](const nerf::Model& m, bool custom) {
      const auto calib = passes::calibration_inputs(m, F.data, F.downscale, F.calib_rays, 32768, 1);
      passes::ConvertSpec spec;
      spec.method = passes::parse_lambda_method(F.lambda);
      spec.T = 256;
      spec.t_temp = 256;
      spec.coding = F.coding;
      spec.seed = F.seed;
      spec.custom_norm = custom;
      return passes::convert(m, calib, spec);
    };
    auto ref = [&](const ir::SnnModel& snn, int T, int t_temp, sim::Decoding dec = sim::Decoding::PRECISE,
                   const std::string& coding = "", sim::EtsForm form = sim::EtsForm::EPSILON, int shift = -1) {  // -1: --bias-shift
      sim::ReferenceOptions o;
      o.T = T;
      o.t_temp = t_temp;
      o.decoding = dec;
      o.coding = coding;
      o.ets = form;
      if (!(shift < 0 ? F.bias_shift : shift > 0)) return std::make_unique<sim::ReferenceBackend>(snn, o);
      ir::SnnModel shifted = snn;  // the shift is V_th/(2T) for this run's T
      for (auto& n : shifted.nets) passes::shift_biases(n, T);
      shifted.meta["bias_shift"] = true;
      return std::make_unique<sim::ReferenceBackend>(shifted, o);
    };

    json J;
    J["scene"] = F.scene;
    J["model"] = F.model;
    J["data"] = F.data;
    J["setup"] = {{"eval_split", F.eval_split}, {"views_eval", ev.views}, {"views_train", tr.views}, {"crop", F.crop.empty() ? "full" : F.crop},
                  {"downscale", F.downscale}, {"width", test.width()}, {"height", test.height()},
                  {"lambda", F.lambda}, {"coding", F.coding}, {"seed", F.seed}, {"bias_shift", F.bias_shift}, {"tol_db", F.tol_db},
                  {"monotone_tol_db", F.mono_tol_db}, {"preset", ann.preset},
                  {"n_coarse", ann.n_coarse}, {"n_fine", ann.n_fine}, {"occupancy_grid", ann.grid.has_value()},
                  {"energy_model", "paper: 3.2 pJ/MAC, 0.1 pJ/AC (Eq. 22, Eq. 23 incl. input spikes, no bias adds)"}};

    // The SNN (custom normalisation) and the ANN on the evaluation views.
    const auto snn = convert_model(ann, true);
    ir::save_snn(F.out + "/snn.safetensors.tmp", snn);  // kept only to validate the file round trip
    fs::remove(F.out + "/snn.safetensors.tmp");
    J["calibration"] = snn.meta["calibration"];
    const auto settings = render::settings_from_snn(snn, F.model);
    sim::AnnBackend annb(ann);
    const auto A = render_set(ev, settings, annb, ann, 1, "ANN eval", nullptr);
    J["ann"] = {{"psnr_db", A.psnr}, {"psnr_views_db", A.psnr_views}, {"mac_per_image", static_cast<double>(A.ann_macs) / ev.views.size()}};
    for (size_t i = 0; i < ev.views.size(); ++i) {
      write_png(img + fmt::format("ann_v{}.png", ev.views[i]), A.images[i]);
      const auto& c = render::resolve_crop(crop, test.width(), test.height());
      write_png(img + fmt::format("gt_v{}.png", ev.views[i]), spikenerf::crop(test.images[static_cast<size_t>(ev.views[i])], c.x, c.y, c.w, c.h));
    }

    // Tables 1/2: PSNR against T, no ETS.
    json t12 = json::array(), t12s = json::array();
    std::vector<double> psnr_T, psnr_Ts;
    const bool shift_col = F.shift_column && !F.bias_shift;
    for (int T : t_list) {
      auto be = ref(snn, T, T);
      const auto r = render_set(ev, settings, *be, ann, th, fmt::format("T={}", T), &A.images);
      psnr_T.push_back(r.psnr);
      auto j = run_json(r, ev.views.size());
      j["T"] = T;
      t12.push_back(j);
      write_png(img + fmt::format("snn_T{}_v{}.png", T, ev.views[0]), r.images[0]);
      if (shift_col) {
        auto bs = ref(snn, T, T, sim::Decoding::PRECISE, "", sim::EtsForm::EPSILON, 1);
        const auto rs = render_set(ev, settings, *bs, ann, th, fmt::format("T={} bias shift", T), &A.images);
        psnr_Ts.push_back(rs.psnr);
        auto js = run_json(rs, ev.views.size());
        js["T"] = T;
        t12s.push_back(js);
      }
    }
    J["table12"] = t12;
    if (shift_col) {
      J["table12_bias_shift"] = t12s;
      J["table12_bias_shift_monotone_within_tol"] = non_decreasing(psnr_Ts, F.mono_tol_db);
    }
    const bool monotone = non_decreasing(psnr_T, F.mono_tol_db);
    J["table12_monotone_within_tol"] = monotone;
    std::vector<double> vs_ann;
    for (const auto& j : t12) vs_ann.push_back(j["psnr_vs_ann_db"].get<double>());
    const bool monotone_ann = non_decreasing(vs_ann, F.mono_tol_db);
    J["table12_vs_ann_monotone_within_tol"] = monotone_ann;

    // Fig. 9: T_temp sweep at T = 256 on train views, then the paper's rule.
    auto be256 = ref(snn, 256, 256);
    const auto A_tr = render_set(tr, settings, annb, ann, 1, "ANN train", nullptr);
    const auto R_tr = render_set(tr, settings, *be256, ann, th, "train T=256 no ETS", &A_tr.images);
    std::vector<int> tts;
    std::vector<double> tt_psnr, tt_ratio;
    json f9 = json::array();
    for (int tt = 8; tt <= 88; tt += 8) {
      auto be = ref(snn, 256, tt);
      const auto r = render_set(tr, settings, *be, ann, th, fmt::format("train T_temp={}", tt), &A_tr.images);
      auto j = run_json(r, tr.views.size());
      j["t_temp"] = tt;
      f9.push_back(j);
      tts.push_back(tt);
      tt_psnr.push_back(r.psnr);
      tt_ratio.push_back(j["energy_ratio_paper"].get<double>());
    }
    const int chosen = select_t_temp(tts, tt_psnr, tt_ratio, R_tr.psnr, F.tol_db);
    J["fig9"] = {{"T", 256}, {"no_ets", run_json(R_tr, tr.views.size())}, {"sweep", f9}, {"chosen_t_temp", chosen},
                 {"rule", fmt::format("largest energy ratio among T_temp whose PSNR and every larger T_temp's stay within {} dB of no-ETS", F.tol_db)}};

    // Table 3 (and the ETS rows of Tables 1/2) on the evaluation views.
    json t3;
    {
      auto be = ref(snn, 256, chosen);
      const auto r = render_set(ev, settings, *be, ann, th, fmt::format("eval T=256 T_temp={}", chosen), &A.images);
      size_t i256 = 0;
      for (size_t i = 0; i < t_list.size(); ++i)
        if (t_list[i] == 256) i256 = i + 1;
      json wo;
      if (i256) {
        wo = t12[i256 - 1];
      } else {
        auto b2 = ref(snn, 256, 256);
        wo = run_json(render_set(ev, settings, *b2, ann, th, "eval T=256", &A.images), ev.views.size());
      }
      t3 = {{"T", 256}, {"t_temp", chosen}, {"without_ets", wo}, {"with_ets", run_json(r, ev.views.size())}};
      write_png(img + fmt::format("snn_T256_ets{}_v{}.png", chosen, ev.views[0]), r.images[0]);
    }
    J["table3"] = t3;

    // Beyond the paper: deterministic input coding against Poisson, and the hardware ETS form.
    json extra = json::array();
    for (int T : {64, 256}) {
      auto be = ref(snn, T, T, sim::Decoding::PRECISE, "deterministic");
      auto j = run_json(render_set(ev, settings, *be, ann, th, fmt::format("deterministic T={}", T), &A.images),
                        ev.views.size());
      j["what"] = fmt::format("deterministic coding, T = {}, no ETS", T);
      extra.push_back(j);
    }
    {
      auto be = ref(snn, 256, chosen, sim::Decoding::PRECISE, "", sim::EtsForm::TAU);
      auto j = run_json(render_set(ev, settings, *be, ann, th, "ETS tau form", &A.images), ev.views.size());
      j["what"] = fmt::format("Poisson, T = 256, ETS hardware form (tau = ln 1e4), T_temp = {}", chosen);
      extra.push_back(j);
    }
    J["extra"] = extra;

    // Fig. 10: decodings; Fig. 11: no customised normalisation. T = 256, no ETS, first eval view.
    ViewSet one = ev;
    one.views = {ev.views[0]};
    std::vector<Image> ann_one = {A.images[0]};
    json f10;
    for (auto [name, dec] : {std::pair{"precise", sim::Decoding::PRECISE}, std::pair{"rate", sim::Decoding::RATE},
                             std::pair{"membrane", sim::Decoding::MEMBRANE}}) {
      auto be = ref(snn, 256, 256, dec);
      const auto r = render_set(one, settings, *be, ann, th, fmt::format("Fig.10 {}", name), &ann_one);
      f10[name] = {{"psnr_db", r.psnr}, {"psnr_vs_ann_db", r.psnr_vs_ann}};
      write_png(img + fmt::format("fig10_{}_v{}.png", name, one.views[0]), r.images[0]);
    }
    J["fig10"] = f10;
    {
      const auto snn_nc = convert_model(ann, false);
      auto be = ref(snn_nc, 256, 256);
      const auto r = render_set(one, settings, *be, ann, th, "Fig.11 no custom norm", &ann_one);
      J["fig11"] = {{"psnr_db", r.psnr}, {"psnr_vs_ann_db", r.psnr_vs_ann}, {"custom_norm_psnr_db", f10["precise"]["psnr_db"]}};
      write_png(img + fmt::format("fig11_nocustom_v{}.png", one.views[0]), r.images[0]);
    }

    // Tables 5/6: other architectures, T = 256, the scene's T_temp.
    json t56 = json::array();
    if (!F.cases.empty()) {
      std::stringstream ss(F.cases);
      std::string item;
      while (std::getline(ss, item, ',')) {
        const auto eq = item.find('=');
        if (eq == std::string::npos) fail("--cases '{}': expected NAME=MODEL", item);
        const std::string name = item.substr(0, eq), path = item.substr(eq + 1);
        const auto cm = nerf::load_model(path);
        const auto cs = convert_model(cm, true);
        const auto cset = render::settings_from_snn(cs, path);
        sim::AnnBackend cb(cm);
        const auto CA = render_set(ev, cset, cb, cm, 1, name + " ANN", nullptr);
        auto b0 = ref(cs, 256, 256);
        const auto r0 = render_set(ev, cset, *b0, cm, th, name + " T=256", &CA.images);
        auto b1 = ref(cs, 256, chosen);
        const auto r1 = render_set(ev, cset, *b1, cm, th, name + " ETS", &CA.images);
        t56.push_back({{"name", name}, {"model", path}, {"preset", cm.preset}, {"ann_psnr_db", CA.psnr},
                       {"t_temp", chosen}, {"without_ets", run_json(r0, ev.views.size())},
                       {"with_ets", run_json(r1, ev.views.size())}});
      }
    }
    J["table56"] = t56;
    J["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    // ---- Markdown ----
    std::string md;
    auto P = [&](auto&&... a) { md += fmt::format(std::forward<decltype(a)>(a)...); };
    const auto& c0 = render::resolve_crop(crop, test.width(), test.height());
    P("# Spiking-NeRF reproduction: {}\n\n", F.scene);
    const Flags defaults;
    P("Generated by `spikenerf paper --scene {} --model {} --data {} --out {} --views-eval {} --views-train {}{}{}{}{}{}{}` "
      "in {:.0f} s on this machine.\n\n",
      F.scene, F.model, F.data, F.out, F.views_eval, F.views_train, F.crop.empty() ? "" : " --crop " + F.crop,
      F.downscale > 1 ? fmt::format(" --downscale {}", F.downscale) : "", F.bias_shift ? " --bias-shift" : (F.shift_column ? " --shift-column" : ""),
      F.eval_split != defaults.eval_split ? " --eval-split " + F.eval_split : "",
      (F.t_list != defaults.t_list ? " --T-list " + F.t_list : "") +
          (F.tol_db != defaults.tol_db ? fmt::format(" --tol-db {}", F.tol_db) : "") +
          (F.mono_tol_db != defaults.mono_tol_db ? fmt::format(" --monotone-tol-db {}", F.mono_tol_db) : ""),
      F.cases.empty() ? "" : " --cases " + F.cases,
      J["wall_s"].get<double>());
    if (F.bias_shift)
      P("**Not the paper's conversion:** every IF bias carries + V_th/(2T) for the run's T (`--bias-shift`), so "
        "spike counts round instead of floor (compiler/passes/convert.hpp).\n\n");
    P("Setup: model preset `{}`, N_c = {}, N_f = {}, occupancy grid {}; {} views {} and train views {}, each a "
      "{}×{} window at ({}, {}) of {}×{} frames; λ by `{}`; {} input coding (seed {}); float64 reference backend. "
      "The paper renders full 400×400 frames of 200 test views with N_c = 64, N_f = 128, so absolute AC/energy "
      "numbers are per rendered window here and per full image in the paper; the ratios compare directly.\n\n",
      ann.preset, ann.n_coarse, ann.n_fine, ann.grid ? "on (from the ANN)" : "off", F.eval_split, fmt::join(ev.views, ","),
      fmt::join(tr.views, ","), c0.w, c0.h, c0.x, c0.y, test.width(), test.height(), F.lambda, F.coding, F.seed);

    P("## Tables 1/2: PSNR against T (no ETS)\n\n");
    P("ANN PSNR: **{:.2f} dB** (paper, synthetic scenes: Mic 33.28 ... Drums 25.54; Lego {:.2f}, Ship {:.2f}).\n\n", A.psnr,
      kPaper[2].nerf, kPaper[4].nerf);
    const std::string sh_head = shift_col ? " PSNR, bias shift (dB) | Δ to ANN, bias shift |" : "";
    const std::string sh_rule = shift_col ? "---|---|" : "";
    P("| T | PSNR (dB) | vs ANN image (dB) | ΔPSNR to ANN | ACs | paper Lego | paper Ship |{}\n|---|---|---|---|---|---|---|{}\n",
      sh_head, sh_rule);
    for (size_t i = 0; i < t_list.size(); ++i) {
      std::string pl = "", ps = "";
      for (size_t k = 0; k < kPaperT.size(); ++k)
        if (kPaperT[k] == t_list[i]) {
          pl = fmt::format("{:.2f}", kPaper[2].snn[k]);
          ps = fmt::format("{:.2f}", kPaper[4].snn[k]);
        }
      const std::string sh = shift_col ? fmt::format(" {:.2f} | {:+.2f} |", psnr_Ts[i], psnr_Ts[i] - A.psnr) : "";
      P("| {} | {:.2f} | {:.2f} | {:+.2f} | {} | {} | {} |{}\n", t_list[i], psnr_T[i], t12[i]["psnr_vs_ann_db"].get<double>(),
        psnr_T[i] - A.psnr, fmt_e(t12[i]["ops"]["ac"].get<double>()), pl, ps, sh);
    }
    P("| 256 + ETS (T_temp = {}) | {:.2f} | {:.2f} | {:+.2f} | {} | {:.2f} | {:.2f} |{}\n\n", chosen,
      t3["with_ets"]["psnr_db"].get<double>(), t3["with_ets"]["psnr_vs_ann_db"].get<double>(),
      t3["with_ets"]["psnr_db"].get<double>() - A.psnr, fmt_e(t3["with_ets"]["ops"]["ac"].get<double>()),
      kPaper[2].ets256, kPaper[4].ets256, shift_col ? " | |" : "");
    P("PSNR against ground truth non-decreasing in T within {} dB: **{}**; PSNR against the ANN's image non-decreasing: "
      "**{}**. At T = {} the SNN is {:+.2f} dB from the ANN against ground truth.\n\n",
      F.mono_tol_db, monotone ? "yes" : "no", monotone_ann ? "yes" : "no", t_list.back(), psnr_T.back() - A.psnr);
    if (shift_col)
      P("With the bias shift (`--shift-column`: + V_th/(2T) on every IF bias, re-applied for each T; not in the paper, "
        "docs/numerics.md \"Bias shift\"): non-decreasing in T within {} dB: **{}**; at T = {} the SNN is **{:+.2f} dB** "
        "from the ANN against ground truth. Everything below this table uses the paper's conversion.\n\n",
        F.mono_tol_db, J["table12_bias_shift_monotone_within_tol"].get<bool>() ? "yes" : "no", t_list.back(),
        psnr_Ts.back() - A.psnr);
    if (!monotone && monotone_ann)
      P("The SNN converges to the ANN (the PSNR against the ANN image grows with T); against ground truth it can pass "
        "the ANN's PSNR at an intermediate T because the SNN's residual error is partly uncorrelated with the ANN's own "
        "error, and then comes back to the ANN's value as T grows.\n\n");
    {
      const auto& c = t12[t12.size() > 5 ? 5 : t12.size() - 1];
      const double ss = std::max(1.0, c["sample_steps"].get<double>());
      P("Spikes per sample-step at T = {}: {:.1f} input, {:.1f} hidden (input spikes reach the first and the stage-2 "
        "layer, Eq. 23 counts them).\n\n",
        c["T"].get<int>(), c["input_spikes"].get<double>() / ss, c["spikes"].get<double>() / ss);
    }

    P("## Fig. 9: T_temp sweep at T = 256 on train views\n\n");
    P("No ETS: PSNR {:.2f} dB, energy ratio {:.3f}.\n\n| T_temp | PSNR (dB) | ΔPSNR vs no ETS | energy ratio | "
      "samples stopped |\n|---|---|---|---|---|\n",
      R_tr.psnr, J["fig9"]["no_ets"]["energy_ratio_paper"].get<double>());
    for (size_t i = 0; i < tts.size(); ++i) {
      const auto& j = f9[i];
      const double st = j["samples_stopped_ets"].get<double>(), co = j["samples_continued_ets"].get<double>();
      P("| {}{} | {:.2f} | {:+.3f} | {:.3f} | {:.1f}% |\n", tts[i], tts[i] == chosen ? " (chosen)" : "", tt_psnr[i],
        tt_psnr[i] - R_tr.psnr, tt_ratio[i], 100 * st / std::max(1.0, st + co));
    }
    P("\nRule: {}. Chosen **T_temp = {}** (paper: Lego 32, Ship 16, Ficus/Materials/Mic/Drums 16).\n\n",
      J["fig9"]["rule"].get<std::string>(), chosen);

    P("## Table 3: operations and energy at T = 256 (paper energy model)\n\n");
    const auto& wo = t3["without_ets"];
    const auto& wi = t3["with_ets"];
    P("| | ACs / image | energy / image (J) | ratio ANN/SNN | T_temp | PSNR (dB) |\n|---|---|---|---|---|---|\n");
    P("| ours, w/o ETS | {} | {} | {:.3f} | – | {:.2f} |\n", fmt_e(wo["ac_per_image"].get<double>()),
      fmt_e(wo["energy_j"]["snn_paper"].get<double>()), wo["energy_ratio_paper"].get<double>(), wo["psnr_db"].get<double>());
    P("| ours, with ETS | {} | {} | {:.3f} | {} | {:.2f} |\n", fmt_e(wi["ac_per_image"].get<double>()),
      fmt_e(wi["energy_j"]["snn_paper"].get<double>()), wi["energy_ratio_paper"].get<double>(), chosen, wi["psnr_db"].get<double>());
    P("| ours, ANN | {} MACs | {} | 1 | – | {:.2f} |\n", fmt_e(J["ann"]["mac_per_image"].get<double>()),
      fmt_e(wo["energy_j"]["ann_paper"].get<double>()), A.psnr);
    for (const auto& p : kPaper)
      P("| paper {} | {} → {} | {:.1f} → {:.1f} | {:.2f} → {:.2f} | {} | |\n", p.name, fmt_e(p.ac_wo), fmt_e(p.ac_w), p.e_wo,
        p.e_w, p.r_wo, p.r_w, p.t_temp);
    P("\nETS cost on eval views: {:+.3f} dB; ACs {} → {} ({:.1f}% of no-ETS).\n\n",
      wi["psnr_db"].get<double>() - wo["psnr_db"].get<double>(), fmt_e(wo["ops"]["ac"].get<double>()),
      fmt_e(wi["ops"]["ac"].get<double>()), 100 * wi["ops"]["ac"].get<double>() / std::max(1.0, wo["ops"]["ac"].get<double>()));

    P("## Beyond the paper: input coding and the hardware ETS form (eval views)\n\n| run | PSNR (dB) | vs ANN image (dB) | ACs | "
      "ratio ANN/SNN | samples stopped |\n|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < t_list.size(); ++i)
      if (t_list[i] == 64 || t_list[i] == 256)
        P("| Poisson coding, T = {}, no ETS | {:.2f} | {:.2f} | {} | {:.3f} | – |\n", t_list[i], psnr_T[i],
          t12[i]["psnr_vs_ann_db"].get<double>(), fmt_e(t12[i]["ops"]["ac"].get<double>()),
          t12[i]["energy_ratio_paper"].get<double>());
    for (const auto& j : extra)
      P("| {} | {:.2f} | {:.2f} | {} | {:.3f} | {} |\n", j["what"].get<std::string>(), j["psnr_db"].get<double>(),
        j["psnr_vs_ann_db"].get<double>(), fmt_e(j["ops"]["ac"].get<double>()), j["energy_ratio_paper"].get<double>(),
        j["samples_stopped_ets"].get<uint64_t>());
    P("| Poisson, T = 256, ETS paper form (ε = 0), T_temp = {} | {:.2f} | {:.2f} | {} | {:.3f} | {} |\n\n", chosen,
      wi["psnr_db"].get<double>(), wi["psnr_vs_ann_db"].get<double>(), fmt_e(wi["ops"]["ac"].get<double>()),
      wi["energy_ratio_paper"].get<double>(), wi["samples_stopped_ets"].get<uint64_t>());

    if (!t56.empty()) {
      P("## Tables 5/6: other architectures (T = 256, T_temp = {})\n\n", chosen);
      P("| network | ANN PSNR | SNN+ETS PSNR | ACs w/o ETS | ratio w/o | ACs with ETS | ratio with | paper (Ship) ANN / SNN / ratio w/o → with |\n|---|---|---|---|---|---|---|---|\n");
      for (const auto& c : t56) {
        std::string pp;
        for (const auto& p : kPaperCases)
          if (c["name"] == p.name) pp = fmt::format("{:.2f} / {:.2f} / {:.2f} → {:.2f}", p.ann, p.snn, p.r_wo, p.r_w);
        P("| {} | {:.2f} | {:.2f} | {} | {:.3f} | {} | {:.3f} | {} |\n", c["name"].get<std::string>(), c["ann_psnr_db"].get<double>(),
          c["with_ets"]["psnr_db"].get<double>(), fmt_e(c["without_ets"]["ac_per_image"].get<double>()),
          c["without_ets"]["energy_ratio_paper"].get<double>(), fmt_e(c["with_ets"]["ac_per_image"].get<double>()),
          c["with_ets"]["energy_ratio_paper"].get<double>(), pp);
      }
      P("\n");
    }

    P("## Figs. 10/11: decodings and the customised normalisation (T = 256, no ETS, {} view {})\n\n", F.eval_split, one.views[0]);
    P("| image | PSNR vs GT (dB) | PSNR vs ANN (dB) | file |\n|---|---|---|---|\n");
    P("| ANN | {:.2f} | – | img/ann_v{}.png |\n", A.psnr_views[0], one.views[0]);
    for (const char* n : {"precise", "rate", "membrane"})
      P("| SNN, {} decoding | {:.2f} | {:.2f} | img/fig10_{}_v{}.png |\n", n, f10[n]["psnr_db"].get<double>(),
        f10[n]["psnr_vs_ann_db"].get<double>(), n, one.views[0]);
    P("| SNN, no custom normalisation (Fig. 11) | {:.2f} | {:.2f} | img/fig11_nocustom_v{}.png |\n\n",
      J["fig11"]["psnr_db"].get<double>(), J["fig11"]["psnr_vs_ann_db"].get<double>(), one.views[0]);
    P("Ground truth: img/gt_v{}.png. The paper shows unrecognisable images for fire-rate and membrane decoding and "
      "\"very low\" PSNR without the customised normalisation.\n\n",
      one.views[0]);

    P("## Calibration (coarse net)\n\n| layer | λ | max | p99.9 | α (TCL) | active | saturated | < 1/T |\n|---|---|---|---|---|---|---|---|\n");
    for (const auto& l : J["calibration"][0]["layers"])
      P("| {} | {:.4g} | {:.4g} | {:.4g} | {} | {:.1f}% | {:.3f}% | {:.3f}% |\n", l["name"].get<std::string>(),
        l["lambda"].get<double>(), l["max"].get<double>(), l["p99.9"].get<double>(),
        l["alpha"].is_null() ? "–" : fmt::format("{:.4g}", l["alpha"].get<double>()), 100 * l["frac_nonzero"].get<double>(),
        100 * l["frac_saturated"].get<double>(), 100 * l["frac_sub_step"].get<double>());
    P("\nInput groups:");
    for (const auto& g : J["calibration"][0]["groups"])
      P(" {} λ = {:.4g};", g["name"].get<std::string>(), g["lambda"].get<double>());
    P("\n");

    write_file_atomic(F.out + "/report.json", J.dump(2) + "\n");
    write_file_atomic(F.out + "/report.md", md);
    fmt::print("wrote {}/report.md and report.json ({:.0f} s)\n", F.out, J["wall_s"].get<double>());
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
