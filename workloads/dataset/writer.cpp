// Writer of the nerf_synthetic layout from a procedural scene's exact ground truth.
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

namespace spikenerf::dataset {
namespace fs = std::filesystem;

namespace {

// nerf_synthetic's files carry this constant; nothing reads it, but the layout has it.
constexpr double kRotation = 0.012566370614359171;

nlohmann::ordered_json matrix_json(const Eigen::Matrix4d& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int c = 0; c < 4; ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

// A folder we may replace: missing, empty, or already a dataset.
void check_replaceable(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) fail("{}: exists and is not a folder", dir);
  if (fs::is_empty(dir, ec) || fs::exists(fs::path(dir) / "transforms_train.json", ec)) return;
  fail("{}: exists and is not a dataset folder (no transforms_train.json); refusing to replace it", dir);
}

}  // namespace

Image render_ground_truth(const scenes::Scene& scene, const Camera& cam, double near, double far) {
  Image img(cam.width, cam.height, 4);
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      double o[3], d[3];
      get_ray(cam, i, j, o, d);
      const auto g = scene.trace(scenes::Vec3(o[0], o[1], o[2]), scenes::Vec3(d[0], d[1], d[2]), near, far);
      // Straight alpha, as nerf_synthetic stores it: the pixel's colour given that it is covered.
      const scenes::Vec3 c = g.acc > 0 ? scenes::Vec3(g.rgb / g.acc) : scenes::Vec3::Zero();
      for (int k = 0; k < 3; ++k) img.at(i, j, k) = static_cast<float>(std::min(1.0, std::max(0.0, c[k])));
      img.at(i, j, 3) = static_cast<float>(g.acc);
    }
  return img;
}

void write_dataset(const scenes::Scene& scene, const std::string& dir, const DatasetSpec& spec,
                   const Progress& progress) {
  if (spec.res < 1 || spec.res > 8192) fail("{}: resolution {} out of range [1, 8192]", dir, spec.res);
  if (spec.n_train < 0 || spec.n_val < 0 || spec.n_test < 0)
    fail("{}: view counts must be >= 0 (train {}, val {}, test {})", dir, spec.n_train, spec.n_val, spec.n_test);
  if (dir.empty()) fail("write_dataset: empty output folder");
  check_replaceable(dir);
  fs::path target = fs::absolute(fs::path(dir)).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();  // "out/" names the folder "out"
  const fs::path parent = target.parent_path();
  make_dirs(parent.string());
  const std::string tmp = fmt::format("{}.tmp.{}", target.string(), ::getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);

  struct View {
    std::string split;
    int index;
    Camera cam;
  };
  std::vector<View> views;
  const double focal = focal_from_angle(spec.res, spec.camera_angle_x);
  const std::pair<const char*, int> splits[] = {{"train", spec.n_train}, {"val", spec.n_val}, {"test", spec.n_test}};
  for (const auto& [split, n] : splits) {
    make_dirs(tmp + "/" + split);
    const auto poses = make_poses(split, n, spec.seed, spec.radius);
    for (int k = 0; k < n; ++k) views.push_back({split, k, Camera{spec.res, spec.res, focal, poses[static_cast<size_t>(k)]}});
  }

  try {
    std::atomic<size_t> next{0};
    std::atomic<int> done{0};
    std::mutex mu;
    std::string first_error;
    auto work = [&] {
      for (size_t k; (k = next.fetch_add(1)) < views.size();) {
        try {
          const auto& v = views[k];
          write_png(fmt::format("{}/{}/r_{}.png", tmp, v.split, v.index), render_ground_truth(scene, v.cam));
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (first_error.empty()) first_error = e.what();
          next = views.size();
        }
        const int d = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(mu);
          progress(d, static_cast<int>(views.size()));
        }
      }
    };
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const unsigned nt = spec.threads > 0 ? static_cast<unsigned>(spec.threads) : hw;
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < nt; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    if (!first_error.empty()) throw Error(first_error);

    for (const auto& [split, n] : splits) {
      nlohmann::ordered_json j;
      j["camera_angle_x"] = spec.camera_angle_x;
      j["frames"] = nlohmann::ordered_json::array();
      for (const auto& v : views) {
        if (v.split != split) continue;
        nlohmann::ordered_json f;
        f["file_path"] = fmt::format("./{}/r_{}", split, v.index);
        f["rotation"] = kRotation;
        f["transform_matrix"] = matrix_json(v.cam.c2w);
        j["frames"].push_back(f);
      }
      write_file_atomic(fmt::format("{}/transforms_{}.json", tmp, split), j.dump(4) + "\n");
    }
    // Swap into place: the old dataset (if any) moves aside first, so `dir` is never half.
    const std::string old = fmt::format("{}.old.{}", target.string(), ::getpid());
    const bool had = fs::exists(target, ec);
    if (had) {
      fs::rename(target, old, ec);
      if (ec) fail("{}: cannot move the old dataset aside: {}", dir, ec.message());
    }
    fs::rename(tmp, target, ec);
    if (ec) {
      if (had) fs::rename(old, target, ec);
      fail("{}: cannot rename the new dataset into place", dir);
    }
    if (had) fs::remove_all(old, ec);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace spikenerf::dataset
