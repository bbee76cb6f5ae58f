#include "workloads/nerf/occupancy.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace spikenerf::nerf {

OccupancyGrid::OccupancyGrid(int res_, std::array<float, 3> lo_, std::array<float, 3> hi_, bool fill)
    : res(res_), lo(lo_), hi(hi_) {
  if (res < 1 || res > 512) fail("occupancy grid: res {} out of range [1, 512]", res);
  for (int a = 0; a < 3; ++a)
    if (!(hi[a] > lo[a])) fail("occupancy grid: empty AABB on axis {} ({} .. {})", a, lo[a], hi[a]);
  occ.assign(n_cells(), fill ? 1 : 0);
}

long OccupancyGrid::cell(const float p[3]) const {
  long idx[3];
  for (int a = 0; a < 3; ++a) {
    const float u = (p[a] - lo[a]) / (hi[a] - lo[a]);
    if (!(u >= 0.f && u < 1.f)) return -1;  // also rejects NaN
    idx[a] = std::min<long>(static_cast<long>(u * res), res - 1);
  }
  return (idx[0] * res + idx[1]) * res + idx[2];
}

void OccupancyGrid::cell_point(size_t c, const float u[3], float p[3]) const {
  const size_t r = static_cast<size_t>(res);
  const size_t idx[3] = {c / (r * r), (c / r) % r, c % r};
  for (int a = 0; a < 3; ++a)
    p[a] = lo[a] + (hi[a] - lo[a]) * (static_cast<float>(idx[a]) + u[a]) / static_cast<float>(res);
}

double OccupancyGrid::fraction_occupied() const {
  if (occ.empty()) return 0.0;
  size_t n = 0;
  for (auto v : occ) n += v != 0;
  return static_cast<double>(n) / static_cast<double>(occ.size());
}

OccupancyEstimator::OccupancyEstimator(const OccupancyGrid& g, uint64_t seed) : grid(g) {
  value.assign(grid.n_cells(), 0.f);
  order.resize(grid.n_cells());
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
}

std::vector<uint32_t> OccupancyEstimator::next_cells(size_t n) {
  std::vector<uint32_t> out;
  n = std::min(n, order.size());
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    out.push_back(order[cursor]);
    cursor = (cursor + 1) % order.size();
  }
  return out;
}

void OccupancyEstimator::update(const std::vector<uint32_t>& cells, const std::vector<float>& sd) {
  if (cells.size() != sd.size()) fail("occupancy update: {} cells but {} values", cells.size(), sd.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    float& v = value[cells[i]];
    v = std::max(v * decay, std::isfinite(sd[i]) ? sd[i] : 1e30f);
    grid.occ[cells[i]] = v > threshold ? 1 : 0;
  }
  if (dilate > 0) rebuild();
}

void OccupancyEstimator::rebuild() {
  if (dilate < 0) fail("occupancy grid: dilate {} (expected >= 0)", dilate);
  const size_t r = static_cast<size_t>(grid.res);
  std::vector<uint8_t> a(grid.n_cells()), b(grid.n_cells());
  for (size_t c = 0; c < a.size(); ++c) a[c] = value[c] > threshold ? 1 : 0;
  // Separable box dilation: a running max along x, then y, then z.
  const size_t stride[3] = {r * r, r, 1};
  const long d = dilate;
  for (int axis = 0; axis < 3; ++axis) {
    const size_t s = stride[axis];
    for (size_t c = 0; c < a.size(); ++c) {
      const long i = static_cast<long>((c / s) % r);
      const long lo = std::max(0L, i - d), hi = std::min(static_cast<long>(r) - 1, i + d);
      uint8_t v = 0;
      for (long j = lo; j <= hi && !v; ++j) v = a[static_cast<size_t>(static_cast<long>(c) + (j - i) * static_cast<long>(s))];
      b[c] = v;
    }
    std::swap(a, b);
  }
  grid.occ = std::move(a);
}

}  // namespace spikenerf::nerf
