#pragma once
// A binary occupancy grid over the scene AABB (nerfacc's OccGridEstimator, instant-ngp's
// density bitfield). Samples in empty cells are skipped before they reach any network or
// backend: their σ is taken as 0, which removes them from Eqs. 2–3 exactly. The trainer keeps
// it up to date from the model's own density; the model file stores the final grid, and the
// renderer uses that same grid, so evaluation and rendering skip exactly the same samples.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace spikenerf::nerf {

struct OccupancyGrid {
  int res = 64;                                  // cells per axis
  std::array<float, 3> lo{-1.5f, -1.5f, -1.5f};  // AABB; points outside it are empty
  std::array<float, 3> hi{1.5f, 1.5f, 1.5f};
  std::vector<uint8_t> occ;  // res³ bytes (0/1), index (ix·res + iy)·res + iz

  OccupancyGrid() = default;
  OccupancyGrid(int res_, std::array<float, 3> lo_, std::array<float, 3> hi_, bool fill = true);

  std::size_t n_cells() const { return static_cast<std::size_t>(res) * res * res; }
  // Cell index of a point, or -1 outside the AABB.
  long cell(const float p[3]) const;
  bool occupied(const float p[3]) const {
    const long c = cell(p);
    return c >= 0 && occ[static_cast<std::size_t>(c)] != 0;
  }
  // Centre-relative point of cell c at fractional offset u in [0,1)³.
  void cell_point(std::size_t c, const float u[3], float p[3]) const;
  double fraction_occupied() const;
};

// Running estimate behind the binary grid (nerfacc: occs = max(occs·decay, new); the binary
// grid is occs > threshold). The trainer owns one; only the binary grid is saved.
struct OccupancyEstimator {
  OccupancyGrid grid;
  std::vector<float> value;  // per cell, running max of σ·δ_ref
  float decay = 0.95f;
  float threshold = 0.01f;   // on σ·δ_ref, nerfacc's occ_thre
  // The binary grid is (value > threshold) dilated by this many cells along each axis (a
  // (2·dilate+1)³ box): cells next to an occupied one stay sampled, so a structure thinner than
  // a cell, which one random point per cell misses most of the time, keeps its neighbourhood in
  // training and can regrow into cells it lost (issue 17, the thin scene). 0: no dilation.
  int dilate = 0;
  std::size_t cursor = 0;         // cells are refreshed in a fixed permuted order, a chunk per update
  std::vector<uint32_t> order;

  explicit OccupancyEstimator(const OccupancyGrid& g, uint64_t seed);
  // The next `n` cells to refresh (wraps around).
  std::vector<uint32_t> next_cells(std::size_t n);
  // Folds a new σ·δ_ref measurement for each cell in `cells` and updates the binary grid.
  void update(const std::vector<uint32_t>& cells, const std::vector<float>& sigma_delta);
  // Rebuilds the whole binary grid from `value` (threshold, then `dilate`).
  void rebuild();
};

}  // namespace spikenerf::nerf
