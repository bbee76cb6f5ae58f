#include "sim/common/quantize_inputs.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace spikenerf::sim {

FixedBatch quantize_inputs(const SampleBatch& b, const isa::Program& p) {
  if (b.net < 0 || static_cast<size_t>(b.net) >= p.nets.size())
    fail("sample batch: net {} but the program has {} network(s)", b.net, p.nets.size());
  const isa::Network& n = p.nets[static_cast<size_t>(b.net)];
  const isa::DirectLayer direct = isa::direct_layer(p, static_cast<size_t>(b.net));
  const uint32_t n_raw = n.consts.n_inputs - direct.n_out;
  if (b.n_inputs != static_cast<int>(n_raw))
    fail("sample batch: {} inputs per sample, program net {} expects {}", b.n_inputs, b.net, n_raw);
  if (b.n_rays < 0 || b.samples_per_ray < 0) fail("sample batch: negative shape {}x{}", b.n_rays, b.samples_per_ray);
  const size_t ns = static_cast<size_t>(b.n_samples());
  if (b.inputs.size() != ns * static_cast<size_t>(b.n_inputs) || b.delta.size() != ns || b.sample_id.size() != ns)
    fail("sample batch: field sizes inputs {} delta {} sample_id {} do not match {} samples x {} inputs",
         b.inputs.size(), b.delta.size(), b.sample_id.size(), ns, b.n_inputs);
  const std::vector<double> lam = isa::input_lambdas(p, static_cast<size_t>(b.net));
  FixedBatch f;
  f.net = b.net;
  f.n_rays = b.n_rays;
  f.samples_per_ray = b.samples_per_ray;
  f.n_inputs = static_cast<int>(n.consts.n_inputs);
  f.in.resize(ns * n.consts.n_inputs);
  f.delta.resize(ns);
  f.sample_id = b.sample_id;
  const size_t ni = n_raw, nf = n.consts.n_inputs;
  for (size_t s = 0; s < ns; ++s) {
    for (size_t i = 0; i < ni; ++i) {
      const double x = b.inputs[s * ni + i];
      if (std::isnan(x)) fail("sample batch: input {} of sample {} is NaN", i, s);
      f.in[s * nf + i] = num::to_rate(x / lam[i]);
    }
    if (direct.n_out) direct_rates(direct, f.in.data() + s * nf, f.in.data() + s * nf + ni);
    if (std::isnan(b.delta[s])) fail("sample batch: delta of sample {} is NaN", s);
    f.delta[s] = num::to_delta(b.delta[s]);
  }
  return f;
}

void direct_rates(const isa::DirectLayer& d, const num::Rate* q, num::Rate* out) {
  const int64_t half = d.F > 0 ? int64_t{1} << (d.F - 1) : 0;
  for (uint32_t o = 0; o < d.n_out; ++o) {
    // |W| ≤ 2^15, |q| < 2^31, fan-in ≤ 2^15: |Σ| ≤ 2^61; |b|·2^31 ≤ 2^61 (isa::direct_layer checks both).
    int64_t acc = static_cast<int64_t>(d.b[o]) * (int64_t{1} << 31);
    uint32_t row = 0;
    for (const auto& [b0, k] : d.src)
      for (uint32_t i = 0; i < k; ++i, ++row)
        acc += static_cast<int64_t>(d.W[static_cast<size_t>(row) * d.n_out + o]) * q[b0 + i];
    out[o] = acc <= 0 ? 0 : static_cast<num::Rate>(std::min<int64_t>((acc + half) >> d.F, num::kRateMax));
  }
}

SampleBatch random_batch(uint64_t seed, const isa::Program& p, int net, int n_rays, int samples_per_ray) {
  if (net < 0 || static_cast<size_t>(net) >= p.nets.size()) fail("random_batch: no network {}", net);
  std::mt19937_64 g(seed ^ 0xD1B54A32D192ED03ull);
  auto real = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); };
  std::vector<double> lam = isa::input_lambdas(p, static_cast<size_t>(net));
  lam.resize(isa::raw_inputs(p, static_cast<size_t>(net)));
  SampleBatch b;
  b.net = net;
  b.n_rays = n_rays;
  b.samples_per_ray = samples_per_ray;
  b.n_inputs = static_cast<int>(lam.size());
  const size_t ns = static_cast<size_t>(n_rays) * static_cast<size_t>(samples_per_ray);
  b.inputs.resize(ns * lam.size());
  for (size_t s = 0; s < ns; ++s)
    for (size_t i = 0; i < lam.size(); ++i) {
      const double u = real(0, 1);
      double x;
      if (u < 0.05) x = 0;
      else if (u < 0.08) x = lam[i];
      else if (u < 0.11) x = -lam[i];
      else if (u < 0.12) x = (u < 0.115 ? 1e9 : -1e9);
      else x = real(-1.2, 1.2) * lam[i];
      b.inputs[s * lam.size() + i] = static_cast<float>(x);
    }
  b.delta.resize(ns);
  for (auto& d : b.delta) {
    const double u = real(0, 1);
    d = static_cast<float>(u < 0.05 ? 0.0 : (u < 0.08 ? 100.0 : real(0, 0.2)));
  }
  b.sample_id.resize(ns);
  const uint32_t base = static_cast<uint32_t>(g());
  for (size_t s = 0; s < ns; ++s) b.sample_id[s] = base + static_cast<uint32_t>(s) * 7919u;
  return b;
}

}  // namespace spikenerf::sim
