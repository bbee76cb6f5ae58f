#pragma once
// Procedural scenes with an exact ground truth.
//
// A scene is a sum of primitives, each an analytic density sigma(x) and colour c(x, d):
//   sigma(x)   = sum_k sigma_k(x)
//   c(x, d)    = sum_k sigma_k(x) c_k(x, d) / sigma(x)      (0 where sigma(x) = 0)
// Opaque objects are solids of high but finite constant density (1e3..1e6), so a NeRF has a
// true, learnable field. The ground truth of a ray is the volume-rendering integral that
// Eqs. 2-3 of the paper discretise:
//   C = int_near^far T(t) sigma(r(t)) c(r(t), d) |d| dt,  T(t) = exp(-int_near^t sigma |d| ds)
// Solids are integrated in closed form (ray/primitive intersection, then the exact
// transmittance of a homogeneous segment); smooth media (fog) by the midpoint rule with one
// Richardson step, at a step that the tests show is converged (halving it changes no 8-bit
// pixel).
//
// Coordinates follow nerf_synthetic: z is up, objects inside roughly [-1.2, 1.2]^3, the
// background is white.
#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace spikenerf::scenes {

using Vec3 = Eigen::Vector3d;

// One ray's integral. `rgb` is premultiplied (not composited):
// the pixel over background b is rgb + (1 - acc) * b. `depth` is sum_i w_i t_i (as
// nerf-pytorch's depth_map, in units of t along the un-normalised d; 0 for a miss).
struct GroundTruth {
  Vec3 rgb = Vec3::Zero();
  double acc = 0;
  double depth = 0;
};

// One analytic term of a scene. Internal to workloads/scenes; exposed so tests and scene
// authors can build their own scenes.
class Primitive {
 public:
  virtual ~Primitive() = default;
  // Parameter interval [t0, t1] (along a unit-length direction) where sigma may be > 0.
  virtual bool interval(const Vec3& o, const Vec3& u, double& t0, double& t1) const = 0;
  virtual double density(const Vec3& x) const = 0;
  virtual Vec3 color(const Vec3& x, const Vec3& u) const = 0;
  // True when the density is the constant density() inside interval(): integrated in closed
  // form. False for smooth media, which are integrated by quadrature.
  virtual bool homogeneous() const = 0;
};

class Scene {
 public:
  Scene(std::string name, std::vector<std::unique_ptr<Primitive>> prims, double quad_step);

  const std::string& name() const { return name_; }
  // The field a NeRF should learn. `dir` need not be unit length.
  double density(const Vec3& x) const;
  Vec3 color(const Vec3& x, const Vec3& dir) const;
  // Ground truth for the ray o + t d, t in [near, far] (d as get_ray gives it, not normalised).
  GroundTruth trace(const Vec3& o, const Vec3& d, double near, double far) const;
  // Same with an explicit quadrature step (world units) for media; used by the convergence test.
  GroundTruth trace(const Vec3& o, const Vec3& d, double near, double far, double step) const;
  double quadrature_step() const { return quad_step_; }
  const std::vector<std::unique_ptr<Primitive>>& primitives() const { return prims_; }

 private:
  std::string name_;
  std::vector<std::unique_ptr<Primitive>> prims_;
  double quad_step_;
};

// spheres (default), thin, glossy, fog, dense, empty. Fails with the list for an unknown name.
std::unique_ptr<Scene> make_scene(const std::string& name);
std::vector<std::string> scene_names();
inline const char* default_scene() { return "spheres"; }

}  // namespace spikenerf::scenes
