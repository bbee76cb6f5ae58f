// `spikenerf scene`: write a procedural scene as a nerf_synthetic dataset with exact ground truth.
#include "cli/registry.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/error.hpp"
#include "workloads/scenes/scene.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <cstdio>
#include <memory>

namespace spikenerf::cli {
namespace {

// One progress bar on stderr, redrawn in place.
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

// Loads every split present, so each loader rejection is reachable from the command line.
int check_dataset(const std::string& dir, int downscale) {
  int found = 0;
  for (const char* split : {"train", "val", "test"}) {
    if (!std::filesystem::exists(fmt::format("{}/transforms_{}.json", dir, split))) continue;
    const auto ds = dataset::load_dataset(dir, split, downscale);
    fmt::print("{} {}: {} views of {}x{}, focal {:.4f}, camera_angle_x {:.6f}\n", dir, split, ds.size(), ds.width(),
               ds.height(), ds.cams.front().focal, ds.camera_angle_x);
    ++found;
  }
  if (found == 0) fail("{}: no transforms_{{train,val,test}}.json (not a nerf_synthetic dataset)", dir);
  return 0;
}

Registrar reg("scene", "write a procedural scene as a nerf_synthetic dataset (exact ground truth)", [](CLI::App& sub) {
  auto name = std::make_shared<std::string>(scenes::default_scene());
  auto out = std::make_shared<std::string>();
  auto spec = std::make_shared<dataset::DatasetSpec>();
  std::string names;
  for (const auto& n : scenes::scene_names()) names += (names.empty() ? "" : ", ") + n;
  sub.add_option("--name", *name, "scene: " + names)->capture_default_str();
  auto check = std::make_shared<std::string>();
  auto downscale = std::make_shared<int>(1);
  auto* o = sub.add_option("--out", *out, "output folder (replaced if it already holds a dataset)");
  auto* c = sub.add_option("--check", *check, "instead of writing, load and validate the dataset in this folder");
  o->excludes(c);
  sub.add_option("--downscale", *downscale, "with --check: load at 1/K resolution (area filter)")->capture_default_str();
  sub.add_option("--res", spec->res, "image width and height in pixels")->capture_default_str()->check(CLI::Range(1, 8192));
  sub.add_option("--seed", spec->seed, "camera pose seed")->capture_default_str();
  sub.add_option("--train", spec->n_train, "train views")->capture_default_str()->check(CLI::Range(0, 100000));
  sub.add_option("--val", spec->n_val, "val views")->capture_default_str()->check(CLI::Range(0, 100000));
  sub.add_option("--test", spec->n_test, "test views")->capture_default_str()->check(CLI::Range(0, 100000));
  return [=]() -> int {
    if (!check->empty()) return check_dataset(*check, *downscale);
    if (out->empty()) fail("scene: --out DIR (or --check DIR) is required");
    const auto scene = scenes::make_scene(*name);
    const auto t0 = std::chrono::steady_clock::now();
    dataset::write_dataset(*scene, *out, *spec, [](int d, int n) { progress_bar("scene", d, n); });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("scene {}: {} train, {} val, {} test views of {}x{} in {} ({:.2f} s)\n", *name, spec->n_train,
               spec->n_val, spec->n_test, spec->res, spec->res, *out, s);
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
