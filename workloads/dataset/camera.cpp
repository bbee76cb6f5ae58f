// Cameras, rays and poses (nerf-pytorch / nerf_synthetic conventions).
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/error.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace spikenerf::dataset {
namespace {

// splitmix64: a counter-based source, so pose k of a split does not depend on how many
// numbers anything else drew, and std:: distributions (implementation-defined) are avoided.
uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double uniform01(uint64_t seed, uint64_t stream, uint64_t index, uint64_t k) {
  const uint64_t h = mix(mix(mix(mix(seed) ^ stream) ^ index) ^ k);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

constexpr double kPi = 3.14159265358979323846;

}  // namespace

double focal_from_angle(int width, double camera_angle_x) {
  if (!(camera_angle_x > 0 && camera_angle_x < kPi)) fail("camera_angle_x {} is not in (0, pi)", camera_angle_x);
  return 0.5 * width / std::tan(0.5 * camera_angle_x);
}

void get_ray(const Camera& cam, double i, double j, double o[3], double d[3]) {
  const double x = (i - 0.5 * cam.width) / cam.focal, y = -(j - 0.5 * cam.height) / cam.focal, z = -1;
  for (int r = 0; r < 3; ++r) {
    // Same summation order as nerf-pytorch: sum(dirs[..., None, :] * c2w[:3, :3], -1).
    d[r] = cam.c2w(r, 0) * x + cam.c2w(r, 1) * y + cam.c2w(r, 2) * z;
    o[r] = cam.c2w(r, 3);
  }
}

void get_ray(const Camera& cam, double i, double j, float o[3], float d[3]) {
  double od[3], dd[3];
  get_ray(cam, i, j, od, dd);
  for (int r = 0; r < 3; ++r) {
    o[r] = static_cast<float>(od[r]);
    d[r] = static_cast<float>(dd[r]);
  }
}

Rays get_rays(const Camera& cam) {
  Rays r;
  const size_t n = static_cast<size_t>(cam.width) * cam.height;
  r.o.resize(3 * n);
  r.d.resize(3 * n);
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      const size_t p = static_cast<size_t>(j) * cam.width + i;
      get_ray(cam, i, j, &r.o[3 * p], &r.d[3 * p]);
    }
  return r;
}

Eigen::Matrix4d look_at_origin(const Eigen::Vector3d& eye) {
  // OpenGL/Blender camera: looks down -z, y up; world z is up.
  const Eigen::Vector3d z = eye.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // straight above: any right vector
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = x;
  m.block<3, 1>(0, 1) = y;
  m.block<3, 1>(0, 2) = z;
  m.block<3, 1>(0, 3) = eye;
  return m;
}

std::vector<Eigen::Matrix4d> make_poses(const std::string& split, int n, uint64_t seed, double radius) {
  if (n < 0) fail("make_poses: negative view count {}", n);
  std::vector<Eigen::Matrix4d> poses;
  poses.reserve(static_cast<size_t>(n));
  const double deg = kPi / 180;
  if (split == "test") {
    for (int k = 0; k < n; ++k) {
      const double az = 2 * kPi * k / std::max(n, 1), el = 30 * deg;
      poses.push_back(look_at_origin(radius * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                              std::cos(el) * std::sin(az), std::sin(el))));
    }
    return poses;
  }
  uint64_t stream = 0;
  if (split == "train") stream = 1;
  else if (split == "val") stream = 2;
  else fail("make_poses: unknown split '{}' (expected train, val or test)", split);
  // Uniform on the spherical zone between 5 and 80 degrees elevation (uniform in sin(el)).
  const double z0 = std::sin(5 * deg), z1 = std::sin(80 * deg);
  for (int k = 0; k < n; ++k) {
    const double zz = z0 + (z1 - z0) * uniform01(seed, stream, static_cast<uint64_t>(k), 0);
    const double az = 2 * kPi * uniform01(seed, stream, static_cast<uint64_t>(k), 1);
    const double rxy = std::sqrt(1 - zz * zz);
    poses.push_back(look_at_origin(radius * Eigen::Vector3d(rxy * std::cos(az), rxy * std::sin(az), zz)));
  }
  return poses;
}

}  // namespace spikenerf::dataset
