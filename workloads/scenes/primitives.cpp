#include "workloads/scenes/primitives.hpp"

#include "workloads/io/error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace spikenerf::scenes {

Vec3 Material::shade(const Vec3& x, const Vec3& n, const Vec3& u) const {
  double tex = 1;
  if (stripes > 0) tex = 0.75 + 0.25 * std::sin(stripes * x.z());
  Vec3 c = base * (tex * (ambient + diffuse * std::max(0.0, n.dot(light))));
  if (specular > 0) {
    const Vec3 r = u - 2 * u.dot(n) * n;
    c += Vec3::Constant(specular * std::pow(std::max(0.0, r.dot(light)), shininess));
  }
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

Eigen::Matrix3d rotation(int axis, double deg) {
  const Vec3 ax = axis == 0 ? Vec3::UnitX() : axis == 1 ? Vec3::UnitY() : Vec3::UnitZ();
  return Eigen::AngleAxisd(deg * 3.14159265358979323846 / 180, ax).toRotationMatrix();
}

// ---- Sphere

Sphere::Sphere(Vec3 centre, double radius, double sigma, Material m)
    : c_(std::move(centre)), r_(radius), sigma_(sigma), m_(std::move(m)) {
  if (!(radius > 0) || !(sigma > 0)) fail("sphere: radius {} and sigma {} must be positive", radius, sigma);
}

bool Sphere::interval(const Vec3& o, const Vec3& u, double& t0, double& t1) const {
  const Vec3 oc = o - c_;
  const double b = oc.dot(u), q = oc.squaredNorm() - r_ * r_;
  const double disc = b * b - q;
  if (disc <= 0) return false;
  const double s = std::sqrt(disc);
  t0 = -b - s;
  t1 = -b + s;
  return true;
}

double Sphere::density(const Vec3& x) const { return (x - c_).squaredNorm() < r_ * r_ ? sigma_ : 0.0; }

Vec3 Sphere::color(const Vec3& x, const Vec3& u) const {
  Vec3 n = x - c_;
  const double len = n.norm();
  n = len > 1e-12 ? Vec3(n / len) : Vec3(-u);
  return m_.shade(x, n, u);
}

// ---- Box

Box::Box(Vec3 centre, Vec3 half, Eigen::Matrix3d rot, double sigma, Material m)
    : c_(std::move(centre)), h_(std::move(half)), rot_(std::move(rot)), sigma_(sigma), m_(std::move(m)) {
  if (!(h_.minCoeff() > 0) || !(sigma > 0)) fail("box: half extents and sigma {} must be positive", sigma);
}

bool Box::interval(const Vec3& o, const Vec3& u, double& t0, double& t1) const {
  // Slab test in the box frame.
  const Vec3 lo = rot_.transpose() * (o - c_), lu = rot_.transpose() * u;
  double a = -std::numeric_limits<double>::infinity(), b = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(lu[k]) < 1e-300) {
      if (std::abs(lo[k]) >= h_[k]) return false;
      continue;
    }
    double ta = (-h_[k] - lo[k]) / lu[k], tb = (h_[k] - lo[k]) / lu[k];
    if (ta > tb) std::swap(ta, tb);
    a = std::max(a, ta);
    b = std::min(b, tb);
  }
  if (!(a < b)) return false;
  t0 = a;
  t1 = b;
  return true;
}

double Box::density(const Vec3& x) const {
  const Vec3 l = rot_.transpose() * (x - c_);
  return (l.cwiseAbs().array() < h_.array()).all() ? sigma_ : 0.0;
}

Vec3 Box::color(const Vec3& x, const Vec3& u) const {
  // Normal of the nearest face: the axis where the point is relatively closest to the wall.
  const Vec3 l = rot_.transpose() * (x - c_);
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(l[i]) - h_[i] > std::abs(l[k]) - h_[k]) k = i;
  Vec3 nl = Vec3::Zero();
  nl[k] = l[k] >= 0 ? 1 : -1;
  return m_.shade(x, rot_ * nl, u);
}

// ---- Blob

Blob::Blob(Vec3 centre, double radius, double peak, Vec3 base, Eigen::Matrix3d grad)
    : c_(std::move(centre)), r_(radius), peak_(peak), base_(std::move(base)), grad_(std::move(grad)) {
  if (!(radius > 0) || !(peak > 0)) fail("blob: radius {} and peak {} must be positive", radius, peak);
}

bool Blob::interval(const Vec3& o, const Vec3& u, double& t0, double& t1) const {
  const Vec3 oc = o - c_;
  const double b = oc.dot(u), q = oc.squaredNorm() - r_ * r_;
  const double disc = b * b - q;
  if (disc <= 0) return false;
  const double s = std::sqrt(disc);
  t0 = -b - s;
  t1 = -b + s;
  return true;
}

double Blob::density(const Vec3& x) const {
  const double q = 1 - (x - c_).squaredNorm() / (r_ * r_);
  return q > 0 ? peak_ * q * q * q : 0.0;
}

Vec3 Blob::color(const Vec3& x, const Vec3&) const {
  return (base_ + grad_ * (x - c_)).cwiseMax(0.0).cwiseMin(1.0);
}

}  // namespace spikenerf::scenes
