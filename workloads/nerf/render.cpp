#include "workloads/nerf/render.hpp"

#include "workloads/io/error.hpp"
#include "workloads/nerf/volrend.hpp"

#include <algorithm>
#include <cmath>

namespace spikenerf::nerf {

void coarse_t(float near, float far, int n, bool stratified, uint64_t seed, uint64_t ray_id, float* t) {
  if (!stratified) return midpoint_t(near, far, n, t);
  float u[4096];
  for (int i = 0; i < n; ++i) u[i] = uniform01(seed, ray_id, static_cast<uint64_t>(i));
  stratified_t(near, far, n, u, t);
}

void fine_t(const float* tc, const float* wc, int nc, int nf, bool stratified, uint64_t seed, uint64_t ray_id,
            float* out) {
  std::copy(tc, tc + nc, out);
  if (nf <= 0) return;
  if (nc < 3) fail("fine sampling needs n_coarse >= 3 (got {})", nc);
  float edges[4096], u[4096];
  for (int i = 0; i + 1 < nc; ++i) edges[i] = 0.5f * (tc[i] + tc[i + 1]);
  const float* uptr = nullptr;
  if (stratified) {
    for (int k = 0; k < nf; ++k) u[k] = uniform01(seed ^ 0x5f1e5eedull, ray_id, static_cast<uint64_t>(k));
    std::sort(u, u + nf);
    uptr = u;
  }
  sample_pdf(edges, wc + 1, nc - 2, nf, uptr, out + nc);
  std::sort(out, out + nc + nf);
}

void append_ray(SampleSet& s, const float o[3], const float d[3], const float* t, int k, float near, float far,
                const OccupancyGrid* grid) {
  float delta[8192];
  if (k > 8192) fail("append_ray: {} samples per ray (at most 8192)", k);
  const float dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  deltas_from_t(t, k, near, far, dn, delta);
  const int r = s.n_rays;
  for (int i = 0; i < k; ++i) {
    if (grid) {
      const float p[3] = {o[0] + t[i] * d[0], o[1] + t[i] * d[1], o[2] + t[i] * d[2]};
      if (!grid->occupied(p)) continue;
    }
    s.ray.push_back(r);
    s.k.push_back(i);
    s.t.push_back(t[i]);
    s.delta.push_back(delta[i]);
  }
  s.n_rays++;
  s.start.push_back(static_cast<int>(s.t.size()));
}

void encode_samples(const SampleSet& s, const float* o, const float* d, const PEConfig& pe, MatrixXf& gx,
                    MatrixXf& gd) {
  const int n = static_cast<int>(s.size());
  gx.resize(n, pe.n_x());
  gd.resize(n, pe.n_d());
  for (int i = 0; i < n; ++i) {
    const int r = s.ray[static_cast<size_t>(i)];
    const float* ro = o + 3 * r;
    const float* rd = d + 3 * r;
    const float t = s.t[static_cast<size_t>(i)];
    const float p[3] = {ro[0] + t * rd[0], ro[1] + t * rd[1], ro[2] + t * rd[2]};
    const float dn = std::sqrt(rd[0] * rd[0] + rd[1] * rd[1] + rd[2] * rd[2]);
    const float u[3] = {rd[0] / dn, rd[1] / dn, rd[2] / dn};
    encode(p, pe.lx, pe.identity, gx.data() + static_cast<size_t>(i) * pe.n_x());
    encode(u, pe.ld, pe.identity, gd.data() + static_cast<size_t>(i) * pe.n_d());
  }
}

void composite_samples(const SampleSet& s, const float* raw, bool white_bkgd, float* rgb, float* w, float* acc) {
  const float bg[3] = {white_bkgd ? 1.f : 0.f, white_bkgd ? 1.f : 0.f, white_bkgd ? 1.f : 0.f};
  std::vector<float> sig, col;
  for (int r = 0; r < s.n_rays; ++r) {
    const int a = s.start[static_cast<size_t>(r)], b = s.start[static_cast<size_t>(r) + 1];
    sig.resize(static_cast<size_t>(b - a));
    col.resize(static_cast<size_t>(b - a) * 3);
    for (int i = a; i < b; ++i) {
      const float* q = raw + static_cast<size_t>(i) * 4;
      sig[static_cast<size_t>(i - a)] = std::max(0.f, q[0]);
      for (int k = 0; k < 3; ++k) col[static_cast<size_t>(i - a) * 3 + k] = 1.f / (1.f + std::exp(-q[1 + k]));
    }
    composite(sig.data(), col.data(), s.delta.data() + a, b - a, bg, rgb + 3 * static_cast<size_t>(r),
              w ? w + a : nullptr, acc ? acc + r : nullptr);
  }
}

NetEval ann_eval(const Model& m) {
  return [&m](int net, const MatrixXf& gx, const MatrixXf& gd) {
    if (net == 1 && !m.fine) fail("render: fine network requested but the model has none");
    return forward(net == 1 ? *m.fine : m.coarse, gx, gd);
  };
}

void render_rays(const Model& m, const float* o, const float* d, int n, float* rgb, const NetEval& eval,
                 RenderStats* stats, int chunk) {
  const OccupancyGrid* grid = m.grid ? &*m.grid : nullptr;
  const int nc = m.n_coarse, nf = m.n_fine;
  std::vector<float> tc(static_cast<size_t>(nc)), tf(static_cast<size_t>(nc + nf)), wdense(static_cast<size_t>(nc));
  SampleSet s;
  MatrixXf gx, gd, raw;
  std::vector<float> w;
  for (int r0 = 0; r0 < n; r0 += chunk) {
    const int nr = std::min(chunk, n - r0);
    const float* oc = o + 3 * static_cast<size_t>(r0);
    const float* dc = d + 3 * static_cast<size_t>(r0);
    s.clear();
    coarse_t(m.near, m.far, nc, false, 0, 0, tc.data());
    for (int r = 0; r < nr; ++r) append_ray(s, oc + 3 * r, dc + 3 * r, tc.data(), nc, m.near, m.far, grid);
    encode_samples(s, oc, dc, m.pe, gx, gd);
    raw = s.size() ? eval(0, gx, gd) : MatrixXf(0, 4);
    w.assign(s.size(), 0.f);
    composite_samples(s, raw.data(), m.white_bkgd, rgb + 3 * static_cast<size_t>(r0), w.data());
    if (stats) {
      stats->rays += static_cast<uint64_t>(nr);
      stats->samples_total += static_cast<uint64_t>(nr) * static_cast<uint64_t>(nc);
      stats->samples_evaluated += s.size();
      stats->macs += s.size() * macs_per_sample(m.coarse);
    }
    if (nf <= 0) continue;
    SampleSet f;
    for (int r = 0; r < nr; ++r) {
      // dense coarse weights (0 for samples the grid dropped)
      std::fill(wdense.begin(), wdense.end(), 0.f);
      for (int i = s.start[static_cast<size_t>(r)]; i < s.start[static_cast<size_t>(r) + 1]; ++i)
        wdense[static_cast<size_t>(s.k[static_cast<size_t>(i)])] = w[static_cast<size_t>(i)];
      fine_t(tc.data(), wdense.data(), nc, nf, false, 0, 0, tf.data());
      append_ray(f, oc + 3 * r, dc + 3 * r, tf.data(), nc + nf, m.near, m.far, grid);
    }
    encode_samples(f, oc, dc, m.pe, gx, gd);
    raw = f.size() ? eval(1, gx, gd) : MatrixXf(0, 4);
    composite_samples(f, raw.data(), m.white_bkgd, rgb + 3 * static_cast<size_t>(r0));
    if (stats) {
      stats->samples_total += static_cast<uint64_t>(nr) * static_cast<uint64_t>(nc + nf);
      stats->samples_evaluated += f.size();
      stats->macs += f.size() * macs_per_sample(*m.fine);
    }
  }
}

}  // namespace spikenerf::nerf
