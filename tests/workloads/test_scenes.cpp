// Procedural scenes and their exact ground truth.
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/error.hpp"
#include "workloads/scenes/primitives.hpp"
#include "workloads/scenes/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace spikenerf;
using scenes::Vec3;

namespace {

std::unique_ptr<scenes::Scene> one_sphere(double sigma, Vec3 colour) {
  scenes::Material m;
  m.base = colour;
  m.ambient = 1;  // flat colour: the expected pixel is the base colour itself
  m.diffuse = 0;
  std::vector<std::unique_ptr<scenes::Primitive>> p;
  p.push_back(std::make_unique<scenes::Sphere>(Vec3(0, 0, 0), 0.5, sigma, m));
  return std::make_unique<scenes::Scene>("one", std::move(p), 0.01);
}

}  // namespace

TEST(Scenes, CatalogHasTheIssueScenes) {
  const auto names = scenes::scene_names();
  for (const char* n : {"spheres", "thin", "glossy", "fog", "dense", "empty"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_EQ(std::string(scenes::default_scene()), "spheres");
  try {
    scenes::make_scene("teapot");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown scene 'teapot' (expected one of: spheres"), std::string::npos);
  }
}

TEST(Scenes, RayThroughSphereCentreGivesItsColour) {
  const auto s = one_sphere(5e3, Vec3(0.8, 0.3, 0.1));
  const auto g = s->trace(Vec3(0, 0, 4), Vec3(0, 0, -1), 2, 6);
  // Chord 1 at sigma 5e3: T = exp(-5000), so the integral is the colour exactly.
  EXPECT_DOUBLE_EQ(g.acc, 1.0);
  EXPECT_NEAR(g.rgb.x(), 0.8, 1e-12);
  EXPECT_NEAR(g.rgb.y(), 0.3, 1e-12);
  EXPECT_NEAR(g.rgb.z(), 0.1, 1e-12);
  // Expected depth: entry at t = 3.5 plus the mean free path 1/sigma.
  EXPECT_NEAR(g.depth, 3.5 + 1 / 5e3, 1e-9);
  // The field agrees: inside density sigma and the colour; outside nothing.
  EXPECT_DOUBLE_EQ(s->density(Vec3(0.1, 0, 0)), 5e3);
  EXPECT_DOUBLE_EQ(s->density(Vec3(0.6, 0, 0)), 0);
  EXPECT_NEAR(s->color(Vec3(0, 0, 0.4), Vec3(0, 0, -1)).x(), 0.8, 1e-12);
}

TEST(Scenes, UnnormalisedDirectionIntegratesOverArcLength) {
  const auto s = one_sphere(2.0, Vec3(1, 1, 1));  // thin enough to see through
  const auto g1 = s->trace(Vec3(0, 0, 4), Vec3(0, 0, -1), 2, 6);
  const auto g2 = s->trace(Vec3(0, 0, 4), Vec3(0, 0, -2), 1, 3);  // same segment in space
  // Closed form: acc = 1 - exp(-sigma * chord) = 1 - exp(-2).
  EXPECT_NEAR(g1.acc, 1 - std::exp(-2.0), 1e-12);
  EXPECT_NEAR(g2.acc, g1.acc, 1e-12);
  EXPECT_NEAR(g2.depth, g1.depth / 2, 1e-12);  // depth is in units of t
  // Clipping by near/far: start inside the sphere at t = 4 (centre) -> chord 0.5.
  EXPECT_NEAR(s->trace(Vec3(0, 0, 4), Vec3(0, 0, -1), 4, 6).acc, 1 - std::exp(-1.0), 1e-12);
}

TEST(Scenes, MissGivesBackground) {
  for (const auto& n : scenes::scene_names()) {
    const auto s = scenes::make_scene(n);
    // Straight up from above the scene: nothing there.
    const auto g = s->trace(Vec3(0, 0, 3), Vec3(0, 0, 1), 2, 6);
    EXPECT_EQ(g.acc, 0) << n;
    EXPECT_EQ(g.rgb, Vec3::Zero()) << n;
    EXPECT_EQ(g.depth, 0) << n;
  }
  // The empty scene is all background from every camera.
  const auto e = scenes::make_scene("empty");
  const auto img = dataset::render_ground_truth(*e, {8, 8, 10, dataset::make_poses("train", 1, 0)[0]});
  for (float v : img.pixels) EXPECT_EQ(v, 0.f);
  const auto white = composite_over(img);
  for (float v : white.pixels) EXPECT_EQ(v, 1.f);
}

TEST(Scenes, SpheresSceneCentreRayHitsTheRedSphereWithItsShading) {
  const auto s = scenes::make_scene("spheres");
  // From above, straight down through the red sphere (centre (0.05,-0.05,0.05), r 0.45).
  const Vec3 o(0.05, -0.05, 4), d(0, 0, -1);
  const auto g = s->trace(o, d, 2, 6);
  EXPECT_NEAR(g.acc, 1, 1e-12);
  // Surface point (top of the sphere), normal +z: base * (0.45 + 0.55 n.L).
  const Vec3 L = Vec3(0.4, -0.3, 1.0).normalized();
  const Vec3 want = Vec3(0.85, 0.2, 0.15) * (0.45 + 0.55 * L.z());
  EXPECT_NEAR((g.rgb - want).cwiseAbs().maxCoeff(), 0, 1e-3);
  EXPECT_NEAR(g.depth, 4 - 0.5, 1e-3);
}

TEST(Scenes, DenseSceneHasNoNaNOrInf) {
  const auto s = scenes::make_scene("dense");
  const auto cams = dataset::make_poses("train", 6, 1);
  bool any_hit = false;
  for (const auto& c2w : cams) {
    const dataset::Camera cam{24, 24, dataset::focal_from_angle(24, 0.69), c2w};
    const auto img = dataset::render_ground_truth(*s, cam);
    for (float v : img.pixels) ASSERT_TRUE(std::isfinite(v));
    for (int p = 0; p < 24 * 24; ++p) any_hit |= img.pixels[4 * static_cast<size_t>(p) + 3] > 0.999f;
  }
  EXPECT_TRUE(any_hit);
  // A ray through the wall: sigma * chord = 1e6 * 0.16, T underflows to exactly 0, acc exactly 1.
  const auto g = s->trace(Vec3(0, -4, 0.3), Vec3(0, 1, 0), 2, 6);
  EXPECT_EQ(g.acc, 1.0);
  EXPECT_TRUE(g.rgb.allFinite());
  EXPECT_TRUE(std::isfinite(g.depth));
  EXPECT_NEAR(g.depth, 4 - 0.08, 1e-5);
}

TEST(Scenes, GlossyColourDependsOnViewDirection) {
  const auto s = scenes::make_scene("glossy");
  const Vec3 x(0, 0, 0.1 + 0.59);  // just inside the top of the big sphere
  const Vec3 c1 = s->color(x, Vec3(-0.4, 0.3, -1)), c2 = s->color(x, Vec3(0.4, -0.3, -1));
  EXPECT_GT((c1 - c2).cwiseAbs().maxCoeff(), 0.1);
  // Diffuse scenes do not depend on it.
  const auto d = scenes::make_scene("spheres");
  const Vec3 y(0.05, -0.05, 0.49);
  EXPECT_EQ(d->color(y, Vec3(-0.4, 0.3, -1)), d->color(y, Vec3(0.4, -0.3, -1)));
}

TEST(Scenes, FogHasManyNonZeroWeightsAndPartialOpacity) {
  const auto s = scenes::make_scene("fog");
  const auto g = s->trace(Vec3(0.3, 0.6, 4), Vec3(0, 0, -1), 2, 6);
  EXPECT_GT(g.acc, 0.3);
  EXPECT_LT(g.acc, 0.999);
  // Along that ray the density is positive over a long stretch: many NeRF samples weigh in.
  int nonzero = 0;
  for (int i = 0; i < 64; ++i) nonzero += s->density(Vec3(0.3, 0.6, 4 - (2 + (i + 0.5) * 4 / 64))) > 0;
  EXPECT_GE(nonzero, 20);
}

// Ground truth is converged: halving the quadrature step changes no 8-bit pixel.
TEST(Scenes, QuadratureIsConvergedTo8Bits) {
  for (const auto& n : scenes::scene_names()) {
    const auto s = scenes::make_scene(n);
    const double h = s->quadrature_step();
    const dataset::Camera cam{32, 32, dataset::focal_from_angle(32, 0.6911112070083618),
                              dataset::make_poses("test", 4, 0)[1]};
    int changed = 0;
    double worst = 0;
    for (int j = 0; j < cam.height; ++j)
      for (int i = 0; i < cam.width; ++i) {
        double o[3], d[3];
        dataset::get_ray(cam, i, j, o, d);
        const auto a = s->trace(Vec3(o[0], o[1], o[2]), Vec3(d[0], d[1], d[2]), 2, 6, h);
        const auto b = s->trace(Vec3(o[0], o[1], o[2]), Vec3(d[0], d[1], d[2]), 2, 6, h / 2);
        // Composited over white, and as the PNG stores it (straight rgb, alpha).
        for (int k = 0; k < 7; ++k) {
          auto value = [&](const scenes::GroundTruth& g) {
            if (k < 3) return g.rgb[k] + 1 - g.acc;
            if (k < 6) return g.acc > 0 ? std::min(1.0, g.rgb[k - 3] / g.acc) : 0.0;
            return g.acc;
          };
          const double va = value(a), vb = value(b);
          if (k < 3 || k == 6) worst = std::max(worst, std::abs(va - vb));
          changed += quantize_u8(static_cast<float>(va)) != quantize_u8(static_cast<float>(vb));
        }
      }
    EXPECT_EQ(changed, 0) << n << ": worst difference " << worst;
    EXPECT_LT(worst, 0.01 / 255) << n;
  }
}
