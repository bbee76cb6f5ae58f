#pragma once
// The host renderer (DESIGN.md "Data flow"): rays → ray packets → SampleBatch → any backend
// (sim/backend.hpp) → (σ, rgb) per sample → Eqs. 2–3 → pixels. It knows only the backend
// interface; which backend runs is the caller's choice (cli/cmd_render.cpp).
#include "sim/backend.hpp"
#include "sim/render/progress.hpp"
#include "workloads/nerf/model.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace spikenerf::ir {
struct SnnModel;
}
namespace spikenerf::isa {
struct Program;
}

namespace spikenerf::render {

// What the renderer needs from a model, whichever file it came from.
struct RenderSettings {
  nerf::PEConfig pe;
  double near = 2.0, far = 6.0;
  int n_coarse = 64, n_fine = 0;  // n_fine = 0: coarse only
  bool white_bkgd = true;
  // Eq. 22 MACs per sample of the source ANN, per net ([0] coarse, [1] fine); ops.mac_ann.
  uint64_t macs_per_sample[2] = {0, 0};
  // MACs per sample of a direct input layer (issue 13; 0 without one), per net: the renderer
  // adds them to the SNN backend's counters.mac for every sample it evaluates.
  uint64_t direct_macs_per_sample[2] = {0, 0};
  int n_inputs() const { return pe.n_x() + pe.n_d(); }
  nlohmann::json to_json() const;
};
RenderSettings settings_from_model(const nerf::Model& m);
// The SNN file's `meta` and the program's META carry the same keys (docs/reports.md,
// "Render settings"); `where` names the file in errors.
RenderSettings settings_from_meta(const nlohmann::json& meta, const std::string& where);
RenderSettings settings_from_snn(const ir::SnnModel& m, const std::string& where);
RenderSettings settings_from_program(const isa::Program& p, const std::string& where);

// One camera ray. `view` and `pixel` (y·width + x of the full frame) make the sample ids, so
// results depend on neither the packet layout nor the thread count.
struct RayIn {
  float o[3];
  float d[3];  // unnormalised, as nerf-pytorch: x = o + z·d, γ(d) takes d/|d|
  uint32_t view = 0;
  uint32_t pixel = 0;
};

// One composited ray (Eq. 2 over white or black).
struct Pixel {
  double rgb[3] = {0, 0, 0};
  double depth = 0;  // Σ w_i t_i + (1 − acc)·far: finite; the background sits at far
  double acc = 0;    // Σ w_i
};
// Eqs. 2–3 via nerf::composite (workloads/nerf/volrend.hpp), plus the depth. σ after ReLU,
// rgb3 after the sigmoid, 3 per sample. n = 0 or acc = 0 gives exactly the background.
// Float, as the trainer's evaluation, so an ANN render reproduces the model's stored PSNR.
Pixel composite_ray(const float* sigma, const float* rgb3, const float* t, const float* delta, int n,
                    bool white_bkgd, double far);

// The global sample id: a stable function of (view, pixel, net, sample index along the ray).
uint32_t sample_id(uint32_t view, uint32_t pixel, int net, int k);

struct RenderOptions {
  int threads = 2;
  int packet_rays = 64;                // R rays per packet
  bool early_stop = false;             // early ray termination at the cut τ
  double tau = 9.210340371976184;      // ln 1e4: stop once Σ σδ ≥ τ (T < 1e-4)
  int march_chunk = 16;                // samples per step of the early-stop march
  std::function<bool(const float x[3])> occupied;  // empty: no occupancy grid
  Progress* progress = nullptr;
};

struct RenderStats {
  sim::Counters counters;      // the primary backend, both nets
  sim::Counters per_net[2];
  uint64_t rays = 0;
  uint64_t samples_total = 0;      // samples the sampler generated (Nc + (Nc+Nf) per ray)
  uint64_t samples_evaluated = 0;  // samples that reached the backend
  uint64_t evaluated_net[2] = {0, 0};  // the same per net (coarse, fine)
  uint64_t skipped_occupancy = 0;  // dropped because their cell is empty
  uint64_t skipped_early = 0;      // dropped because their ray had terminated
  uint64_t t_actual_sum = 0;       // Σ actual T over evaluated samples (SNN backends)
  uint64_t batches = 0;
  double backend_s = 0;            // wall time inside the primary backend's run()
  double compare_s = 0;            // wall time inside the compare backend's run()
  uint64_t compared_outputs = 0;   // outputs checked against the compare backend
  uint64_t mismatches = 0;         // differing raw outputs or actual T
  void add(const RenderStats& o);
};

struct RenderOutput {
  std::vector<Pixel> pixels;          // one per ray
  std::vector<Pixel> compare_pixels;  // the compare backend on the same samples (if any)
  RenderStats stats;
};

// `primary` (and `compare`, which may be empty) hold one backend per thread; the thread count is
// primary.size(). Packets are handed out in order, and every packet writes its own pixels.
RenderOutput render_rays(const std::vector<RayIn>& rays, const RenderSettings& s,
                         const std::vector<sim::Backend*>& primary,
                         const std::vector<sim::Backend*>& compare, const RenderOptions& opt);

int n_packets(size_t n_rays, const RenderOptions& opt);


}  // namespace spikenerf::render
