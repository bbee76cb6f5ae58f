// `spikenerf render`: one command, one set of flags (DESIGN.md "The command line"), any
// backend. It builds the backends, hands them to the host renderer (sim/render), writes the
// images and the JSON report of docs/reports.md.
#include "cli/registry.hpp"
#include "compiler/ir/snn.hpp"
#include "compiler/isa/program_io.hpp"
#include "sim/ann/ann_backend.hpp"
#include "sim/common/energy_paper.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/reference/reference_backend.hpp"
#include "sim/render/frame.hpp"
#include "sim/render/overrides.hpp"
#include "sim/render/renderer.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/image.hpp"
#include "workloads/nerf/model.hpp"

// Backends that land later are wired in as their headers appear.
#if __has_include("sim/systemc/systemc_backend.hpp") && __has_include("arch/src/spec.hpp")
#include "arch/src/spec.hpp"
#include "sim/systemc/systemc_backend.hpp"
#define SPIKENERF_HAVE_SYSTEMC 1
#endif
// The rtl library is real only once rtl/src has its top module (rtl/CMakeLists.txt).
#if __has_include("rtl/tb/rtl_backend.hpp") && __has_include("rtl/src/snpu_top.sv")
#include "rtl/tb/rtl_backend.hpp"
#define SPIKENERF_HAVE_RTL 1
#endif
#if __has_include("sim/common/energy_arch.hpp") && __has_include("arch/src/spec.hpp")
#include "arch/src/spec.hpp"
#include "sim/common/dataflow_model.hpp"
#include "sim/common/energy_arch.hpp"
#define SPIKENERF_HAVE_ENERGY_ARCH 1
#endif

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace spikenerf::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct Flags {
  std::string backend = "ann", model, program, arch, ann_arch = "iso", ann, data, split = "test", views, crop, out, report;
  int downscale = 1, threads = 2, packet_rays = 64;
  std::optional<int> T, t_temp;
  std::optional<std::string> coding, ets;
  std::optional<uint32_t> seed;
  bool compare_golden = false, exr = false, quiet = false, no_images = false;
  std::string occupancy = "auto", early_stop = "off";
  double tau = 9.210340371976184;
  std::vector<uint32_t> df_windows, df_batches;  // dataflow model grid (golden)
};

bool on_off(const std::string& v, const char* flag, bool auto_value) {
  if (v == "on") return true;
  if (v == "off") return false;
  if (v == "auto") return auto_value;
  fail("{} '{}': expected on, off or auto", flag, v);
}

// The backends of one render: one per thread (systemc and rtl: one, they are single-threaded).
struct BackendSet {
  std::vector<std::unique_ptr<sim::Backend>> owned;
  std::vector<sim::Backend*> primary, compare;
};

struct SnnInfo {
  int T = 0, t_temp = 0;
  std::string coding, ets = "tau";  // programs always run the hardware ETS form
  uint32_t seed = 0;
};

struct ViewOut {
  int view = 0;
  double psnr = 0, ssim = 0;
  std::optional<double> psnr_vs_ann, psnr_vs_golden;
  render::RenderStats stats;
};

// One render of every view with one backend set.
struct Pass {
  std::vector<ViewOut> views;
  std::vector<Image> images, depth, compare_images;
  render::RenderStats total;
  double wall_s = 0;
};

Pass run_pass(const std::string& label, const dataset::Dataset& ds, const std::vector<int>& views,
              const render::Crop& w, const render::RenderSettings& s, const BackendSet& b,
              render::RenderOptions opt, bool progress) {
  Pass p;
  const auto t0 = std::chrono::steady_clock::now();
  const int per_view = render::n_packets(static_cast<size_t>(w.w) * w.h, opt);
  render::Progress bar(label, static_cast<uint64_t>(per_view) * views.size(), "packets", progress);
  opt.progress = &bar;
  for (int v : views) {
    const auto rays = render::window_rays(ds.cams[static_cast<size_t>(v)], static_cast<uint32_t>(v), w);
    render::RenderOutput o = render::render_rays(rays, s, b.primary, b.compare, opt);
    ViewOut vo;
    vo.view = v;
    vo.stats = o.stats;
    Image img = render::color_image(o.pixels, w.w, w.h);
    const Image gt = crop(ds.images[static_cast<size_t>(v)], w.x, w.y, w.w, w.h);
    vo.psnr = psnr(img, gt);
    vo.ssim = ssim(img, gt);
    if (!o.compare_pixels.empty()) {
      Image c = render::color_image(o.compare_pixels, w.w, w.h);
      vo.psnr_vs_golden = psnr(img, c);
      p.compare_images.push_back(std::move(c));
    }
    p.total.add(o.stats);
    p.views.push_back(vo);
    p.images.push_back(std::move(img));
    p.depth.push_back(render::depth_image(o.pixels, w.w, w.h, s.near, s.far));
  }
  bar.finish();
  p.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

double mean(const std::vector<ViewOut>& v, double ViewOut::*f) {
  double s = 0;
  for (const auto& x : v) s += x.*f;
  return v.empty() ? 0 : s / v.size();
}

// Σ per net of Eq. 22 MACs per sample × the samples that net evaluated: the ANN's work on
// exactly the samples this render sent to the backend.
uint64_t ann_macs(const render::RenderSettings& s, const render::RenderStats& st) {
  return s.macs_per_sample[0] * st.evaluated_net[0] + s.macs_per_sample[1] * st.evaluated_net[1];
}

json counters_json(const sim::Counters& c) {
  json j{{"samples", c.samples},         {"sample_steps", c.sample_steps}, {"input_spikes", c.input_spikes},
         {"spikes", c.spikes},           {"ac", c.ac},                     {"bias_add", c.bias_add},
         {"mac", c.mac},                 {"saturations", c.saturations},   {"ets_stopped", c.ets_stopped},
         {"ets_continued", c.ets_continued}, {"weight_reads", c.weight_reads}, {"vmem_reads", c.vmem_reads},
         {"vmem_writes", c.vmem_writes}, {"rng_calls", c.rng_calls},       {"cycles", c.cycles}};
  j["spikes_per_layer"] = c.spikes_per_layer;
  j["ac_per_layer"] = c.ac_per_layer;
  j["stalls"] = c.stalls;
  j["busy"] = c.busy;
  if (!c.reuse.empty()) j["reuse"] = c.reuse;  // time_batched layers (docs/architecture.md, "Dataflows")
  return j;
}

std::string scene_name(const std::string& data) {
  fs::path p = fs::path(data).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

void write_images(const std::string& out, const std::string& split, const Pass& p, const Pass* ann,
                  const dataset::Dataset& ds, const render::Crop& w, bool exr) {
  make_dirs(out);
  for (size_t i = 0; i < p.views.size(); ++i) {
    const int v = p.views[i].view;
    const std::string base = fmt::format("{}/{}_{:03d}", out, split, v);
    write_png(base + ".png", p.images[i]);
    write_png(base + "_depth.png", p.depth[i]);
    const Image gt = crop(ds.images[static_cast<size_t>(v)], w.x, w.y, w.w, w.h);
    write_png(base + "_gt.png", gt);
    write_png(base + "_diff_gt.png", render::diff_image(p.images[i], gt, 4.f));
    if (exr) {
      write_exr(base + ".exr", p.images[i]);
      write_exr(base + "_depth.exr", p.depth[i]);
    }
    if (!p.compare_images.empty()) {
      write_png(base + "_golden.png", p.compare_images[i]);
      write_png(base + "_diff_golden.png", render::diff_image(p.images[i], p.compare_images[i], 64.f));
    }
    if (ann) {
      write_png(base + "_ann.png", ann->images[i]);
      write_png(base + "_diff_ann.png", render::diff_image(p.images[i], ann->images[i], 16.f));
    }
  }
}

Registrar reg("render", "render views of a dataset through a backend (ann, reference, golden, systemc, rtl)", [](CLI::App& sub) {
  auto f = std::make_shared<Flags>();
  sub.add_option("--backend", f->backend, "ann|reference|golden|systemc|rtl")
      ->check(CLI::IsMember({"ann", "reference", "golden", "systemc", "rtl"}))
      ->capture_default_str();
  sub.add_option("--model", f->model, "the ANN (backend ann) or SNN (backend reference) model file");
  sub.add_option("--program", f->program, "a compiled program (golden, systemc, rtl)");
  sub.add_option("--arch", f->arch, "architecture spec (systemc, rtl): a file or a name in arch/configs");
  sub.add_option("--ann-arch", f->ann_arch, "the ANN accelerator spec for energy_j.ann_arch; iso: the iso-area partner of --arch (arch/configs/ann_<arch>.yaml, else ann_baseline)")->capture_default_str();
  sub.add_option("--ann", f->ann, "the source ANN model: occupancy grid and the psnr_vs_ann_db baseline (SNN backends)");
  sub.add_option("--data", f->data, "dataset folder (nerf_synthetic layout)")->required();
  sub.add_option("--split", f->split, "train|val|test")->check(CLI::IsMember({"train", "val", "test"}))->capture_default_str();
  sub.add_option("--views", f->views, "views to render: 0-19 or 0,5,9 (default: all)");
  sub.add_option("--crop", f->crop, "X,Y,W,H pixel window of each view; PSNR/SSIM over the window");
  sub.add_option("--downscale", f->downscale, "image downscale factor, as in the loader")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--out", f->out, "folder for the renders and images");
  sub.add_option("--report", f->report, "JSON report (docs/reports.md)");
  sub.add_option("--T", f->T, "SNN time steps (reference: any; programs: where the ISA allows)");
  sub.add_option("--t-temp", f->t_temp, "ETS phase-1 steps (= T: no ETS)");
  sub.add_option("--coding", f->coding, "input coding: poisson|deterministic")->check(CLI::IsMember({"poisson", "deterministic"}));
  sub.add_option("--seed", f->seed, "input-spike seed");
  sub.add_option("--ets", f->ets, "reference only: ETS rule epsilon (paper, w_i <= 0) or tau (the hardware's, as golden)")
      ->check(CLI::IsMember({"epsilon", "tau"}));
  sub.add_flag("--compare-golden", f->compare_golden, "also run golden on the same samples (bit_exact_vs_golden)");
  sub.add_option("--occupancy", f->occupancy, "skip empty space with the ANN's occupancy grid: on|off|auto (auto: on when the model has one)")->capture_default_str();
  sub.add_option("--early-stop", f->early_stop, "early ray termination once Σσδ ≥ τ: on|off")->capture_default_str();
  sub.add_option("--tau", f->tau, "early-stop cut on Σσδ (ln 1e4 = T below 1e-4)")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--threads", f->threads, "render threads (systemc and rtl run one)")->check(CLI::Range(1, 256))->capture_default_str();
  sub.add_option("--packet-rays", f->packet_rays, "rays per packet")->check(CLI::Range(1, 65536))->capture_default_str();
  sub.add_flag("--exr", f->exr, "also write EXR renders and depth");
  sub.add_flag("--no-images", f->no_images, "write only the report");
  sub.add_flag("--quiet", f->quiet, "no progress bar");
  sub.add_option("--dataflow-windows", f->df_windows,
                 "golden with --arch: time windows W of the time_batched dataflow model (report key dataflow_model; "
                 "parallel steps P from --arch's time_batch.parallel_steps, min(P, W) per window, update units from its "
                 "time_batch.update_units)")
      ->delimiter(',')->check(CLI::Range(1, 8192));
  sub.add_option("--dataflow-batches", f->df_batches, "golden with --arch: sample batches B of the dataflow model")
      ->delimiter(',')->check(CLI::Range(1, 65536));
  return [f]() -> int {
    const auto t_start = std::chrono::steady_clock::now();
    const Flags& F = *f;
    const std::string& be = F.backend;
    const bool is_ann = be == "ann", is_ref = be == "reference", is_prog = !is_ann && !is_ref;
    if ((is_ann || is_ref) && F.model.empty()) fail("render --backend {}: needs --model FILE", be);
    if (is_prog && F.program.empty()) fail("render --backend {}: needs --program FILE", be);
    if (is_ann && (F.T || F.t_temp || F.coding || F.seed))
      fail("render --backend ann: --T, --t-temp, --coding and --seed apply to SNN backends only");
    if (F.ets && !is_ref) fail("render --ets: only the reference backend has a choice (programs run the hardware form)");
    if ((be == "systemc" || be == "rtl") && F.arch.empty()) fail("render --backend {}: needs --arch FILE", be);
    if (F.compare_golden && !is_prog) fail("render --compare-golden needs a program backend (golden, systemc, rtl)");
    if (F.out.empty() && F.report.empty()) fail("render: give --out DIR and/or --report FILE");

    const dataset::Dataset ds = dataset::load_dataset(F.data, F.split, F.downscale);
    const std::vector<int> views = render::parse_views(F.views, static_cast<int>(ds.size()));
    const render::Crop win = render::resolve_crop(render::parse_crop(F.crop), ds.width(), ds.height());

    // Models and settings.
    std::optional<nerf::Model> ann;
    if (is_ann) ann = nerf::load_model(F.model);
    else if (!F.ann.empty()) ann = nerf::load_model(F.ann);
    std::optional<ir::SnnModel> snn;
    std::optional<isa::Program> prog;
    render::RenderSettings s;
    SnnInfo si;
    json overrides_applied = json::object();
    if (is_ann) {
      s = render::settings_from_model(*ann);
    } else if (is_ref) {
      snn = ir::load_snn(F.model);
      if (F.seed) snn->seed = *F.seed;
      s = render::settings_from_snn(*snn, F.model);
    } else {
      prog = isa::load_program(F.program);
      render::SnnOverrides o{F.T, F.t_temp, F.coding, F.seed};
      render::apply_overrides(*prog, o, F.program);
      s = render::settings_from_program(*prog, F.program);
      si.T = prog->meta.at("T").get<int>();
      si.t_temp = prog->meta.at("t_temp").get<int>();
      si.coding = prog->nets[0].consts.coding == isa::Coding::POISSON ? "poisson" : "deterministic";
      si.seed = prog->nets[0].consts.seed;
    }
    if (s.macs_per_sample[0] == 0 && ann) {
      s.macs_per_sample[0] = nerf::macs_per_sample(ann->coarse);
      s.macs_per_sample[1] = ann->fine ? nerf::macs_per_sample(*ann->fine) : s.macs_per_sample[0];
    }
    if (ann && !is_ann) {
      const render::RenderSettings as = render::settings_from_model(*ann);
      if (as.n_inputs() != s.n_inputs() || as.near != s.near || as.far != s.far || as.n_coarse != s.n_coarse ||
          as.n_fine != s.n_fine)
        fail("--ann {}: its render settings ({}) differ from the SNN's ({})", F.ann, as.to_json().dump(), s.to_json().dump());
    }

    render::RenderOptions opt;
    opt.packet_rays = F.packet_rays;
    opt.tau = F.tau;
    opt.early_stop = on_off(F.early_stop, "--early-stop", false);
    const bool have_grid = ann && ann->grid;
    const bool occ = on_off(F.occupancy, "--occupancy", have_grid);
    if (occ && !have_grid)
      fail("--occupancy on: no occupancy grid ({})", ann ? "the ANN model has none" : "give the source ANN with --ann FILE");
    if (occ) {
      const nerf::OccupancyGrid* g = &*ann->grid;
      opt.occupied = [g](const float x[3]) { return g->occupied(x); };
    }

    // Backends.
    std::optional<sim::DataflowTally> tally;
    if (!F.df_windows.empty() || !F.df_batches.empty()) {
      if (be != "golden" || F.arch.empty()) fail("--dataflow-windows/--dataflow-batches need --backend golden and --arch");
      sim::DataflowGrid g;
      if (!F.df_windows.empty()) g.windows = F.df_windows;
      if (!F.df_batches.empty()) g.batches = F.df_batches;
      const arch::ArchSpec as = arch::load_arch_named(F.arch);
      g.parallel_steps = as.time_batch.parallel_steps;  // 1 without it
      g.update_units = as.time_batch.update_units;      // 1 without it
      tally.emplace(*prog, g);
    }
    const bool single = be == "systemc" || be == "rtl";
    const int nt = single ? 1 : F.threads;
    BackendSet bs;
    std::optional<sim::ReferenceOptions> ropt;
    if (is_ann) {
      for (int t = 0; t < nt; ++t) bs.owned.push_back(std::make_unique<sim::AnnBackend>(*ann));
    } else if (is_ref) {
      sim::ReferenceOptions ro;
      if (F.T) ro.T = *F.T;
      if (F.t_temp) ro.t_temp = *F.t_temp;
      if (F.coding) ro.coding = *F.coding;
      if (F.ets) ro.ets = sim::parse_ets_form(*F.ets);
      auto rb = std::make_unique<sim::ReferenceBackend>(*snn, ro);
      si.T = rb->T();
      si.t_temp = rb->t_temp();
      si.coding = rb->deterministic() ? "deterministic" : "poisson";
      si.seed = snn->seed;
      si.ets = ro.ets == sim::EtsForm::TAU ? "tau" : "epsilon";
      bs.owned.push_back(std::move(rb));  // run() is const inside: one serves every thread
    } else if (be == "golden") {
      for (int t = 0; t < nt; ++t) {
        auto gb = std::make_unique<sim::GoldenBackend>(*prog);
        if (tally) gb->set_dataflow_tally(&*tally);
        bs.owned.push_back(std::move(gb));
      }
    } else if (be == "systemc") {
#ifdef SPIKENERF_HAVE_SYSTEMC
      bs.owned.push_back(std::make_unique<sim::SystemcBackend>(*prog, arch::load_arch_named(F.arch)));
#else
      fail("render --backend systemc: this build has no SystemC backend yet");
#endif
    } else {
#ifdef SPIKENERF_HAVE_RTL
      bs.owned.push_back(std::make_unique<rtl::RtlBackend>(*prog, arch::load_arch_named(F.arch)));
#else
      fail("render --backend rtl: this build has no RTL backend yet");
#endif
    }
    for (int t = 0; t < nt; ++t) bs.primary.push_back(bs.owned[is_ref ? 0 : static_cast<size_t>(t)].get());
    std::vector<std::unique_ptr<sim::Backend>> golden_owned;
    if (F.compare_golden)
      for (int t = 0; t < nt; ++t) {
        golden_owned.push_back(std::make_unique<sim::GoldenBackend>(*prog));
        bs.compare.push_back(golden_owned.back().get());
      }

    const bool progress = !F.quiet;
    Pass main = run_pass("render " + be, ds, views, win, s, bs, opt, progress);

    // The ANN baseline on the same views, window and scene-adaptive options.
    std::optional<Pass> base;
    if (ann && !is_ann) {
      BackendSet ab;
      for (int t = 0; t < F.threads; ++t) {
        ab.owned.push_back(std::make_unique<sim::AnnBackend>(*ann));
        ab.primary.push_back(ab.owned.back().get());
      }
      base = run_pass("render ann (baseline)", ds, views, win, render::settings_from_model(*ann), ab, opt, progress);
      for (size_t i = 0; i < main.views.size(); ++i) main.views[i].psnr_vs_ann = psnr(main.images[i], base->images[i]);
    }

    if (!F.out.empty() && !F.no_images) write_images(F.out, F.split, main, base ? &*base : nullptr, ds, win, F.exr);

    // The report (docs/reports.md).
    const render::RenderStats& st = main.total;
    const sim::Counters& c = st.counters;
    json j;
    j["schema"] = "spikenerf.render.v1";
    j["scene"] = scene_name(F.data);
    j["data"] = F.data;
    j["split"] = F.split;
    j["views"] = views;
    j["crop"] = {win.x, win.y, win.w, win.h};
    j["width"] = ds.width();
    j["height"] = ds.height();
    j["downscale"] = F.downscale;
    j["backend"] = be;
    j["model"] = F.model.empty() ? json(nullptr) : json(F.model);
    j["program"] = F.program.empty() ? json(nullptr) : json(F.program);
    j["arch"] = F.arch.empty() ? json(nullptr) : json(F.arch);
    j["ann_model"] = is_ann ? json(F.model) : (F.ann.empty() ? json(nullptr) : json(F.ann));
    j["settings"] = s.to_json();
    j["options"] = {{"occupancy", occ},         {"early_stop", opt.early_stop}, {"tau", opt.tau},
                    {"threads", nt},            {"packet_rays", opt.packet_rays}, {"march_chunk", opt.march_chunk},
                    {"compare_golden", F.compare_golden}};
    j["psnr_db"] = mean(main.views, &ViewOut::psnr);
    j["ssim"] = mean(main.views, &ViewOut::ssim);
    json pv = json::array();
    for (const auto& v : main.views) {
      json x{{"view", v.view},
             {"psnr_db", v.psnr},
             {"ssim", v.ssim},
             {"samples_evaluated", v.stats.samples_evaluated},
             {"ac", v.stats.counters.ac},
             {"cycles", v.stats.counters.cycles}};
      if (v.psnr_vs_ann) x["psnr_vs_ann_db"] = *v.psnr_vs_ann;
      if (v.psnr_vs_golden) x["psnr_vs_golden_db"] = *v.psnr_vs_golden;
      pv.push_back(x);
    }
    j["per_view"] = pv;
    j["rays"] = st.rays;
    const double saved = st.samples_total ? 1.0 - static_cast<double>(st.samples_evaluated) / st.samples_total : 0.0;
    j["samples"] = {{"total", st.samples_total},
                    {"evaluated", st.samples_evaluated},
                    {"coarse", st.evaluated_net[0]},
                    {"fine", st.evaluated_net[1]},
                    {"skipped_occupancy", st.skipped_occupancy},
                    {"skipped_early", st.skipped_early},
                    {"stopped_ets", c.ets_stopped},
                    {"saved_fraction", saved}};
    const uint64_t mac = ann_macs(s, st);
    const sim::PaperEnergy pe = sim::paper_energy(mac, c);
    j["ops"] = {{"mac_ann", mac},
                {"ac", c.ac},
                {"bias_add", c.bias_add},
                {"spikes", c.spikes},
                {"input_spikes", c.input_spikes},
                {"saturations", c.saturations}};
    j["energy_j"] = {{"ann_paper", pe.ann_j}};
    j["counters"] = counters_json(c);
    if (!is_ann) {
      j["T"] = si.T;
      j["t_temp"] = si.t_temp;
      j["coding"] = si.coding;
      j["seed"] = si.seed;
      j["ets"] = si.ets;
      j["energy_j"]["snn_paper"] = pe.snn_j;
      j["ops"]["mac_direct"] = c.mac;  // a direct input layer's MACs (issue 13), 0 without one
      j["energy_ratio_paper"] = pe.ratio;
      j["mean_t_actual"] = st.samples_evaluated ? static_cast<double>(st.t_actual_sum) / st.samples_evaluated : 0.0;
      j["psnr_vs_ann_db"] = nullptr;
      if (base) {
        double m = 0;
        for (const auto& v : main.views) m += *v.psnr_vs_ann;
        j["psnr_vs_ann_db"] = m / main.views.size();
        j["ann"] = {{"psnr_db", mean(base->views, &ViewOut::psnr)},
                    {"ssim", mean(base->views, &ViewOut::ssim)},
                    {"samples_evaluated", base->total.samples_evaluated},
                    {"wall_s", base->wall_s}};
      }
    }
    if (is_prog) {
      j["cycles"] = c.cycles;
      j["stalls"] = c.stalls;
      json util = json::object();
      for (const auto& [unit, busy] : c.busy) util[unit] = c.cycles ? static_cast<double>(busy) / c.cycles : 0.0;
      j["utilization"] = util;
    }
    if (is_prog && !F.arch.empty()) {
#ifdef SPIKENERF_HAVE_ENERGY_ARCH
      sim::ArchRunShape shape;
      shape.rays = st.rays;
      shape.frame_rays = static_cast<uint64_t>(ds.width()) * ds.height();
      shape.samples_per_net = {st.evaluated_net[0], st.evaluated_net[1]};
      const arch::ArchSpec snn_spec = arch::load_arch_named(F.arch);
      const json a = sim::arch_report(c, *prog, snn_spec,
                                      arch::load_arch_named(F.ann_arch == "iso" ? arch::iso_area_ann(snn_spec) : F.ann_arch), shape);
      if (tally) {
        const arch::ArchSpec ann_spec = arch::load_arch_named(F.ann_arch == "iso" ? arch::iso_area_ann(snn_spec) : F.ann_arch);
        j["dataflow_model"] = sim::dataflow_report(*tally, c, *prog, snn_spec, arch::load_energy_named(snn_spec.tech_node),
                                                   ann_spec, arch::load_energy_named(ann_spec.tech_node),
                                                   shape.samples_per_net);
      }
      for (const auto& [k, v] : a.items()) {
        if (k == "energy_j") {
          for (const auto& [ek, ev] : v.items())
            if (ek == "ratio_ann_over_snn") j["energy_ratio_arch"] = ev;
            else j["energy_j"][ek] = ev;
        } else {
          j[k] = v;
        }
      }
#endif
    }
    if (F.compare_golden) {
      j["bit_exact_vs_golden"] = st.mismatches == 0;
      j["mismatches"] = st.mismatches;
      j["compared_outputs"] = st.compared_outputs;
      j["golden_s"] = st.compare_s;
    }
    j["backend_s"] = st.backend_s;
    j["sim_samples_per_s"] = st.backend_s > 0 ? st.samples_evaluated / st.backend_s : 0.0;
    j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (!F.report.empty()) {
      const fs::path rp(F.report);
      if (rp.has_parent_path()) make_dirs(rp.parent_path().string());
      write_file_atomic(F.report, j.dump(2) + "\n");
    }
    fmt::print("{} {} {} views {} ({}x{}): PSNR {:.3f} dB, SSIM {:.4f}, {} of {} samples evaluated ({:.1f}% saved), {:.1f} s\n",
               be, j["scene"].get<std::string>(), F.split, views.size(), win.w, win.h, j["psnr_db"].get<double>(),
               j["ssim"].get<double>(), st.samples_evaluated, st.samples_total, 100 * saved, j["wall_s"].get<double>());
    if (j.contains("psnr_vs_ann_db") && !j["psnr_vs_ann_db"].is_null())
      fmt::print("  vs ANN: {:.3f} dB (ANN PSNR {:.3f} dB); paper energy ratio {:.3f}\n", j["psnr_vs_ann_db"].get<double>(),
                 j["ann"]["psnr_db"].get<double>(), pe.ratio);
    if (F.compare_golden)
      fmt::print("  vs golden: {} ({} mismatches of {} outputs)\n", st.mismatches == 0 ? "bit-exact" : "DIFFERENT",
                 st.mismatches, st.compared_outputs);
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
