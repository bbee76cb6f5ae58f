#pragma once
// The primitives scenes are built from: homogeneous solids (sphere, oriented box) and a smooth
// compact medium (blob). Internal to workloads/scenes; tests use them to build small scenes.
#include "workloads/scenes/scene.hpp"

#include <Eigen/Core>

namespace spikenerf::scenes {

// Colour of a surface point with outward normal n, seen along unit direction u:
//   base * (ambient + diffuse * max(0, n.L)) + specular * max(0, r.L)^shininess,  r = u - 2(u.n)n
// clamped to [0, 1]. specular > 0 makes it view-dependent (the glossy scene).
// `stripes` > 0 multiplies base by 0.75 + 0.25 sin(stripes * x_z) (texture along z).
struct Material {
  Vec3 base = Vec3(0.8, 0.8, 0.8);
  double ambient = 0.45, diffuse = 0.55;
  double specular = 0, shininess = 1;
  double stripes = 0;
  Vec3 light = Vec3(0.4, -0.3, 1.0).normalized();
  Vec3 shade(const Vec3& x, const Vec3& n, const Vec3& u) const;
};

class Sphere : public Primitive {
 public:
  Sphere(Vec3 centre, double radius, double sigma, Material m);
  bool interval(const Vec3& o, const Vec3& u, double& t0, double& t1) const override;
  double density(const Vec3& x) const override;
  Vec3 color(const Vec3& x, const Vec3& u) const override;
  bool homogeneous() const override { return true; }

 private:
  Vec3 c_;
  double r_, sigma_;
  Material m_;
};

// Box with half extents `half` in its own frame; `rot` maps box axes to world (columns).
class Box : public Primitive {
 public:
  Box(Vec3 centre, Vec3 half, Eigen::Matrix3d rot, double sigma, Material m);
  bool interval(const Vec3& o, const Vec3& u, double& t0, double& t1) const override;
  double density(const Vec3& x) const override;
  Vec3 color(const Vec3& x, const Vec3& u) const override;
  bool homogeneous() const override { return true; }

 private:
  Vec3 c_, h_;
  Eigen::Matrix3d rot_;
  double sigma_;
  Material m_;
};

// Smooth medium: sigma(x) = peak * (1 - |x-c|^2/R^2)^3 inside radius R (C2 at the rim, so
// quadrature converges fast), colour base + grad (x - c), which must stay in [0, 1] inside R.
class Blob : public Primitive {
 public:
  Blob(Vec3 centre, double radius, double peak, Vec3 base, Eigen::Matrix3d grad);
  bool interval(const Vec3& o, const Vec3& u, double& t0, double& t1) const override;
  double density(const Vec3& x) const override;
  Vec3 color(const Vec3& x, const Vec3& u) const override;
  bool homogeneous() const override { return false; }

 private:
  Vec3 c_;
  double r_, peak_;
  Vec3 base_;
  Eigen::Matrix3d grad_;
};

// Rotation about world axis (0 = x, 1 = y, 2 = z) by `deg` degrees.
Eigen::Matrix3d rotation(int axis, double deg);

}  // namespace spikenerf::scenes
