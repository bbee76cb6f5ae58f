// `spikenerf demo`: the README's main job. For now it generates the default scene, writes a
// few ground-truth views and a short report; later stages (train, convert, compile, render on
// every backend) slot in as further stage_* functions between them.
#include "cli/registry.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/image.hpp"
#include "workloads/scenes/scene.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

namespace spikenerf::cli {
namespace {

struct DemoSpec {
  std::string out = "reports/out/demo";
  int res = 100;
  uint64_t seed = 0;
  int views = 4;  // ground-truth views written to OUT/views
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void progress_bar(const char* what, int done, int total) {
  const int width = 30, fill = total > 0 ? done * width / total : width;
  fmt::print(stderr, "\r{} [{}{}] {}/{}", what, std::string(static_cast<size_t>(fill), '#'),
             std::string(static_cast<size_t>(width - fill), ' '), done, total);
  if (done == total) fmt::print(stderr, "\n");
  std::fflush(stderr);
}

// Stage 1: the default scene as a nerf_synthetic dataset in OUT/scene.
nlohmann::ordered_json stage_scene(const DemoSpec& spec, const scenes::Scene& scene) {
  dataset::DatasetSpec ds;
  ds.res = spec.res;
  ds.seed = spec.seed;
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

// Stage 3: OUT/report.json and OUT/summary.md.
void stage_report(const DemoSpec& spec, const nlohmann::ordered_json& report) {
  write_file_atomic(spec.out + "/report.json", report.dump(2) + "\n");
  std::string md = "# spikenerf demo\n\n";
  const auto& s = report["scene"];
  md += fmt::format("Scene `{}` at {}x{} (seed {}): {} train, {} val, {} test views in `{}`, generated in {:.2f} s.\n\n",
                    s["name"].get<std::string>(), s["res"].get<int>(), s["res"].get<int>(), s["seed"].get<uint64_t>(),
                    s["train"].get<int>(), s["val"].get<int>(), s["test"].get<int>(), s["dir"].get<std::string>(),
                    s["seconds"].get<double>());
  md += "| view | ground truth | PSNR 8-bit file vs exact (dB) | SSIM |\n|---|---|---|---|\n";
  for (const auto& v : report["views"]) {
    const auto& p = v["psnr_8bit_vs_exact_db"];
    md += fmt::format("| {} | `{}` | {} | {:.6f} |\n", v["view"].get<std::string>(), v["png"].get<std::string>(),
                      p.is_number() ? fmt::format("{:.2f}", p.get<double>()) : p.get<std::string>(),
                      v["ssim_8bit_vs_exact"].get<double>());
  }
  md += "\nLater stages (train, convert, compile, render on each backend) are not part of the demo yet.\n";
  write_file_atomic(spec.out + "/summary.md", md);
}

Registrar reg("demo", "generate the default scene, its ground-truth views and a short report", [](CLI::App& sub) {
  auto spec = std::make_shared<DemoSpec>();
  sub.add_option("--out", spec->out, "output folder")->capture_default_str();
  sub.add_option("--res", spec->res, "image width and height")->capture_default_str()->check(CLI::Range(8, 4096));
  sub.add_option("--seed", spec->seed, "camera pose seed")->capture_default_str();
  sub.add_option("--views", spec->views, "ground-truth test views to write")->capture_default_str()->check(CLI::Range(0, 200));
  return [=]() -> int {
    const auto t0 = std::chrono::steady_clock::now();
    make_dirs(spec->out);
    const auto scene = scenes::make_scene(scenes::default_scene());
    nlohmann::ordered_json report;
    report["command"] = "demo";
    report["version"] = SPIKENERF_VERSION;
    report["scene"] = stage_scene(*spec, *scene);
    report["views"] = stage_views(*spec, *scene);
    report["seconds"] = seconds_since(t0);
    stage_report(*spec, report);
    fmt::print("demo: scene '{}' {}x{} -> {}/scene ({:.2f} s)\n", scene->name(), spec->res, spec->res, spec->out,
               report["scene"]["seconds"].get<double>());
    for (const auto& v : report["views"])
      fmt::print("  {}: {}  (8-bit vs exact: PSNR {} dB)\n", v["view"].get<std::string>(), v["png"].get<std::string>(),
                 v["psnr_8bit_vs_exact_db"].dump());
    fmt::print("report: {}/report.json, {}/summary.md\n", spec->out, spec->out);
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
