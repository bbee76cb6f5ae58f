// The ground-truth integrator: the volume-rendering integral of Eqs. 2-3, split at every
// primitive boundary. Homogeneous segments are integrated in closed form; segments that hold
// a medium by the midpoint rule with one Richardson step (fourth order for smooth media). Transmittance is kept in log space (the
// optical depth tau), so the dense scene's sigma * delta ~ 1e5 never underflows into NaN.
#include "workloads/scenes/scene.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>

namespace spikenerf::scenes {
namespace {

// Past this optical depth T < 1e-26: nothing behind can reach an 8-bit (or float) pixel.
constexpr double kTauStop = 60;
// Colour points per homogeneous segment, spaced evenly in absorbed fraction (see below).
constexpr int kColorPoints = 8;

struct Span {
  double t0, t1;
  const Primitive* p;
};

}  // namespace

Scene::Scene(std::string name, std::vector<std::unique_ptr<Primitive>> prims, double quad_step)
    : name_(std::move(name)), prims_(std::move(prims)), quad_step_(quad_step) {
  if (!(quad_step > 0)) fail("scene {}: quadrature step {} must be positive", name_, quad_step);
}

double Scene::density(const Vec3& x) const {
  double s = 0;
  for (const auto& p : prims_) s += p->density(x);
  return s;
}

Vec3 Scene::color(const Vec3& x, const Vec3& dir) const {
  const double len = dir.norm();
  const Vec3 u = len > 0 ? Vec3(dir / len) : Vec3(0, 0, -1);
  double s = 0;
  Vec3 c = Vec3::Zero();
  for (const auto& p : prims_) {
    const double sk = p->density(x);
    if (sk > 0) {
      s += sk;
      c += sk * p->color(x, u);
    }
  }
  return s > 0 ? Vec3(c / s) : Vec3::Zero();
}

GroundTruth Scene::trace(const Vec3& o, const Vec3& d, double near, double far) const {
  return trace(o, d, near, far, quad_step_);
}

namespace {

// One pass of the integrator at quadrature step `step` / `refine`; `medium` tells whether any segment
// needed quadrature (otherwise the result is closed-form and does not depend on `step`).
GroundTruth integrate(const std::vector<std::unique_ptr<Primitive>>& prims, const Vec3& o, const Vec3& d,
                      double near, double far, double step, int refine, bool& used_medium) {
  GroundTruth g;
  used_medium = false;
  const double dn = d.norm();
  if (!(dn > 0) || !(far > near) || !(step > 0)) return g;
  const Vec3 u = d / dn;
  // Work in arc length s = t |d|; depth is reported back in t.
  const double s_near = near * dn, s_far = far * dn;

  std::vector<Span> spans;
  std::vector<double> cuts{s_near, s_far};
  for (const auto& p : prims) {
    double a, b;
    if (!p->interval(o, u, a, b)) continue;
    a = std::max(a, s_near);
    b = std::min(b, s_far);
    if (!(b > a)) continue;
    spans.push_back({a, b, p.get()});
    cuts.push_back(a);
    cuts.push_back(b);
  }
  if (spans.empty()) return g;
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  double tau = 0;
  Vec3 rgb = Vec3::Zero();
  double depth_s = 0;
  std::vector<const Primitive*> active;
  std::vector<double> sig;

  // Adds the closed-form contribution of [a, a + L] at constant total density `sigma`,
  // with colour `mix(x)` that may vary inside:
  //   int_0^L sigma e^{-sigma s} c(a + s) ds = int_0^U c(s(u)) du,  u = 1 - e^{-sigma s}, U = 1 - e^{-sigma L}
  // so points evenly spaced in u weight the colour exactly as absorption does; a constant
  // colour is integrated exactly whatever the point count.
  // With `flat` the colour is mix(anything), evaluated once (a quadrature sub-step).
  auto homogeneous = [&](double a, double L, double sigma, auto&& mix, bool flat) {
    if (!(sigma > 0) || !(L > 0)) return;
    const double T = std::exp(-tau);
    const double U = -std::expm1(-sigma * L);
    Vec3 c = Vec3::Zero();
    if (flat) {
      c = kColorPoints * mix(o);
    } else {
      for (int m = 0; m < kColorPoints; ++m) {
        const double um = (m + 0.5) / kColorPoints * U;
        c += mix(o + (a - std::log1p(-um) / sigma) * u);
      }
    }
    rgb += T * (U / kColorPoints) * c;
    // int_0^L sigma e^{-sigma s} (a + s) ds = a U + (1 - e^{-sigma L}(1 + sigma L)) / sigma
    depth_s += T * (a * U + (U - sigma * L * std::exp(-sigma * L)) / sigma);
    tau += sigma * L;
  };

  for (size_t k = 0; k + 1 < cuts.size() && tau < kTauStop; ++k) {
    const double a = cuts[k], b = cuts[k + 1];
    active.clear();
    bool medium = false;
    for (const auto& sp : spans)
      if (sp.t0 <= a && sp.t1 >= b) {
        active.push_back(sp.p);
        medium |= !sp.p->homogeneous();
      }
    if (active.empty()) continue;
    sig.assign(active.size(), 0.0);
    auto mix = [&](const Vec3& x) {
      double s = 0;
      Vec3 c = Vec3::Zero();
      for (size_t i = 0; i < active.size(); ++i) {
        const double si = active[i]->homogeneous() ? sig[i] : active[i]->density(x);
        if (si > 0) {
          s += si;
          c += si * active[i]->color(x, u);
        }
      }
      return s > 0 ? Vec3(c / s) : Vec3::Zero();
    };
    // Solids are constant inside their span: read their density once, at the middle.
    const Vec3 xm = o + 0.5 * (a + b) * u;
    double solid = 0;
    for (size_t i = 0; i < active.size(); ++i)
      if (active[i]->homogeneous()) solid += sig[i] = active[i]->density(xm);
    if (!medium) {
      homogeneous(a, b - a, solid, mix, false);
      continue;
    }
    used_medium = true;
    // Medium: midpoint rule, each sub-step treated as homogeneous at its midpoint density.
    // `refine` splits every sub-step exactly, so the Richardson pair is at h and h / 2.
    const int n = refine * std::max(1, static_cast<int>(std::ceil((b - a) / step)));
    const double h = (b - a) / n;
    for (int i = 0; i < n && tau < kTauStop; ++i) {
      const double s0 = a + i * h;
      const Vec3 x = o + (s0 + 0.5 * h) * u;
      if (solid > 0) {
        // A solid absorbs within 1/sigma of its surface: its colour must be read there, as
        // in a homogeneous segment, not at the sub-step midpoint.
        double sigma = solid;
        for (const auto* p : active)
          if (!p->homogeneous()) sigma += p->density(x);
        homogeneous(s0, h, sigma, mix, false);
      } else {
        // Media only: density and colour at the midpoint in one pass.
        double sigma = 0;
        Vec3 c = Vec3::Zero();
        for (const auto* p : active) {
          const double sp = p->density(x);
          if (sp > 0) {
            sigma += sp;
            c += sp * p->color(x, u);
          }
        }
        if (sigma > 0) c /= sigma;
        homogeneous(s0, h, sigma, [&](const Vec3&) { return c; }, true);
      }
    }
  }
  g.rgb = rgb;
  g.acc = -std::expm1(-tau);
  g.depth = depth_s / dn;
  return g;
}

}  // namespace

GroundTruth Scene::trace(const Vec3& o, const Vec3& d, double near, double far, double step) const {
  bool medium = false;
  const GroundTruth coarse = integrate(prims_, o, d, near, far, step, 1, medium);
  if (!medium) return coarse;
  // Media: one Richardson (Romberg) step on the midpoint rule, whose error is a series in
  // h^2: (4 I(h/2) - I(h)) / 3 cancels the h^2 term.
  const GroundTruth fine = integrate(prims_, o, d, near, far, step, 2, medium);
  GroundTruth g;
  g.rgb = ((4 * fine.rgb - coarse.rgb) / 3).cwiseMax(0.0);
  g.acc = std::min(1.0, std::max(0.0, (4 * fine.acc - coarse.acc) / 3));
  g.depth = std::max(0.0, (4 * fine.depth - coarse.depth) / 3);
  return g;
}

}  // namespace spikenerf::scenes
