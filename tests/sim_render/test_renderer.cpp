// Renderer math on hand-made packets, and independence of the image from packets and threads.
#include "compiler/isa/numerics.hpp"
#include "sim/render/renderer.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

using namespace spikenerf;
using namespace spikenerf::render;

namespace {

// A backend whose σ is a ball of radius 1 at the origin (read from the identity term of γ(x))
// and whose colour depends on the sample id, so any change of ids shows in the pixels.
class BallBackend : public sim::Backend {
 public:
  explicit BallBackend(double sigma_in = 8.0) : sigma_in_(sigma_in) {}
  std::string name() const override { return "ball"; }
  sim::BackendResult run(const sim::SampleBatch& b) override {
    sim::BackendResult r;
    const int n = b.n_samples();
    r.values.resize(static_cast<size_t>(n) * 4);
    r.t_actual.assign(static_cast<size_t>(n), 7);
    for (int i = 0; i < n; ++i) {
      const float* x = b.inputs.data() + static_cast<size_t>(i) * b.n_inputs;
      const double r2 = double(x[0]) * x[0] + double(x[1]) * x[1] + double(x[2]) * x[2];
      r.values[4 * i] = r2 < 1.0 ? sigma_in_ : -1.0;
      const uint32_t h = num::mix(b.sample_id[i]);
      for (int c = 0; c < 3; ++c) r.values[4 * i + 1 + c] = ((h >> (8 * c)) & 255) / 64.0 - 2.0;
    }
    r.counters.samples = n;
    r.counters.mac = 10ull * n;
    return r;
  }

 private:
  double sigma_in_;
};

RenderSettings settings(int nc, int nf) {
  RenderSettings s;
  s.pe.lx = 2;
  s.pe.ld = 1;
  s.near = 2;
  s.far = 6;
  s.n_coarse = nc;
  s.n_fine = nf;
  return s;
}

// A 12×10 pinhole view from (0, 0, 4) looking at the origin, some rays miss the ball.
std::vector<RayIn> view_rays(uint32_t view = 3) {
  std::vector<RayIn> rays;
  const int W = 12, H = 10;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      RayIn r;
      r.o[0] = 0, r.o[1] = 0, r.o[2] = 4;
      r.d[0] = (i - W / 2) / 6.0f, r.d[1] = -(j - H / 2) / 6.0f, r.d[2] = -1;
      r.view = view;
      r.pixel = static_cast<uint32_t>(j * W + i);
      rays.push_back(r);
    }
  return rays;
}

RenderOutput render_ball(const std::vector<RayIn>& rays, const RenderSettings& s, int threads, int packet,
                    RenderOptions opt = {}) {
  std::vector<BallBackend> b(static_cast<size_t>(threads));
  std::vector<sim::Backend*> p;
  for (auto& x : b) p.push_back(&x);
  opt.threads = threads;
  opt.packet_rays = packet;
  return render_rays(rays, s, p, {}, opt);
}

bool same_bits(const std::vector<Pixel>& a, const std::vector<Pixel>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a[i].rgb, b[i].rgb, sizeof a[i].rgb) || std::memcmp(&a[i].acc, &b[i].acc, sizeof(double)) ||
        std::memcmp(&a[i].depth, &b[i].depth, sizeof(double)))
      return false;
  return true;
}

}  // namespace

TEST(Composite, EmptyRayIsBackgroundWithFiniteDepth) {
  const Pixel w = composite_ray(nullptr, nullptr, nullptr, nullptr, 0, true, 6.0);
  EXPECT_EQ(w.rgb[0], 1.0);
  EXPECT_EQ(w.rgb[1], 1.0);
  EXPECT_EQ(w.rgb[2], 1.0);
  EXPECT_EQ(w.acc, 0.0);
  EXPECT_EQ(w.depth, 6.0);
  // Samples with σ = 0 everywhere: zero accumulation, background exactly, black too.
  const float sigma[3] = {0, 0, 0}, rgb[9] = {0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.1f, 0.1f, 0.1f};
  const float t[3] = {2.5, 3.5, 4.5}, d[3] = {1, 1, 1};
  const Pixel b = composite_ray(sigma, rgb, t, d, 3, false, 6.0);
  EXPECT_EQ(b.rgb[0], 0.0);
  EXPECT_EQ(b.acc, 0.0);
  EXPECT_EQ(b.depth, 6.0);
}

TEST(Composite, InfiniteSigmaIsOpaque) {
  const float inf = std::numeric_limits<float>::infinity();
  const float sigma[3] = {0.0f, inf, 5.0f}, rgb[9] = {0.9f, 0.9f, 0.9f, 0.25f, 0.5f, 0.75f, 0.0f, 0.0f, 0.0f};
  const float t[3] = {2.5, 3.5, 4.5}, d[3] = {1, 1, 1};
  const Pixel p = composite_ray(sigma, rgb, t, d, 3, true, 6.0);
  EXPECT_EQ(p.acc, 1.0);  // α = 1, T = 0 after it: the third sample adds nothing
  EXPECT_EQ(p.rgb[0], 0.25);
  EXPECT_EQ(p.rgb[1], 0.5);
  EXPECT_EQ(p.rgb[2], 0.75);
  EXPECT_EQ(p.depth, 3.5);
}

TEST(Composite, TwoHalfOpaqueSamples) {
  // σδ = ln 2 each: α = 0.5, w = {0.5, 0.25}; C = 0.5 c0 + 0.25 c1 + 0.25 bg.
  const float l2 = std::log(2.0f);
  const float sigma[2] = {1.0f, 1.0f}, rgb[6] = {1, 0, 0, 0, 1, 0}, t[2] = {3, 4}, d[2] = {l2, l2};
  const Pixel p = composite_ray(sigma, rgb, t, d, 2, true, 6.0);
  EXPECT_NEAR(p.rgb[0], 0.75, 1e-6);
  EXPECT_NEAR(p.rgb[1], 0.5, 1e-6);
  EXPECT_NEAR(p.rgb[2], 0.25, 1e-6);
  EXPECT_NEAR(p.acc, 0.75, 1e-6);
  EXPECT_NEAR(p.depth, 0.5 * 3 + 0.25 * 4 + 0.25 * 6, 1e-5);
}

TEST(Renderer, RayThatMissesIsWhiteAndSkipsNothingButCountsSamples) {
  std::vector<RayIn> rays(1);
  rays[0].o[0] = 0, rays[0].o[1] = 0, rays[0].o[2] = 4;
  rays[0].d[0] = 0, rays[0].d[1] = 0, rays[0].d[2] = 1;  // away from the ball
  const RenderOutput out = render_ball(rays, settings(16, 8), 1, 4);
  EXPECT_EQ(out.pixels[0].rgb[0], 1.0);
  EXPECT_EQ(out.pixels[0].acc, 0.0);
  EXPECT_EQ(out.pixels[0].depth, 6.0);
  EXPECT_EQ(out.stats.samples_total, 16u + 24u);
  EXPECT_EQ(out.stats.samples_evaluated, 40u);
  EXPECT_EQ(out.stats.counters.mac, 400u);
  EXPECT_EQ(out.stats.t_actual_sum, 7u * 40u);
}

TEST(Renderer, DegenerateDirectionIsAClearError) {
  std::vector<RayIn> rays(1);
  std::memset(rays[0].d, 0, sizeof rays[0].d);
  try {
    render_ball(rays, settings(8, 0), 1, 4);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate direction"), std::string::npos) << e.what();
  }
}

TEST(Renderer, BallIsHitAndOpaque) {
  const auto rays = view_rays();
  const RenderOutput out = render_ball(rays, settings(64, 32), 2, 16);
  const Pixel& c = out.pixels[5 * 12 + 6];  // centre ray hits the ball at t = 3
  EXPECT_GT(c.acc, 0.999);
  EXPECT_NEAR(c.depth, 3.0 + 1.0 / 8.0, 0.03);  // entry at t = 3, then E[t] = 1/σ inside a σ = 8 medium
  const Pixel& corner = out.pixels[0];  // d = (-1, 0.83, -1): misses
  EXPECT_EQ(corner.acc, 0.0);
}

TEST(Renderer, SameBitsForAnyPacketSizeAndThreadCount) {
  const auto rays = view_rays();
  for (bool early : {false, true}) {
    RenderOptions o;
    o.early_stop = early;
    o.march_chunk = 8;
    if (early) o.occupied = [](const float x[3]) { return std::fabs(x[0]) < 1.2f && std::fabs(x[1]) < 1.2f; };
    const RenderOutput ref = render_ball(rays, settings(32, 16), 1, 120, o);
    for (int threads : {1, 2, 3})
      for (int packet : {1, 7, 64}) {
        const RenderOutput x = render_ball(rays, settings(32, 16), threads, packet, o);
        EXPECT_TRUE(same_bits(ref.pixels, x.pixels)) << "early=" << early << " threads=" << threads << " packet=" << packet;
        EXPECT_EQ(ref.stats.samples_evaluated, x.stats.samples_evaluated);
        EXPECT_EQ(ref.stats.counters.mac, x.stats.counters.mac);
      }
  }
}

TEST(Renderer, SampleIdsDependOnViewAndPixel) {
  EXPECT_NE(sample_id(0, 1, 0, 0), sample_id(1, 1, 0, 0));
  EXPECT_NE(sample_id(0, 1, 0, 0), sample_id(0, 2, 0, 0));
  EXPECT_NE(sample_id(0, 1, 0, 0), sample_id(0, 1, 1, 0));
  EXPECT_NE(sample_id(0, 1, 0, 0), sample_id(0, 1, 0, 1));
  // A different view gives different colours on the same geometry.
  const RenderOutput a = render_ball(view_rays(3), settings(32, 0), 1, 16);
  const RenderOutput b = render_ball(view_rays(4), settings(32, 0), 1, 16);
  EXPECT_FALSE(same_bits(a.pixels, b.pixels));
}

TEST(Renderer, OccupancyAndEarlyStopSaveWorkAndKeepTheImage) {
  const auto rays = view_rays();
  const RenderSettings s = settings(64, 0);
  const RenderOutput full = render_ball(rays, s, 2, 16);
  RenderOptions o;
  o.occupied = [](const float x[3]) { return x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 1.1f; };
  const RenderOutput occ = render_ball(rays, s, 2, 16, o);
  o.early_stop = true;
  const RenderOutput both = render_ball(rays, s, 2, 16, o);
  EXPECT_EQ(full.stats.samples_evaluated, full.stats.samples_total);
  EXPECT_GT(occ.stats.skipped_occupancy, 0u);
  EXPECT_EQ(occ.stats.samples_evaluated + occ.stats.skipped_occupancy, occ.stats.samples_total);
  EXPECT_GT(both.stats.skipped_early, 0u);
  EXPECT_LT(both.stats.samples_evaluated, occ.stats.samples_evaluated);
  EXPECT_EQ(both.stats.samples_evaluated + both.stats.skipped_occupancy + both.stats.skipped_early,
            both.stats.samples_total);
  // The grid only drops σ = 0 samples here, so the image is identical; early stop drops
  // samples behind T < 1e-4, so it changes a pixel by less than 1e-4.
  EXPECT_TRUE(same_bits(full.pixels, occ.pixels));
  for (size_t i = 0; i < rays.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(both.pixels[i].rgb[c], full.pixels[i].rgb[c], 1e-4);
}

TEST(Renderer, CompareBackendCountsMismatches) {
  const auto rays = view_rays();
  BallBackend a, same, other(7.0);
  RenderOptions o;
  RenderOutput eq = render_rays(rays, settings(16, 0), {&a}, {&same}, o);
  EXPECT_EQ(eq.stats.mismatches, 0u);
  EXPECT_GT(eq.stats.compared_outputs, 0u);
  EXPECT_TRUE(same_bits(eq.pixels, eq.compare_pixels));
  RenderOutput ne = render_rays(rays, settings(16, 0), {&a}, {&other}, o);
  EXPECT_GT(ne.stats.mismatches, 0u);
}
