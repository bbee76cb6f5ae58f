#include "cli/bench_common.hpp"

#include "compiler/passes/convert.hpp"
#include "workloads/io/error.hpp"

#include <chrono>
#include <cmath>
#include <random>

namespace spikenerf::cli {

using Clock = std::chrono::steady_clock;

BenchOptions::BenchOptions(const std::string& bench, const std::vector<std::string>& extra) : bench_(bench) {
  for (const auto& e : extra) {
    const auto eq = e.find('=');
    if (eq == std::string::npos) fail("bench {}: --set '{}': expected KEY=VALUE", bench_, e);
    kv[e.substr(0, eq)] = e.substr(eq + 1);
  }
}

int BenchOptions::get_int(const std::string& key, int fallback) const {
  const auto it = kv.find(key);
  if (it == kv.end()) return fallback;
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != it->second.size()) fail("bench {}: --set {}={}: expected an integer", bench_, key, it->second);
  return v;
}

std::string BenchOptions::get(const std::string& key, const std::string& fallback) const {
  const auto it = kv.find(key);
  return it == kv.end() ? fallback : it->second;
}

Eigen::MatrixXd random_encoded_inputs(const nerf::PEConfig& pe, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-1.5f, 1.5f);
  Eigen::MatrixXd m(n, pe.n_x() + pe.n_d());
  std::vector<float> gx(static_cast<size_t>(pe.n_x())), gd(static_cast<size_t>(pe.n_d()));
  for (int s = 0; s < n; ++s) {
    float x[3], d[3], nd = 0;
    for (int i = 0; i < 3; ++i) {
      x[i] = U(rng);
      d[i] = U(rng);
      nd += d[i] * d[i];
    }
    for (float& v : d) v /= std::sqrt(nd);
    nerf::encode(x, pe.lx, pe.identity, gx.data());
    nerf::encode(d, pe.ld, pe.identity, gd.data());
    for (int i = 0; i < pe.n_x(); ++i) m(s, i) = gx[static_cast<size_t>(i)];
    for (int i = 0; i < pe.n_d(); ++i) m(s, pe.n_x() + i) = gd[static_cast<size_t>(i)];
  }
  return m;
}

ir::SnnModel random_init_snn(const std::string& preset, int T, int t_temp, double* convert_s) {
  nerf::Model m;
  m.preset = preset;
  m.coarse = nerf::make_network(nerf::preset(preset), m.pe, 600.f, 1);
  passes::ConvertSpec spec;
  spec.T = T;
  spec.t_temp = t_temp;
  const auto t0 = Clock::now();
  ir::SnnModel snn = passes::convert(m, {random_encoded_inputs(m.pe, 4096, 2)}, spec);
  if (convert_s) *convert_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return snn;
}

sim::SampleBatch random_batch(const nerf::PEConfig& pe, int n_samples, int per_ray, uint32_t seed) {
  sim::SampleBatch b;
  b.n_inputs = pe.n_x() + pe.n_d();
  b.samples_per_ray = std::max(1, std::min(per_ray, n_samples));
  b.n_rays = std::max(1, n_samples / b.samples_per_ray);
  const auto x = random_encoded_inputs(pe, b.n_samples(), seed);
  for (int s = 0; s < b.n_samples(); ++s) {
    for (int i = 0; i < b.n_inputs; ++i) b.inputs.push_back(static_cast<float>(x(s, i)));
    b.delta.push_back(0.01f);
    b.sample_id.push_back(static_cast<uint32_t>(s));
  }
  return b;
}

namespace {

template <typename T>
__attribute__((noinline)) void add_rows(T* __restrict z, const T* __restrict w, int rows, int n, const int* order,
                                        int count) {
  for (int k = 0; k < count; ++k) {
    const T* r = w + static_cast<size_t>(order[k % rows]) * n;
    for (int o = 0; o < n; ++o) z[o] += r[o];
  }
}

}  // namespace

template <typename T>
double add_loop_peak(double seconds, int n) {
  const int rows = 256;
  std::vector<T> w(static_cast<size_t>(rows) * n), z(static_cast<size_t>(n), T{0});
  std::mt19937 rng(1);
  // Rows r and r + 128 are negatives of each other and every call walks whole cycles of the
  // table, so the sums stay within ±384 however long this runs (no int32 overflow).
  const size_t half = static_cast<size_t>(rows / 2) * n;
  for (size_t i = 0; i < half; ++i) {
    w[i] = static_cast<T>(static_cast<int>(rng() % 7) - 3);
    w[half + i] = -w[i];
  }
  std::vector<int> order(rows);
  for (int i = 0; i < rows; ++i) order[i] = static_cast<int>((static_cast<uint32_t>(i) * 2654435761u) % rows);
  uint64_t adds = 0;
  const auto t0 = Clock::now();
  double el = 0;
  while (el < seconds || adds == 0) {
    add_rows(z.data(), w.data(), rows, n, order.data(), 4096);
    adds += 4096ull * static_cast<uint64_t>(n);
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  volatile T sink = z[0];
  (void)sink;
  return static_cast<double>(adds) / el;
}

template double add_loop_peak<double>(double, int);
template double add_loop_peak<int32_t>(double, int);

}  // namespace spikenerf::cli
