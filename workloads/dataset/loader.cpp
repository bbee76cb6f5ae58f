// Reader of the nerf_synthetic layout. Every rejection is one spikenerf::Error that names the
// file and the field.
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

namespace spikenerf::dataset {
namespace {

// Python's json module writes NaN, Infinity and -Infinity, which are not JSON. Outside strings
// they become the strings "NaN"/"Infinity"/"-Infinity", so a pose holding one is reported by
// field ("frames[3].transform_matrix[0][1] is NaN") instead of as a bare parse error.
std::string quote_non_finite(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  bool in_str = false;
  for (size_t i = 0; i < s.size(); ++i) {
    const char ch = s[i];
    if (in_str) {
      out.push_back(ch);
      if (ch == '\\' && i + 1 < s.size()) out.push_back(s[++i]);
      else if (ch == '"') in_str = false;
      continue;
    }
    if (ch == '"') in_str = true;
    bool replaced = false;
    for (const char* tok : {"NaN", "Infinity", "-Infinity"}) {
      const std::string t(tok);
      if (s.compare(i, t.size(), t) == 0) {
        out += '"' + t + '"';
        i += t.size() - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out.push_back(ch);
  }
  return out;
}

double number(const nlohmann::json& v, const std::string& where) {
  if (v.is_string()) {
    const auto s = v.get<std::string>();
    if (s == "NaN" || s == "Infinity" || s == "-Infinity") fail("{} is {} (expected a finite number)", where, s);
  }
  if (!v.is_number()) fail("{} is {} (expected a number)", where, v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail("{} is not finite", where);
  return x;
}

Eigen::Matrix4d parse_matrix(const nlohmann::json& m, const std::string& where) {
  if (!m.is_array() || m.size() != 4)
    fail("{}: expected a 4x4 array of numbers, got {}", where,
         m.is_array() ? fmt::format("{} rows", m.size()) : std::string(m.type_name()));
  Eigen::Matrix4d c2w;
  for (int r = 0; r < 4; ++r) {
    const auto& row = m[static_cast<size_t>(r)];
    if (!row.is_array() || row.size() != 4)
      fail("{}[{}]: expected a row of 4 numbers, got {}", where, r,
           row.is_array() ? fmt::format("{} entries", row.size()) : std::string(row.type_name()));
    for (int c = 0; c < 4; ++c) c2w(r, c) = number(row[static_cast<size_t>(c)], fmt::format("{}[{}][{}]", where, r, c));
  }
  if (std::abs(c2w(3, 0)) > 1e-6 || std::abs(c2w(3, 1)) > 1e-6 || std::abs(c2w(3, 2)) > 1e-6 ||
      std::abs(c2w(3, 3) - 1) > 1e-6)
    fail("{}: last row is [{} {} {} {}], expected [0 0 0 1]", where, c2w(3, 0), c2w(3, 1), c2w(3, 2), c2w(3, 3));
  const Eigen::Matrix3d R = c2w.block<3, 3>(0, 0);
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-3) fail("{}: rotation part is not orthonormal (|R^T R - I| = {:.3g})", where, err);
  return c2w;
}

// "./train/r_0" -> DIR/train/r_0.png; a path that already has an extension is kept.
std::string image_path(const std::string& dir, const std::string& file_path) {
  std::string rel = file_path;
  if (rel.rfind("./", 0) == 0) rel = rel.substr(2);
  const auto slash = rel.find_last_of('/');
  const auto dot = rel.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return dir + "/" + rel + (has_ext ? "" : ".png");
}

}  // namespace

Dataset load_dataset(const std::string& dir, const std::string& split, int downscale) {
  if (split != "train" && split != "val" && split != "test")
    fail("{}: unknown split '{}' (expected train, val or test)", dir, split);
  if (downscale < 1) fail("{}: downscale {} must be an integer >= 1", dir, downscale);
  const std::string json_path = fmt::format("{}/transforms_{}.json", dir, split);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(quote_non_finite(read_file(json_path)));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: not valid JSON: {}", json_path, e.what());
  }
  if (!j.is_object()) fail("{}: expected a JSON object at the top level", json_path);
  Dataset ds;
  ds.dir = dir;
  ds.split = split;
  if (!j.contains("camera_angle_x")) fail("{}: missing field camera_angle_x", json_path);
  ds.camera_angle_x = number(j["camera_angle_x"], json_path + ": camera_angle_x");
  if (!(ds.camera_angle_x > 0 && ds.camera_angle_x < 3.14159))
    fail("{}: camera_angle_x {} is not in (0, pi)", json_path, ds.camera_angle_x);
  if (!j.contains("frames") || !j["frames"].is_array()) fail("{}: missing field frames (expected an array)", json_path);
  const auto& frames = j["frames"];
  if (frames.empty()) fail("{}: frames is empty", json_path);

  const size_t n = frames.size();
  std::vector<std::string> paths(n);
  ds.cams.resize(n);
  ds.names.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const auto& f = frames[k];
    const std::string where = fmt::format("{}: frames[{}]", json_path, k);
    if (!f.is_object()) fail("{}: expected an object", where);
    if (!f.contains("file_path") || !f["file_path"].is_string()) fail("{}.file_path: missing (expected a string)", where);
    if (!f.contains("transform_matrix")) fail("{}.transform_matrix: missing", where);
    ds.names[k] = f["file_path"].get<std::string>();
    if (ds.names[k].empty()) fail("{}.file_path: empty", where);
    ds.cams[k].c2w = parse_matrix(f["transform_matrix"], where + ".transform_matrix");
    paths[k] = image_path(dir, ds.names[k]);
  }

  // Decoding is most of the time: threads over images, errors reported for the first frame.
  std::vector<Image> full(n);
  std::vector<std::string> errors(n);
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t k; (k = next.fetch_add(1)) < n;) {
      try {
        full[k] = read_image(paths[k]);
      } catch (const std::exception& e) {
        errors[k] = fmt::format("{} (frames[{}].file_path '{}' in {})", e.what(), k, ds.names[k], json_path);
      }
    }
  };
  const unsigned nt = std::max(1u, std::min(std::thread::hardware_concurrency(), 8u));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < nt; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (!e.empty()) throw Error(e);

  const int w = full[0].width, h = full[0].height;
  if (w % downscale != 0 || h % downscale != 0)
    fail("{}: downscale {} does not divide the image size {}x{} of {}", json_path, downscale, w, h, paths[0]);
  const double focal = focal_from_angle(w, ds.camera_angle_x) / downscale;
  ds.images.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const Image& im = full[k];
    if (im.width != w || im.height != h)
      fail("{}: image is {}x{}, expected {}x{} like {} (frames[{}] of {})", paths[k], im.width, im.height, w, h,
           paths[0], k, json_path);
    if (im.channels != 3 && im.channels != 4)
      fail("{}: image has {} channels, expected RGB or RGBA", paths[k], im.channels);
    ds.images[k] = downscale_area(composite_over(im, 1.f), downscale);
    full[k] = Image();
    ds.cams[k].width = w / downscale;
    ds.cams[k].height = h / downscale;
    ds.cams[k].focal = focal;
  }
  return ds;
}

}  // namespace spikenerf::dataset
