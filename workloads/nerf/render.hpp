#pragma once
// Turning rays into samples and samples into pixels for a NeRF model, the way evaluation does
// it. The trainer's evaluation, the ANN backend tests and the host renderer (sim/render) all
// go through these functions, so a model's stored PSNR is reproducible exactly.
//
// Evaluation procedure (what `psnr_val` in a model file means):
//   1. coarse: n_coarse midpoint samples in [near, far] (volrend.hpp conventions);
//   2. each sample whose position is outside the AABB or in an empty cell of the model's
//      occupancy grid is dropped (σ = 0) before it reaches the network;
//   3. σ = ReLU, c = sigmoid; log-space compositing over white (model.white_bkgd);
//   4. if n_fine > 0: fine samples by deterministic sample_pdf over the coarse midpoints'
//      midpoint edges and coarse weights[1:-1] (nerf-pytorch), merged and sorted with the
//      coarse t values, δ from the merged points, grid filter again, fine network, composite;
//   5. PSNR per view against the dataset's RGB (composited over white), float, no clamping or
//      8-bit rounding (io/image.hpp psnr), then the mean over views.
#include "workloads/nerf/model.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace spikenerf::nerf {

// Samples of many rays, packed (nerfacc): ray r owns [start[r], start[r+1]).
struct SampleSet {
  int n_rays = 0;
  std::vector<int> start{0};
  std::vector<int> ray;       // ray index per sample
  std::vector<int> k;         // index among its ray's t values before the grid dropped any
  std::vector<float> t;       // depth per sample
  std::vector<float> delta;   // δ per sample (already × |d|)
  size_t size() const { return t.size(); }
  void clear() {
    n_rays = 0;
    start.assign(1, 0);
    ray.clear();
    k.clear();
    t.clear();
    delta.clear();
  }
};

// Coarse t values of one ray: midpoints, or stratified with counter-based jitter (seed, ray_id).
void coarse_t(float near, float far, int n, bool stratified, uint64_t seed, uint64_t ray_id, float* t);
// Merged coarse + fine t values (nc + nf, sorted) of one ray from its coarse t and weights.
void fine_t(const float* tc, const float* wc, int nc, int nf, bool stratified, uint64_t seed, uint64_t ray_id,
            float* out);

// Appends the samples of one ray (k sorted t values) to `s`: computes δ over all k points,
// then drops those outside the grid's occupied cells (grid may be nullptr: keep all).
void append_ray(SampleSet& s, const float o[3], const float d[3], const float* t, int k, float near, float far,
                const OccupancyGrid* grid);

// Encoded network inputs of every sample: gx = γ(o + t d), gd = γ(d / |d|).
void encode_samples(const SampleSet& s, const float* o, const float* d, const PEConfig& pe, MatrixXf& gx,
                    MatrixXf& gd);

// Composites raw outputs (n × 4: σ pre-ReLU, rgb pre-sigmoid) per ray. rgb: n_rays × 3;
// w (optional): per-sample weights; acc (optional): per-ray Σ w.
void composite_samples(const SampleSet& s, const float* raw, bool white_bkgd, float* rgb, float* w = nullptr,
                       float* acc = nullptr);

// Evaluates raw outputs for one network (0 coarse, 1 fine) on encoded inputs.
using NetEval = std::function<MatrixXf(int net, const MatrixXf& gx, const MatrixXf& gd)>;
NetEval ann_eval(const Model& m);

struct RenderStats {
  uint64_t rays = 0;
  uint64_t samples_total = 0;      // samples before the grid (n_coarse [+ n_coarse + n_fine] per ray)
  uint64_t samples_evaluated = 0;  // samples that reached a network
  uint64_t macs = 0;               // Eq. 22 × evaluated samples
};

// Renders rays (o, d flat xyz) with the evaluation procedure above; rgb: n × 3.
// Works in chunks of `chunk` rays.
void render_rays(const Model& m, const float* o, const float* d, int n, float* rgb, const NetEval& eval,
                 RenderStats* stats = nullptr, int chunk = 4096);

}  // namespace spikenerf::nerf
