#pragma once
// What the SNN benchmarks (cli/bench_golden.cpp, cli/bench_reference.cpp) share: the KEY=VALUE
// options, the random-init network they measure, its random input batch, and the same-run
// baseline, a plain vectorised add loop in the element type the backend accumulates in.
#include "compiler/ir/snn.hpp"
#include "sim/backend.hpp"
#include "workloads/nerf/model.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace spikenerf::cli {

// `--set KEY=VALUE` options; `bench` names the benchmark in errors.
struct BenchOptions {
  std::map<std::string, std::string> kv;
  BenchOptions(const std::string& bench, const std::vector<std::string>& extra);
  int get_int(const std::string& key, int fallback) const;
  std::string get(const std::string& key, const std::string& fallback) const;
  bool has(const std::string& key) const { return kv.count(key) != 0; }

 private:
  std::string bench_;
};

// Random scene points inside [−1.5, 1.5]^3 and unit directions, encoded as the renderer does.
Eigen::MatrixXd random_encoded_inputs(const nerf::PEConfig& pe, int n, uint32_t seed);

// A random-init network of `preset` (default PE, coarse only), converted at T/T_temp after
// calibration on 4096 random points. `convert_s` receives the conversion time.
ir::SnnModel random_init_snn(const std::string& preset, int T, int t_temp, double* convert_s = nullptr);

// n_samples random encoded samples as rays of `per_ray`, δ = 0.01, sample ids 0..n−1.
sim::SampleBatch random_batch(const nerf::PEConfig& pe, int n_samples, int per_ray, uint32_t seed);

// Adds per second of `z[o] += w[o]` over rows of n elements of type T (double for reference,
// int32 for golden's partial sums), rows drawn in a scrambled order from a 256-row table that
// fits in L2 as a layer's weights do. Runs for about `seconds`. The benchmarks measure it before
// and after the backend and keep the higher value, so load from other processes can only lower
// the fraction they report.
template <typename T>
double add_loop_peak(double seconds, int n);

}  // namespace spikenerf::cli
