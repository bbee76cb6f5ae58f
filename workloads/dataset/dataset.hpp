#pragma once
// Cameras, rays and the nerf_synthetic dataset layout.
//
// Rays follow nerf-pytorch's get_rays exactly: pixel (i, j) (integer column i, row j, no
// half-pixel offset) has camera-space direction [(i - W/2)/f, -(j - H/2)/f, -1], rotated by
// c2w[:3,:3]; the origin is c2w[:3,3]. The direction is not normalised, so t in [near, far]
// is depth along the camera axis. focal = 0.5 W / tan(0.5 camera_angle_x).
//
// Layout (read and written): DIR/transforms_{train,val,test}.json with `camera_angle_x` and
// `frames[].{file_path, rotation, transform_matrix}`; `file_path` is like `./train/r_0`
// (no extension, `.png` is appended); images are 8-bit RGBA PNG with straight alpha
// (alpha = accumulated opacity).
#include "workloads/io/image.hpp"
#include "workloads/scenes/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace spikenerf::dataset {

struct Camera {
  int width = 0, height = 0;
  double focal = 0;
  Eigen::Matrix4d c2w = Eigen::Matrix4d::Identity();
};

double focal_from_angle(int width, double camera_angle_x);

// The ray through pixel (i, j); fractional i, j are allowed (sub-pixel rays).
void get_ray(const Camera& cam, double i, double j, double o[3], double d[3]);
void get_ray(const Camera& cam, double i, double j, float o[3], float d[3]);

// Every ray of a view, pixel order p = j * width + i, flat xyz.
struct Rays {
  std::vector<float> o, d;
  size_t size() const { return o.size() / 3; }
};
Rays get_rays(const Camera& cam);

struct Dataset {
  std::string dir, split;
  double camera_angle_x = 0;
  double near = 2, far = 6;  // nerf_synthetic bounds
  std::vector<Camera> cams;
  std::vector<Image> images;  // RGB composited over white, at the loaded (downscaled) size
  std::vector<std::string> names;  // frame file_path as written, e.g. "./train/r_0"
  int width() const { return cams.empty() ? 0 : cams.front().width; }
  int height() const { return cams.empty() ? 0 : cams.front().height; }
  size_t size() const { return cams.size(); }
};

// Reads DIR/transforms_SPLIT.json and its images; downscale k >= 1 must divide the image size
// (area filter, applied after compositing over white; focal / k). Every problem is one
// spikenerf::Error naming the file and field: missing or garbled JSON, a missing field, a
// transform_matrix that is not 4x4 finite numbers with last row [0 0 0 1] and an orthonormal
// rotation, a missing or unreadable image, images of mixed sizes, a bad downscale.
Dataset load_dataset(const std::string& dir, const std::string& split, int downscale = 1);

// nerf_synthetic-like poses: camera at `radius` from the origin, looking at it, z up.
Eigen::Matrix4d look_at_origin(const Eigen::Vector3d& eye);
// "train"/"val": seeded random views on the upper hemisphere (elevation 5..80 degrees);
// "test": an orbit at 30 degrees elevation, evenly spaced in azimuth. Deterministic on every
// machine (counter-based hash, no std:: distributions).
std::vector<Eigen::Matrix4d> make_poses(const std::string& split, int n, uint64_t seed, double radius = 4);

// The exact ground-truth view: RGBA, straight alpha (rgb = C / acc, 0 where acc = 0), one
// ray per pixel exactly as get_ray, so it is what a perfect NeRF renders.
Image render_ground_truth(const scenes::Scene& scene, const Camera& cam, double near = 2, double far = 6);

struct DatasetSpec {
  int res = 100;
  int n_train = 100, n_val = 100, n_test = 200;
  uint64_t seed = 0;
  double camera_angle_x = 0.6911112070083618;  // nerf_synthetic's value
  double radius = 4;
  int threads = 0;  // 0: hardware concurrency
};
// Progress callback: (views done, views total); called from one thread at a time.
using Progress = std::function<void(int, int)>;

// Writes the whole dataset into a temporary folder next to `dir` and renames it into place, so
// `dir` is either the complete dataset or untouched. An existing `dir` is replaced only if it
// is empty or holds a dataset (a transforms_train.json); otherwise this fails.
// The same scene, spec and seed give byte-identical files.
void write_dataset(const scenes::Scene& scene, const std::string& dir, const DatasetSpec& spec,
                   const Progress& progress = {});

}  // namespace spikenerf::dataset
