// The built-in scenes. Geometry is fixed per name (the seed only moves cameras), so a model
// trained on a scene matches any freshly generated copy of it. Everything stays inside a
// sphere of radius 1.8 around the origin, so cameras at radius 4 with near = 2 never clip it.
#include "workloads/io/error.hpp"
#include "workloads/scenes/primitives.hpp"
#include "workloads/scenes/scene.hpp"

#include <functional>
#include <utility>

namespace spikenerf::scenes {
namespace {

using Prims = std::vector<std::unique_ptr<Primitive>>;
const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();

// Opaque solids: sigma * (one sample spacing 4/64 * |d|) ~ 300, so a NeRF sees them as opaque,
// while the field stays finite and learnable.
constexpr double kSolid = 5e3;
// Default quadrature step for media (world units), refined once to 0.02 for the Richardson
// step. Its error on the fog scene is ~6e-7 (0.00015 of an 8-bit level), measured against
// step 0.0003; the tests show halving it changes no 8-bit pixel.
constexpr double kStep = 0.04;

Material diffuse(double r, double g, double b) {
  Material m;
  m.base = Vec3(r, g, b);
  return m;
}
Material glossy(double r, double g, double b, double spec, double shin) {
  Material m = diffuse(r, g, b);
  m.ambient = 0.35;
  m.diffuse = 0.45;
  m.specular = spec;
  m.shininess = shin;
  return m;
}

// Default: diffuse spheres and boxes on a plinth, like a small nerf_synthetic object.
Prims spheres() {
  Prims p;
  p.push_back(std::make_unique<Box>(Vec3(0, 0, -0.55), Vec3(0.95, 0.95, 0.12), kI, kSolid, diffuse(0.62, 0.6, 0.58)));
  p.push_back(std::make_unique<Sphere>(Vec3(0.05, -0.05, 0.05), 0.45, kSolid, diffuse(0.85, 0.2, 0.15)));
  p.push_back(std::make_unique<Sphere>(Vec3(0.6, 0.5, -0.18), 0.25, kSolid, diffuse(0.2, 0.75, 0.3)));
  p.push_back(std::make_unique<Sphere>(Vec3(-0.55, -0.55, -0.13), 0.3, kSolid, diffuse(0.2, 0.35, 0.85)));
  p.push_back(std::make_unique<Box>(Vec3(-0.5, 0.5, -0.08), Vec3(0.18, 0.18, 0.35), rotation(2, 30), kSolid,
                                    diffuse(0.9, 0.78, 0.2)));
  p.push_back(std::make_unique<Box>(Vec3(0.55, -0.6, -0.3), Vec3(0.15, 0.25, 0.12), rotation(2, -20), kSolid,
                                    diffuse(0.65, 0.3, 0.75)));
  return p;
}

// Rods a fraction of a pixel wide at 100x100 and sheets 0.02 thick: hard for any sampler.
Prims thin() {
  Prims p;
  const double s = 1e4;
  const Material stem = diffuse(0.35, 0.25, 0.12), leaf = diffuse(0.25, 0.65, 0.2), wire = diffuse(0.2, 0.2, 0.25);
  p.push_back(std::make_unique<Box>(Vec3(0, 0, 0), Vec3(0.02, 0.02, 1.0), kI, s, stem));
  p.push_back(std::make_unique<Box>(Vec3(0.3, 0.1, 0.2), Vec3(0.012, 0.012, 0.7), rotation(1, 35), s, stem));
  p.push_back(std::make_unique<Box>(Vec3(-0.3, -0.2, 0.1), Vec3(0.012, 0.012, 0.75), rotation(0, -40), s, stem));
  p.push_back(std::make_unique<Box>(Vec3(0, 0, -0.6), Vec3(0.9, 0.006, 0.006), rotation(2, 45), s, wire));
  p.push_back(std::make_unique<Box>(Vec3(0, 0, -0.6), Vec3(0.9, 0.006, 0.006), rotation(2, -45), s, wire));
  p.push_back(std::make_unique<Box>(Vec3(0.45, 0.3, 0.65), Vec3(0.3, 0.18, 0.01), rotation(0, 25) * rotation(2, 20),
                                    s, leaf));
  p.push_back(std::make_unique<Box>(Vec3(-0.45, -0.35, 0.5), Vec3(0.28, 0.2, 0.01), rotation(1, -30), s, leaf));
  p.push_back(std::make_unique<Box>(Vec3(0.1, -0.5, -0.1), Vec3(0.25, 0.01, 0.3), rotation(2, 15), s, leaf));
  return p;
}

// A specular lobe on every surface, so colour depends on the view direction.
Prims glossy_scene() {
  Prims p;
  p.push_back(std::make_unique<Sphere>(Vec3(0, 0, 0.1), 0.6, kSolid, glossy(0.8, 0.15, 0.1, 0.9, 40)));
  p.push_back(std::make_unique<Sphere>(Vec3(0.75, -0.55, -0.3), 0.3, kSolid, glossy(0.15, 0.3, 0.85, 0.7, 15)));
  p.push_back(std::make_unique<Box>(Vec3(-0.6, 0.55, -0.25), Vec3(0.25, 0.25, 0.25), rotation(2, 20), kSolid,
                                    glossy(0.85, 0.75, 0.2, 0.5, 8)));
  return p;
}

// Semi-transparent coloured media (many non-zero weights per ray) and one solid inside.
Prims fog() {
  Prims p;
  Eigen::Matrix3d g1;
  g1 << 0.25, 0, 0, 0, 0.2, 0, 0, 0, -0.2;
  p.push_back(std::make_unique<Blob>(Vec3(0, 0, 0), 1.1, 3.0, Vec3(0.5, 0.55, 0.7), g1));
  Eigen::Matrix3d g2 = Eigen::Matrix3d::Zero();
  g2(1, 2) = 0.3;
  p.push_back(std::make_unique<Blob>(Vec3(0.55, 0.45, 0.45), 0.55, 6.0, Vec3(0.9, 0.5, 0.15), g2));
  p.push_back(std::make_unique<Sphere>(Vec3(-0.25, -0.3, -0.2), 0.25, kSolid, diffuse(0.15, 0.15, 0.2)));
  return p;
}

// An opaque wall of sigma = 1e6: sigma * delta ~ 6e4 per NeRF sample (underflow of exp).
Prims dense() {
  Prims p;
  Material brick = diffuse(0.75, 0.3, 0.2);
  brick.stripes = 14;
  p.push_back(std::make_unique<Box>(Vec3(0, 0, 0), Vec3(1.1, 0.08, 0.9), kI, 1e6, brick));
  p.push_back(std::make_unique<Sphere>(Vec3(0, -0.45, -0.5), 0.3, 1e6, diffuse(0.9, 0.9, 0.85)));
  return p;
}

const std::vector<std::pair<std::string, std::function<Prims()>>>& catalog() {
  static const std::vector<std::pair<std::string, std::function<Prims()>>> c = {
      {"spheres", spheres}, {"thin", thin},   {"glossy", glossy_scene},
      {"fog", fog},         {"dense", dense}, {"empty", [] { return Prims{}; }},
  };
  return c;
}

}  // namespace

std::vector<std::string> scene_names() {
  std::vector<std::string> n;
  for (const auto& [name, f] : catalog()) n.push_back(name);
  return n;
}

std::unique_ptr<Scene> make_scene(const std::string& name) {
  for (const auto& [n, f] : catalog())
    if (n == name) return std::make_unique<Scene>(n, f(), kStep);
  std::string names;
  for (const auto& n : scene_names()) names += (names.empty() ? "" : ", ") + n;
  fail("unknown scene '{}' (expected one of: {})", name, names);
}

}  // namespace spikenerf::scenes
