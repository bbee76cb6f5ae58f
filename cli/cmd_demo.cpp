// `spikenerf demo`: the README's main job (issue 8). On the built-in default scene it runs the
// whole pipeline with the shipped model: scene -> convert -> compile -> render through golden
// (and the ANN baseline) -> one crop through systemc and rtl, each checked bit for bit against
// golden -> the dataflow model (event and time_batched W × B, issue 14) on the crop's samples ->
// the QCFS model on `<arch>_ptb` (parallel steps) through systemc on the crop -> OUT/report.json,
// OUT/summary.md and a summary table. Every stage after the scene is the user-facing subcommand
// run as a child process, so the demo exercises exactly what a user runs, and each stage's log
// is kept in OUT/logs.
#include "cli/registry.hpp"
#include "reports/src/sweep.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/image.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/scenes/scene.hpp"
#include "spikenerf_paths.hpp"

#include <fmt/core.h>
#include <sys/resource.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

namespace spikenerf::cli {
namespace {

struct DemoSpec {
  std::string out = "reports/out/demo";
  int res = 100;
  uint64_t seed = 0;
  int views = 4;  // ground-truth views written to OUT/views
  int dataset_views = 0;  // views per split of the dataset; 0: nerf_synthetic's 100/100/200
  int calib_rays = 512;   // training rays for the calibration (convert --calib-rays)
  std::string model;         // default: workloads/models/spheres.safetensors
  std::string arch = "default";
  std::string render_views = "0-3";  // test views rendered through golden and the ANN
  std::string crop = "48,48,4,4";  // the window run through systemc and rtl (view 0): rtl took >6 min for 8x8 at T=256
  int T = 256;
  int t_temp = 16;
  int threads = 2;
  // Issue 13: the QCFS model's row beside the float model's. "none" skips it; qcfs_T 0: T = L.
  std::string qcfs_model;  // default: workloads/models/spheres_qcfs32_signed.safetensors
  int qcfs_T = 0;
  // Issue 14: the dataflow model's W × B grid, run by golden on the systemc crop's samples.
  std::string df_windows = "1,2,4,8,16,32", df_batches = "1,2,4";
};

// The QCFS model the demo runs, or "" for none.
std::string qcfs_model_of(const DemoSpec& spec) {
  if (spec.qcfs_model == "none") return "";
  return spec.qcfs_model.empty() ? std::string(SPIKENERF_SOURCE_DIR) + "/workloads/models/spheres_qcfs32_signed.safetensors"
                                 : spec.qcfs_model;
}

std::string fs_stem(const std::string& path) {
  const size_t a = path.find_last_of('/');
  std::string n = a == std::string::npos ? path : path.substr(a + 1);
  const size_t d = n.find('.');
  return d == std::string::npos ? n : n.substr(0, d);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU seconds (user + system) of the finished child processes so far.
double child_cpu_s() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void progress_bar(const char* what, int done, int total) {
  // Redrawn only when the bar grows, and only on a terminal: logs get the final line alone.
  static int last_fill = -1;
  const int width = 30, fill = total > 0 ? done * width / total : width;
  if (fill == last_fill && done != total) return;
  last_fill = fill;
  if (!::isatty(2) && done != total) return;
  fmt::print(stderr, "\r{} [{}{}] {}/{}", what, std::string(static_cast<size_t>(fill), '#'),
             std::string(static_cast<size_t>(width - fill), ' '), done, total);
  if (done == total) {
    fmt::print(stderr, "\n");
    last_fill = -1;
  }
  std::fflush(stderr);
}

// Stage 1: the default scene as a nerf_synthetic dataset in OUT/scene.
nlohmann::ordered_json stage_scene(const DemoSpec& spec, const scenes::Scene& scene) {
  dataset::DatasetSpec ds;
  ds.res = spec.res;
  ds.seed = spec.seed;
  if (spec.dataset_views > 0) ds.n_train = ds.n_val = ds.n_test = spec.dataset_views;
  const std::string dir = spec.out + "/scene";
  const auto t0 = std::chrono::steady_clock::now();
  dataset::write_dataset(scene, dir, ds, [](int d, int n) { progress_bar("scene", d, n); });
  return {{"name", scene.name()}, {"dir", dir},          {"res", ds.res},
          {"seed", ds.seed},      {"train", ds.n_train}, {"val", ds.n_val},
          {"test", ds.n_test},    {"seconds", seconds_since(t0)}};
}

// Stage 2: read the test split back through the loader and write the first views, composited
// over white, as PNG (8-bit) and EXR (exact float). The PSNR of the 8-bit file against the
// exact ground truth checks the whole write/read path (it is limited only by quantisation).
nlohmann::ordered_json stage_views(const DemoSpec& spec, const scenes::Scene& scene) {
  const auto ds = dataset::load_dataset(spec.out + "/scene", "test", 1);
  const std::string dir = spec.out + "/views";
  make_dirs(dir);
  nlohmann::ordered_json views = nlohmann::ordered_json::array();
  const int n = std::min<int>(spec.views, static_cast<int>(ds.size()));
  for (int k = 0; k < n; ++k) {
    const auto exact = composite_over(dataset::render_ground_truth(scene, ds.cams[static_cast<size_t>(k)], ds.near, ds.far));
    const std::string stem = fmt::format("{}/gt_test_{:03d}", dir, k);
    write_png(stem + ".png", exact);
    write_exr(stem + ".exr", exact);
    const double p = psnr(ds.images[static_cast<size_t>(k)], exact);
    views.push_back({{"view", ds.names[static_cast<size_t>(k)]},
                     {"png", stem + ".png"},
                     {"exr", stem + ".exr"},
                     {"psnr_8bit_vs_exact_db", std::isfinite(p) ? nlohmann::ordered_json(p) : nlohmann::ordered_json("inf")},
                     {"ssim_8bit_vs_exact", ssim(ds.images[static_cast<size_t>(k)], exact)}});
  }
  return views;
}


// Runs one `spikenerf` subcommand as a child process; its output goes to OUT/logs/NAME.log.
double run_stage(const DemoSpec& spec, const std::string& name, std::vector<std::string> args) {
  const auto t0 = std::chrono::steady_clock::now();
  make_dirs(spec.out + "/logs");
  const std::string log = spec.out + "/logs/" + name + ".log";
  std::remove(log.c_str());
  args.insert(args.begin(), "/proc/self/exe");
  if (args[1] == "render") args.push_back("--quiet");  // the log keeps no progress bar
  fmt::print(stderr, "demo: {} ...\n", name);
  const int rc = reports::run_process(args, log);
  if (rc != 0) fail("demo: stage '{}' failed with status {} (log: {})", name, rc, log);
  return seconds_since(t0);
}

nlohmann::json read_json(const std::string& path) {
  try {
    return nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not valid JSON: {}", path, e.what());
  }
}

double num(const nlohmann::json& j, const char* ptr) {
  const auto p = nlohmann::json::json_pointer(ptr);
  return j.contains(p) && j.at(p).is_number() ? j.at(p).get<double>() : std::nan("");
}

std::string fmt_num(double v, const char* f) {
  return std::isfinite(v) ? fmt::format(fmt::runtime(f), v) : std::string("n/a");
}

// The parallel-steps variant of --arch (`<arch>_ptb` in arch/configs, docs/architecture.md
// "Parallel steps"), or "" when there is none.
std::string ptb_arch_of(const DemoSpec& spec) {
  const std::string name = spec.arch + "_ptb";
  return std::ifstream(std::string(SPIKENERF_SOURCE_DIR) + "/arch/configs/" + name + ".yaml") ? name : "";
}

// The golden render of the crop with the dataflow model's grid (report OUT/NAME.json).
std::vector<std::string> dataflow_args(const DemoSpec& spec, const std::string& prog, const std::string& model,
                                       const std::string& name) {
  return {"render", "--backend", "golden", "--program", prog, "--ann", model, "--arch", spec.arch, "--data",
          spec.out + "/scene", "--split", "test", "--views", "0", "--crop", spec.crop, "--packet-rays", "8",
          "--dataflow-windows", spec.df_windows, "--dataflow-batches", spec.df_batches, "--no-images", "--report",
          spec.out + "/" + name + ".json"};
}

// The pipeline after the scene: convert, compile, render on each backend.
nlohmann::ordered_json stage_pipeline(const DemoSpec& spec) {
  const std::string src = SPIKENERF_SOURCE_DIR;
  const std::string model = spec.model.empty() ? src + "/workloads/models/spheres.safetensors" : spec.model;
  if (!std::ifstream(model)) fail("demo: {}: shipped model not found (pass --model)", model);
  const std::string data = spec.out + "/scene";
  const std::string snn = spec.out + "/spheres.snn.safetensors";
  const std::string prog = spec.out + "/spheres.snp";
  const std::string th = std::to_string(spec.threads);
  nlohmann::ordered_json st;
  st["model"] = model;
  st["convert_s"] = run_stage(spec, "convert",
                              {"convert", "--model", model, "--data", data, "--out", snn, "--T", std::to_string(spec.T),
                               "--t-temp", std::to_string(spec.t_temp), "--calib-rays", std::to_string(spec.calib_rays)});
  st["compile_s"] = run_stage(spec, "compile", {"compile", "--snn", snn, "--arch", spec.arch, "--out", prog, "--asm",
                                                spec.out + "/spheres.s"});
  st["ann_s"] = run_stage(spec, "render_ann", {"render", "--backend", "ann", "--model", model, "--data", data, "--split",
                                               "test", "--views", spec.render_views, "--out", spec.out + "/ann",
                                               "--report", spec.out + "/ann.json", "--threads", th});
  st["golden_s"] = run_stage(spec, "render_golden",
                             {"render", "--backend", "golden", "--program", prog, "--ann", model, "--arch", spec.arch,
                              "--data", data, "--split", "test", "--views", spec.render_views, "--out",
                              spec.out + "/golden", "--report", spec.out + "/golden.json", "--threads", th});
  for (const char* be : {"systemc", "rtl"}) {
    st[std::string(be) + "_s"] =
        run_stage(spec, std::string("render_") + be,
                  {"render", "--backend", be, "--program", prog, "--ann", model, "--arch", spec.arch, "--data", data,
                   "--split", "test", "--views", "0", "--crop", spec.crop, "--compare-golden",
                   // 8 rays x 64 samples fit one hardware packet (rtl MaxP = 1024), so rtl and
                   // systemc run the same packets and their cycle counts are comparable.
                   "--packet-rays", "8", "--out",
                   spec.out + "/" + be, "--report", spec.out + "/" + be + ".json"});
  }
  // Issue 14: the dataflow model (event and time_batched over a small W × B grid) on the
  // systemc crop's samples, from golden's spike trace; a model, labelled as such in the table.
  const double cpu0 = child_cpu_s();
  st["dataflow_s"] = run_stage(spec, "render_golden_dataflow", dataflow_args(spec, prog, model, "dataflow"));
  st["dataflow_cpu_s"] = child_cpu_s() - cpu0;
  const std::string qm = qcfs_model_of(spec);
  if (!qm.empty()) {
    // The QCFS model: converted without flags (its levels imply λ and the V_th/2 shift), T = L
    // unless --qcfs-T, deterministic coding, no ETS; golden on the render views, systemc on the
    // crop for the arch energy model.
    if (!std::ifstream(qm)) fail("demo: {}: QCFS model not found (pass --qcfs-model FILE or none)", qm);
    const std::string qsnn = spec.out + "/qcfs.snn.safetensors", qprog = spec.out + "/qcfs.snp";
    const int levels = nerf::load_model(qm).coarse.cfg.levels;
    if (levels <= 0) fail("demo: --qcfs-model {}: not a QCFS model (no levels in its metadata)", qm);
    const int qT = spec.qcfs_T > 0 ? spec.qcfs_T : levels;
    st["qcfs_model"] = qm;
    st["qcfs_levels"] = levels;
    st["qcfs_convert_s"] = run_stage(spec, "convert_qcfs",
                                     {"convert", "--model", qm, "--data", data, "--out", qsnn, "--coding", "deterministic",
                                      "--T", std::to_string(qT), "--calib-rays", std::to_string(spec.calib_rays)});
    st["qcfs_compile_s"] = run_stage(spec, "compile_qcfs", {"compile", "--snn", qsnn, "--arch", spec.arch, "--out", qprog});
    st["qcfs_ann_s"] = run_stage(spec, "render_ann_qcfs", {"render", "--backend", "ann", "--model", qm, "--data", data,
                                                           "--split", "test", "--views", spec.render_views, "--no-images",
                                                           "--report", spec.out + "/qcfs_ann.json", "--threads", th});
    st["qcfs_golden_s"] = run_stage(spec, "render_golden_qcfs",
                                    {"render", "--backend", "golden", "--program", qprog, "--ann", qm, "--arch", spec.arch,
                                     "--data", data, "--split", "test", "--views", spec.render_views, "--no-images",
                                     "--report", spec.out + "/qcfs_golden.json", "--threads", th});
    st["qcfs_systemc_s"] = run_stage(spec, "render_systemc_qcfs",
                                     {"render", "--backend", "systemc", "--program", qprog, "--ann", qm, "--arch",
                                      spec.arch, "--data", data, "--split", "test", "--views", "0", "--crop", spec.crop,
                                      "--packet-rays", "8", "--no-images", "--report", spec.out + "/qcfs_systemc.json"});
    const double qcpu0 = child_cpu_s();
    st["qcfs_dataflow_s"] = run_stage(spec, "render_golden_dataflow_qcfs", dataflow_args(spec, qprog, qm, "qcfs_dataflow"));
    st["qcfs_dataflow_cpu_s"] = child_cpu_s() - qcpu0;
    // Issue 14, parallel steps: the same SNN compiled for `<arch>_ptb` (time_batched W 16, B 4,
    // P 16 adders and Pu 4 update units per lane) through systemc on the crop, checked against
    // golden; measured, against that config's iso-area ANN partner.
    const std::string ptb = ptb_arch_of(spec);
    if (!ptb.empty()) {
      const std::string pprog = spec.out + "/qcfs_ptb.snp";
      const double pcpu0 = child_cpu_s();
      st["qcfs_ptb_arch"] = ptb;
      st["qcfs_ptb_compile_s"] = run_stage(spec, "compile_qcfs_ptb", {"compile", "--snn", qsnn, "--arch", ptb, "--out", pprog});
      st["qcfs_ptb_systemc_s"] = run_stage(spec, "render_systemc_qcfs_ptb",
                                           {"render", "--backend", "systemc", "--program", pprog, "--ann", qm, "--arch", ptb,
                                            "--data", data, "--split", "test", "--views", "0", "--crop", spec.crop,
                                            "--packet-rays", "8", "--compare-golden", "--no-images", "--report",
                                            spec.out + "/qcfs_systemc_ptb.json"});
      st["qcfs_ptb_cpu_s"] = child_cpu_s() - pcpu0;
    }
  }
  return st;
}

// OUT/report.json and OUT/summary.md, and the summary table on stdout; true when systemc and
// rtl are bit-identical to golden.
bool stage_report(const DemoSpec& spec, nlohmann::ordered_json& report) {
  const auto ann = read_json(spec.out + "/ann.json");
  const auto gold = read_json(spec.out + "/golden.json");
  const auto sc = read_json(spec.out + "/systemc.json");
  const auto rtl = read_json(spec.out + "/rtl.json");
  const std::string ptb = qcfs_model_of(spec).empty() ? "" : ptb_arch_of(spec);
  const nlohmann::json qptb = ptb.empty() ? nlohmann::json() : read_json(spec.out + "/qcfs_systemc_ptb.json");
  const bool exact = sc.value("bit_exact_vs_golden", false) && rtl.value("bit_exact_vs_golden", false) &&
                     (ptb.empty() || qptb.value("bit_exact_vs_golden", false));
  // golden has no cycles, so the arch energy model is read from the systemc crop.
  const double arch_ratio = num(sc, "/energy_ratio_arch");
  nlohmann::ordered_json sum;
  sum["psnr_ann_db"] = num(ann, "/psnr_db");
  sum["psnr_snn_golden_db"] = num(gold, "/psnr_db");
  sum["psnr_snn_vs_ann_db"] = num(gold, "/psnr_vs_ann_db");
  sum["energy_j_ann_paper"] = num(gold, "/energy_j/ann_paper");
  sum["energy_j_snn_paper"] = num(gold, "/energy_j/snn_paper");
  sum["energy_ratio_paper"] = num(gold, "/energy_ratio_paper");
  sum["energy_j_snn_arch_crop"] = num(sc, "/energy_j/snn_arch/total");
  sum["energy_j_ann_arch_crop"] = num(sc, "/energy_j/ann_arch/total");
  sum["energy_ratio_arch"] = arch_ratio;
  // The dataflow model on the same crop: its event estimate and its best point.
  const auto df = read_json(spec.out + "/dataflow.json");
  sum["dataflow_event_ratio_arch_model"] = num(df, "/dataflow_model/event/ratio_ann_over_snn");
  sum["dataflow_best_ratio_arch_model"] = num(df, "/dataflow_model/best/ratio_ann_over_snn");
  sum["dataflow_best_window"] = num(df, "/dataflow_model/best/window");
  sum["dataflow_best_batch"] = num(df, "/dataflow_model/best/batch");
  sum["cycles_crop_systemc"] = num(sc, "/cycles");
  sum["cycles_crop_rtl"] = num(rtl, "/cycles");
  sum["fps_systemc"] = num(sc, "/fps");
  sum["latency_s_per_ray_systemc"] = num(sc, "/latency_s/per_ray");
  sum["bit_exact_systemc_vs_golden"] = sc.value("bit_exact_vs_golden", false);
  sum["bit_exact_rtl_vs_golden"] = rtl.value("bit_exact_vs_golden", false);
  sum["cycles_equal_rtl_systemc"] = num(sc, "/cycles") == num(rtl, "/cycles");
  sum["bit_exact"] = exact;
  const bool qcfs = !qcfs_model_of(spec).empty();
  nlohmann::json qgold, qsc;
  if (qcfs) {
    qgold = read_json(spec.out + "/qcfs_golden.json");
    qsc = read_json(spec.out + "/qcfs_systemc.json");
    sum["qcfs_T"] = num(qgold, "/T");
    sum["qcfs_psnr_ann_db"] = num(read_json(spec.out + "/qcfs_ann.json"), "/psnr_db");
    sum["qcfs_psnr_snn_golden_db"] = num(qgold, "/psnr_db");
    sum["qcfs_energy_ratio_paper"] = num(qgold, "/energy_ratio_paper");
    sum["qcfs_energy_ratio_arch"] = num(qsc, "/energy_ratio_arch");
    const auto qdf = read_json(spec.out + "/qcfs_dataflow.json");
    sum["qcfs_dataflow_event_ratio_arch_model"] = num(qdf, "/dataflow_model/event/ratio_ann_over_snn");
    sum["qcfs_dataflow_best_ratio_arch_model"] = num(qdf, "/dataflow_model/best/ratio_ann_over_snn");
    sum["qcfs_dataflow_best_window"] = num(qdf, "/dataflow_model/best/window");
    sum["qcfs_dataflow_best_batch"] = num(qdf, "/dataflow_model/best/batch");
  }
  if (!ptb.empty()) {
    sum["qcfs_ptb_arch"] = ptb;
    sum["qcfs_ptb_ann_arch"] = qptb.at("energy_j").at("ann_arch").value("arch", "");
    sum["qcfs_ptb_energy_ratio_arch"] = num(qptb, "/energy_ratio_arch");
    sum["qcfs_ptb_cycles_crop_systemc"] = num(qptb, "/cycles");
    sum["qcfs_ptb_fps_systemc"] = num(qptb, "/fps");
    sum["qcfs_ptb_bit_exact_vs_golden"] = qptb.value("bit_exact_vs_golden", false);
  }
  report["summary"] = sum;
  report["reports"] = {{"ann", spec.out + "/ann.json"}, {"golden", spec.out + "/golden.json"},
                       {"systemc", spec.out + "/systemc.json"}, {"rtl", spec.out + "/rtl.json"},
                       {"dataflow", spec.out + "/dataflow.json"}};
  if (qcfs) {
    report["reports"]["qcfs_ann"] = spec.out + "/qcfs_ann.json";
    report["reports"]["qcfs_golden"] = spec.out + "/qcfs_golden.json";
    report["reports"]["qcfs_systemc"] = spec.out + "/qcfs_systemc.json";
    report["reports"]["qcfs_dataflow"] = spec.out + "/qcfs_dataflow.json";
  }
  if (!ptb.empty()) report["reports"]["qcfs_systemc_ptb"] = spec.out + "/qcfs_systemc_ptb.json";
  write_file_atomic(spec.out + "/report.json", report.dump(2) + "\n");

  const auto& s = report["scene"];
  std::string rows;
  auto row = [&](const std::string& k, const std::string& v) { rows += fmt::format("| {} | {} |\n", k, v); };
  row("scene", fmt::format("`{}` {}x{}, test views {}", s["name"].get<std::string>(), s["res"].get<int>(),
                           s["res"].get<int>(), spec.render_views));
  row("PSNR ANN (dB)", fmt_num(sum["psnr_ann_db"], "{:.2f}"));
  row(fmt::format("PSNR SNN golden, T={} T_temp={} (dB)", spec.T, spec.t_temp), fmt_num(sum["psnr_snn_golden_db"], "{:.2f}"));
  row("PSNR SNN vs ANN render (dB)", fmt_num(sum["psnr_snn_vs_ann_db"], "{:.2f}"));
  row("energy ANN / SNN, paper model", fmt::format("{} J / {} J = {}x", fmt_num(sum["energy_j_ann_paper"], "{:.3e}"),
                                                   fmt_num(sum["energy_j_snn_paper"], "{:.3e}"),
                                                   fmt_num(sum["energy_ratio_paper"], "{:.2f}")));
  row("energy ANN / SNN, arch model (systemc crop)",
      fmt::format("{} J / {} J = {}x", fmt_num(sum["energy_j_ann_arch_crop"], "{:.3e}"),
                  fmt_num(sum["energy_j_snn_arch_crop"], "{:.3e}"), fmt_num(arch_ratio, "{:.4f}")));
  auto df_row = [&](const std::string& what, const std::string& pre) {
    row(fmt::format("{}energy ANN / SNN, arch model, best dataflow (dataflow model, W {} x B {}, golden crop)", what,
                    spec.df_windows, spec.df_batches),
        fmt::format("time_batched W={} B={}: {}x (event in the same model {}x)", fmt_num(sum[pre + "dataflow_best_window"], "{:.0f}"),
                    fmt_num(sum[pre + "dataflow_best_batch"], "{:.0f}"), fmt_num(sum[pre + "dataflow_best_ratio_arch_model"], "{:.4f}"),
                    fmt_num(sum[pre + "dataflow_event_ratio_arch_model"], "{:.4f}")));
  };
  df_row("", "");
  row(fmt::format("cycles, crop {} of view 0 (systemc / rtl)", spec.crop),
      fmt::format("{} / {}", fmt_num(sum["cycles_crop_systemc"], "{:.0f}"), fmt_num(sum["cycles_crop_rtl"], "{:.0f}")));
  if (qcfs) {
    // Issue 13: the QCFS model beside the float model (its own ANN, its SNN at T = L).
    row(fmt::format("QCFS `{}`: PSNR ANN / SNN golden, T={} (dB)", fs_stem(qcfs_model_of(spec)),
                    fmt_num(sum["qcfs_T"], "{:.0f}")),
        fmt::format("{} / {}", fmt_num(sum["qcfs_psnr_ann_db"], "{:.2f}"), fmt_num(sum["qcfs_psnr_snn_golden_db"], "{:.2f}")));
    row("QCFS energy ANN / SNN, paper model / arch model (systemc crop)",
        fmt::format("{}x / {}x", fmt_num(sum["qcfs_energy_ratio_paper"], "{:.2f}"),
                    fmt_num(sum["qcfs_energy_ratio_arch"], "{:.4f}")));
    df_row("QCFS ", "qcfs_");
  }
  if (!ptb.empty())
    row(fmt::format("QCFS energy ANN / SNN, arch model, parallel steps (`{}`, systemc crop, vs `{}`)", ptb,
                    sum["qcfs_ptb_ann_arch"].get<std::string>()),
        fmt::format("{}x, {} cycles, {} fps, bit-exact {}", fmt_num(sum["qcfs_ptb_energy_ratio_arch"], "{:.4f}"),
                    fmt_num(sum["qcfs_ptb_cycles_crop_systemc"], "{:.0f}"), fmt_num(sum["qcfs_ptb_fps_systemc"], "{:.4g}"),
                    sum["qcfs_ptb_bit_exact_vs_golden"].get<bool>() ? "yes" : "NO"));
  row("latency per ray (systemc)", fmt_num(sum["latency_s_per_ray_systemc"], "{:.3e}") + " s");
  row(fmt::format("fps at the `{}` clock (systemc)", spec.arch), fmt_num(sum["fps_systemc"], "{:.4g}"));
  row("bit-exact systemc / rtl vs golden", fmt::format("{} / {}", sum["bit_exact_systemc_vs_golden"].get<bool>() ? "yes" : "NO",
                                                       sum["bit_exact_rtl_vs_golden"].get<bool>() ? "yes" : "NO"));
  const std::string table = "| quantity | value |\n|---|---|\n" + rows;
  std::string md = "# spikenerf demo\n\n" + table;
  md += fmt::format("\nRenders: `ann/`, `golden/`, `systemc/`, `rtl/`; per-backend reports `*.json` (keys in "
                    "docs/reports.md); stage logs in `logs/`. Total wall time {:.0f} s.\n",
                    report["seconds"].get<double>());
  write_file_atomic(spec.out + "/summary.md", md);
  fmt::print("\n{}\n", table);
  fmt::print("verdict: {}\nreport: {}/report.json, {}/summary.md\n",
             exact ? "systemc and rtl are bit-identical to golden" : "MISMATCH against golden", spec.out, spec.out);
  return exact;
}

Registrar reg("demo", "the main job: default scene -> shipped model -> SNN -> program -> golden, systemc, rtl -> report",
              [](CLI::App& sub) {
  auto spec = std::make_shared<DemoSpec>();
  sub.add_option("--out", spec->out, "output folder")->capture_default_str();
  sub.add_option("--res", spec->res, "image width and height (the shipped model is trained at 100)")->capture_default_str()->check(CLI::Range(8, 4096));
  sub.add_option("--seed", spec->seed, "camera pose seed")->capture_default_str();
  sub.add_option("--views", spec->views, "ground-truth test views to write")->capture_default_str()->check(CLI::Range(0, 200));
  sub.add_option("--dataset-views", spec->dataset_views, "views per split of the scene dataset (0: 100 train, 100 val, 200 test)")
      ->capture_default_str()->check(CLI::Range(0, 1000));
  sub.add_option("--calib-rays", spec->calib_rays, "training rays for the calibration of λ")->capture_default_str()->check(CLI::Range(1, 1 << 20));
  sub.add_option("--model", spec->model, "the ANN model (default: the shipped spheres model)");
  sub.add_option("--arch", spec->arch, "architecture config")->capture_default_str();
  sub.add_option("--render-views", spec->render_views, "test views rendered through golden")->capture_default_str();
  sub.add_option("--crop", spec->crop, "X,Y,W,H window of view 0 run through systemc and rtl")->capture_default_str();
  sub.add_option("--T", spec->T, "SNN time steps")->capture_default_str()->check(CLI::Range(1, 8191));
  sub.add_option("--t-temp", spec->t_temp, "ETS phase-1 steps")->capture_default_str()->check(CLI::Range(1, 8191));
  sub.add_option("--threads", spec->threads, "render threads")->capture_default_str()->check(CLI::Range(1, 256));
  sub.add_option("--qcfs-model", spec->qcfs_model,
                 "QCFS model run beside the float one (default: workloads/models/spheres_qcfs32_signed.safetensors; none: skip)");
  sub.add_option("--qcfs-T", spec->qcfs_T, "its SNN time steps (default: its levels L)")->check(CLI::Range(1, 8191));
  sub.add_option("--dataflow-windows", spec->df_windows, "time windows W of the dataflow model run on the crop (comma list)")
      ->capture_default_str();
  sub.add_option("--dataflow-batches", spec->df_batches, "sample batches B of the dataflow model (comma list)")
      ->capture_default_str();
  return [=]() -> int {
    const auto t0 = std::chrono::steady_clock::now();
    if (spec->t_temp > spec->T) fail("demo: --t-temp {} exceeds --T {}", spec->t_temp, spec->T);
    make_dirs(spec->out);
    const auto scene = scenes::make_scene(scenes::default_scene());
    nlohmann::ordered_json report;
    report["command"] = "demo";
    report["version"] = SPIKENERF_VERSION;
    report["scene"] = stage_scene(*spec, *scene);
    report["views"] = stage_views(*spec, *scene);
    report["pipeline"] = stage_pipeline(*spec);
    report["T"] = spec->T;
    report["t_temp"] = spec->t_temp;
    report["arch"] = spec->arch;
    report["seconds"] = seconds_since(t0);
    report["cpu_s_stages"] = child_cpu_s();  // CPU of every stage run as a child process
    // A mismatch against golden is a failed demo: the exit status says so, not only the table.
    return stage_report(*spec, report) ? 0 : 1;
  };
});

}  // namespace
}  // namespace spikenerf::cli
