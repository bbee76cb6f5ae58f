// Rendering math with exact small numbers (the examples in volrend.hpp's comments).
#include "workloads/nerf/occupancy.hpp"
#include "workloads/nerf/render.hpp"
#include "workloads/nerf/volrend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace spikenerf::nerf;

TEST(NerfVolrend, MidpointAndStratified) {
  float t[4];
  midpoint_t(2.f, 6.f, 4, t);
  EXPECT_FLOAT_EQ(t[0], 2.5f);
  EXPECT_FLOAT_EQ(t[3], 5.5f);
  const float u[4] = {0.f, 0.25f, 0.5f, 0.999f};
  stratified_t(2.f, 6.f, 4, u, t);
  EXPECT_FLOAT_EQ(t[0], 2.f);
  EXPECT_FLOAT_EQ(t[1], 3.25f);
  EXPECT_FLOAT_EQ(t[2], 4.5f);
  EXPECT_NEAR(t[3], 5.999f, 1e-6);
}

TEST(NerfVolrend, DeltasPartitionNearFar) {
  const double t[3] = {2.5, 3.5, 5};
  double d[3];
  deltas_from_t(t, 3, 2.0, 6.0, 1.0, d);
  EXPECT_DOUBLE_EQ(d[0], 1.0);
  EXPECT_DOUBLE_EQ(d[1], 1.25);
  EXPECT_DOUBLE_EQ(d[2], 1.75);
  // midpoints give exactly (far-near)/n, scaled by |d|
  double m[8], dm[8];
  midpoint_t(2.0, 6.0, 8, m);
  deltas_from_t(m, 8, 2.0, 6.0, 2.0, dm);
  for (double x : dm) EXPECT_DOUBLE_EQ(x, 1.0);
}

TEST(NerfVolrend, CompositeExact) {
  const double sig[2] = {1.0, std::numeric_limits<double>::infinity()};
  const double col[6] = {1, 0, 0, 0, 1, 0};
  const double dl[2] = {std::log(2.0), 1.0};
  const double bg[3] = {1, 1, 1};
  double C[3], w[2], acc;
  composite(sig, col, dl, 2, bg, C, w, &acc);
  EXPECT_DOUBLE_EQ(w[0], 0.5);
  EXPECT_DOUBLE_EQ(w[1], 0.5);
  EXPECT_DOUBLE_EQ(acc, 1.0);
  EXPECT_DOUBLE_EQ(C[0], 0.5);
  EXPECT_DOUBLE_EQ(C[1], 0.5);
  EXPECT_DOUBLE_EQ(C[2], 0.0);
  // one sample, σδ = ln 4: α = 3/4, white shows through 1/4
  const double s1 = 1.0, c1[3] = {0, 0, 0}, d1 = std::log(4.0);
  composite(&s1, c1, &d1, 1, bg, C, w, &acc);
  EXPECT_DOUBLE_EQ(acc, 0.75);
  EXPECT_DOUBLE_EQ(C[0], 0.25);
}

TEST(NerfVolrend, EmptyRaysAndInfiniteSigmaGiveNoNaN) {
  const float bg[3] = {1, 1, 1};
  float C[3], acc = -1;
  composite<float>(nullptr, nullptr, nullptr, 0, bg, C, nullptr, &acc);
  EXPECT_EQ(acc, 0.f);
  EXPECT_EQ(C[0], 1.f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const float sig[4] = {inf, inf, nan, 5.f}, col[12] = {0.2f, 0.3f, 0.4f, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const float dl[4] = {0.f, 0.1f, 0.1f, 0.1f};  // ∞ · 0 must not be NaN
  float w[4];
  composite(sig, col, dl, 4, bg, C, w, &acc);
  for (float x : C) EXPECT_TRUE(std::isfinite(x));
  EXPECT_EQ(w[0], 0.f);
  EXPECT_EQ(w[1], 1.f);
  EXPECT_EQ(w[2], 0.f);
  EXPECT_EQ(w[3], 0.f);
  EXPECT_FLOAT_EQ(C[0], 1.f);
  // the backward of the same ray is finite as well
  float ds[4], dc[12];
  const float dC[3] = {1, 1, 1};
  composite_backward(sig, col, dl, 4, bg, dC, ds, dc);
  for (float x : ds) EXPECT_TRUE(std::isfinite(x));
  for (float x : dc) EXPECT_TRUE(std::isfinite(x));
}

TEST(NerfVolrend, SamplePdfExact) {
  const double edges[3] = {0, 1, 2}, w[2] = {1, 3};
  double out[3];
  sample_pdf(edges, w, 2, 3, static_cast<const double*>(nullptr), out);
  EXPECT_DOUBLE_EQ(out[0], 0.0);
  EXPECT_NEAR(out[1], 1.0 + 1.0 / 3.0, 1e-5);
  EXPECT_DOUBLE_EQ(out[2], 2.0);
  // all the mass in the second bin: every sample lands in [1, 2]
  const double w2[2] = {0, 1};
  const double u[4] = {0.01, 0.3, 0.6, 0.99};
  double o2[4];
  sample_pdf(edges, w2, 2, 4, u, o2);
  for (double x : o2) {
    EXPECT_GE(x, 1.0 - 1e-4);
    EXPECT_LE(x, 2.0);
  }
  EXPECT_NEAR(o2[1], 1.3, 1e-4);
}

TEST(NerfVolrend, FineSamplesAreSortedAndInsideNearFar) {
  float tc[16], wc[16], tf[48];
  midpoint_t(2.f, 6.f, 16, tc);
  for (int i = 0; i < 16; ++i) wc[i] = i == 8 ? 1.f : 0.f;
  fine_t(tc, wc, 16, 32, false, 0, 0, tf);
  int near_peak = 0;
  for (int i = 0; i < 48; ++i) {
    EXPECT_GE(tf[i], 2.f);
    EXPECT_LE(tf[i], 6.f);
    if (i) {
      EXPECT_LE(tf[i - 1], tf[i]);
    }
    near_peak += std::abs(tf[i] - tc[8]) < 0.25f;
  }
  EXPECT_GE(near_peak, 30);  // the fine samples concentrate around the weighted bin
}

TEST(NerfVolrend, GridDropsSamplesAndKeepsDeltas) {
  OccupancyGrid g(2, {-1, -1, -1}, {1, 1, 1}, false);
  const float inside[3] = {0.5f, 0.5f, 0.5f};
  g.occ[static_cast<size_t>(g.cell(inside))] = 1;
  SampleSet s;
  const float o[3] = {0.5f, 0.5f, 4.f}, d[3] = {0, 0, -1};
  float t[8];
  midpoint_t(2.f, 6.f, 8, t);  // z = 1.75, 1.25, 0.75, 0.25, -0.25, ...
  append_ray(s, o, d, t, 8, 2.f, 6.f, &g);
  ASSERT_EQ(s.size(), 2u);  // z = 0.75 and 0.25 are in the occupied cell
  EXPECT_EQ(s.k[0], 2);
  EXPECT_EQ(s.k[1], 3);
  EXPECT_FLOAT_EQ(s.delta[0], 0.5f);
  EXPECT_EQ(s.start.back(), 2);
  const float out[3] = {2.f, 0.f, 0.f};
  EXPECT_FALSE(g.occupied(out));
}

TEST(NerfVolrend, EstimatorDilatesTheBinaryGridByABoxOfCells) {
  // Two cells above the threshold, one inside and one in a corner: with dilate = 1 the binary
  // grid holds exactly the cells within one cell of either along every axis (3³ + 2³ = 35).
  OccupancyGrid g(8, {-1, -1, -1}, {1, 1, 1}, false);
  const int a[3] = {3, 3, 3}, b[3] = {0, 0, 7};
  auto id = [](const int* p) { return static_cast<uint32_t>((p[0] * 8 + p[1]) * 8 + p[2]); };
  for (int dil : {0, 1, 2}) {
    OccupancyEstimator e(g, 1);
    e.threshold = 0.01f;
    e.dilate = dil;
    e.update({id(a), id(b), 100}, {1.f, 0.5f, 0.005f});  // cell 100 stays below the threshold
    size_t n = 0;
    for (int x = 0; x < 8; ++x)
      for (int y = 0; y < 8; ++y)
        for (int z = 0; z < 8; ++z) {
          const int p[3] = {x, y, z};
          auto near = [&](const int* q) {
            return std::abs(x - q[0]) <= dil && std::abs(y - q[1]) <= dil && std::abs(z - q[2]) <= dil;
          };
          const bool want = near(a) || near(b);
          EXPECT_EQ(e.grid.occ[id(p)] != 0, want) << "dilate " << dil << " cell " << x << "," << y << "," << z;
          n += want;
        }
    EXPECT_EQ(n, dil == 0 ? 2u : dil == 1 ? 35u : 125u + 27u - 4u);  // the two 5³ and 3³ boxes share 2·2·1 cells
    EXPECT_EQ(e.value[100], 0.005f);  // dilation changes the binary grid, never the estimate
  }
}
