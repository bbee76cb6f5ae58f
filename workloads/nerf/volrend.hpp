#pragma once
// Rendering math as small pure functions (nerfacc's volrend.py): sample positions along a ray,
// interval lengths, inverse-CDF sampling, then transmittance → weights → accumulate, in log
// space (Eqs. 2–3). Templates so the trainer's gradient check can run them in float64.
//
// Conventions (every renderer must follow them to reproduce a model's PSNR):
// - a ray is x(t) = o + t·d with d NOT normalised (nerf-pytorch); near/far are in t;
// - samples of a ray are sorted points t_0 < ... < t_{n-1} in [near, far]; sample i owns the
//   interval between the midpoints to its neighbours, the first starting at near and the last
//   ending at far, and δ_i is that interval's length times |d|. For midpoint samples this is
//   exactly (far-near)/n·|d|;
// - σ = ReLU(raw σ), c = sigmoid(raw rgb); a sample skipped by the occupancy grid has σ = 0
//   and is simply absent from the list.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace spikenerf::nerf {

// Stratified: t_i = near + (i + u_i)·(far-near)/n with u_i in [0,1). Midpoint: u_i = 0.5.
template <typename S>
void stratified_t(S near, S far, int n, const S* u, S* t) {
  const S step = (far - near) / static_cast<S>(n);
  for (int i = 0; i < n; ++i) t[i] = near + (static_cast<S>(i) + u[i]) * step;
}
template <typename S>
void midpoint_t(S near, S far, int n, S* t) {
  const S step = (far - near) / static_cast<S>(n);
  for (int i = 0; i < n; ++i) t[i] = near + (static_cast<S>(i) + S(0.5)) * step;
}

// δ_i of the midpoint partition of [near, far], times |d| (see the conventions above).
// Example: t = {2.5, 3.5, 5}, near 2, far 6, |d| = 1 → δ = {1, 1.25, 1.75}.
template <typename S>
void deltas_from_t(const S* t, int n, S near, S far, S dnorm, S* delta) {
  for (int i = 0; i < n; ++i) {
    const S a = i == 0 ? near : S(0.5) * (t[i - 1] + t[i]);
    const S b = i == n - 1 ? far : S(0.5) * (t[i] + t[i + 1]);
    delta[i] = std::max(S(0), b - a) * dnorm;
  }
}

// nerf-pytorch's sample_pdf: n_bins+1 bin edges, n_bins weights (+1e-5 each, as there), n_out
// samples by inverse CDF. u holds n_out numbers in [0,1]; u == nullptr means the deterministic
// u_k = k/(n_out-1) of evaluation. Output is sorted because u is (sort u if it is random).
// Example: edges {0,1,2}, weights {1,3} (≈ pdf {0.25, 0.75}), n_out 3 det → {0, 1.3333, 2}.
template <typename S>
void sample_pdf(const S* edges, const S* weights, int n_bins, int n_out, const S* u, S* out) {
  constexpr int kMaxBins = 4096;
  S cdf[kMaxBins + 1];
  const int nb = std::min(n_bins, kMaxBins);
  S total = 0;
  for (int i = 0; i < nb; ++i) total += std::max(S(0), weights[i]) + S(1e-5);
  cdf[0] = 0;
  S acc = 0;
  for (int i = 0; i < nb; ++i) {
    acc += std::max(S(0), weights[i]) + S(1e-5);
    cdf[i + 1] = std::min(S(1), acc / total);
  }
  for (int k = 0; k < n_out; ++k) {
    const S uk = u ? u[k] : (n_out == 1 ? S(0.5) : static_cast<S>(k) / static_cast<S>(n_out - 1));
    // searchsorted(cdf, u, right=True)
    const int inds = static_cast<int>(std::upper_bound(cdf, cdf + nb + 1, uk) - cdf);
    const int below = std::max(0, inds - 1);
    const int above = std::min(nb, inds);
    S denom = cdf[above] - cdf[below];
    if (denom < S(1e-5)) denom = 1;
    const S f = (uk - cdf[below]) / denom;
    out[k] = edges[below] + f * (edges[above] - edges[below]);
  }
}

// τ_i = σ_i δ_i, with σ·δ = 0 whenever either is 0 (so σ = ∞ with δ = 0 gives no NaN) and
// NaN σ treated as 0.
template <typename S>
inline S optical_depth(S sigma, S delta) {
  if (!(sigma > 0) || !(delta > 0)) return 0;
  return sigma * delta;
}

// Eqs. 2–3 in log space: log T_i = −Σ_{j<i} τ_j, α_i = −expm1(−τ_i), w_i = α_i·exp(log T_i),
// C = Σ w_i c_i + (1 − Σ w_i)·bg. `w` (n) may be nullptr; `acc` receives Σ w_i.
// Example: σ = {1, ∞}, δ = {ln 2, 1}, c = {red, green}, white bg → w = {0.5, 0.5}, C = (.5,.5,0).
template <typename S>
void composite(const S* sigma, const S* rgb, const S* delta, int n, const S bg[3], S out[3], S* w, S* acc) {
  S logT = 0, wsum = 0;
  S c[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const S tau = optical_depth(sigma[i], delta[i]);
    const S alpha = -std::expm1(-tau);
    const S wi = alpha * std::exp(logT);
    logT -= tau;
    for (int k = 0; k < 3; ++k) c[k] += wi * rgb[3 * i + k];
    wsum += wi;
    if (w) w[i] = wi;
  }
  for (int k = 0; k < 3; ++k) out[k] = c[k] + (S(1) - wsum) * bg[k];
  if (acc) *acc = wsum;
}

// Backward of composite for one ray: given dL/dC, writes dL/dσ_i and dL/dc_i.
// With c' = c − bg, dC/dτ_i = T_{i+1}·c'_i − Σ_{j>i} w_j c'_j, and dτ_i/dσ_i = δ_i.
template <typename S>
void composite_backward(const S* sigma, const S* rgb, const S* delta, int n, const S bg[3], const S dC[3], S* dsigma,
                        S* drgb) {
  // forward pass again for w_i and T_{i+1}; suffix sums from the back.
  S logT = 0;
  S suffix[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const S tau = optical_depth(sigma[i], delta[i]);
    const S wi = -std::expm1(-tau) * std::exp(logT);
    logT -= tau;
    for (int k = 0; k < 3; ++k) {
      suffix[k] += wi * (rgb[3 * i + k] - bg[k]);
      drgb[3 * i + k] = wi * dC[k];
    }
    dsigma[i] = wi;  // stash w_i
  }
  // Walk again: T_{i+1} = exp(log T_{i+1}); suffix holds Σ_{j≥i} w_j c'_j, remove i first.
  logT = 0;
  for (int i = 0; i < n; ++i) {
    const S tau = optical_depth(sigma[i], delta[i]);
    logT -= tau;
    const S wi = dsigma[i];
    S g = 0;
    for (int k = 0; k < 3; ++k) {
      const S ci = rgb[3 * i + k] - bg[k];
      suffix[k] -= wi * ci;
      g += dC[k] * (std::exp(logT) * ci - suffix[k]);
    }
    const bool live = sigma[i] > 0 && delta[i] > 0 && std::isfinite(sigma[i]);
    dsigma[i] = live ? g * delta[i] : S(0);
  }
}

// Counter-based uniform in [0,1): the same (seed, a, b) gives the same number on any thread.
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
inline float uniform01(uint64_t seed, uint64_t a, uint64_t b) {
  const uint64_t h = splitmix64(seed ^ splitmix64(a * 0x100000001b3ull + splitmix64(b)));
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

}  // namespace spikenerf::nerf
