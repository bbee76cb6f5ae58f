// `spikenerf bench train`: the trainer's samples/s and achieved GFLOP/s, next to a large Eigen
// float GEMM measured in the same run on the same number of threads, plus the ANN backend's
// inference rate (samples/s) on the same preset.
#include "cli/bench_registry.hpp"
#include "sim/ann/ann_backend.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/scenes/scene.hpp"
#include "workloads/train/trainer.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include <unistd.h>

namespace spikenerf::cli {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::map<std::string, std::string> kv(const std::vector<std::string>& extra) {
  std::map<std::string, std::string> m;
  for (const auto& e : extra) {
    const auto p = e.find('=');
    if (p == std::string::npos) fail("bench train: --set {}: expected KEY=VALUE", e);
    m[e.substr(0, p)] = e.substr(p + 1);
  }
  return m;
}

// GFLOP/s of C = A·B (n×n float, row-major) on `threads` threads, one GEMM per thread.
double gemm_gflops(int n, int threads, double seconds) {
  using M = nerf::MatrixXf;
  std::vector<double> flops(static_cast<size_t>(threads));
  std::vector<std::thread> ts;
  const auto t0 = Clock::now();
  for (int t = 0; t < threads; ++t)
    ts.emplace_back([&, t] {
      M a = M::Random(n, n), b = M::Random(n, n), c(n, n);
      c.noalias() = a * b;  // warm up
      double f = 0;
      const auto s = Clock::now();
      do {
        c.noalias() = a * b;
        f += 2.0 * n * n * static_cast<double>(n);
      } while (since(s) < seconds);
      flops[static_cast<size_t>(t)] = f + c(0, 0) * 0;  // keep c alive
    });
  for (auto& t : ts) t.join();
  double f = 0;
  for (double x : flops) f += x;
  return f / since(t0) / 1e9;
}

int run(const BenchArgs& args) {
  auto o = kv(args.extra);
  const std::string preset = o.count("preset") ? o["preset"] : "small";
  const int threads = o.count("threads") ? std::stoi(o["threads"]) : 2;
  const int batch = o.count("batch_rays") ? std::stoi(o["batch_rays"]) : 1024;
  const int nc = o.count("n_coarse") ? std::stoi(o["n_coarse"]) : 64;
  const int iters = o.count("iters") ? std::stoi(o["iters"]) : 10;

  // A small spheres dataset in a temporary folder (no grid: every sample is real work).
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("spikenerf_bench_train_{}", ::getpid());
  dataset::DatasetSpec ds;
  ds.res = 32;
  ds.n_train = 20;
  ds.n_val = 1;  // the loader rejects an empty split
  ds.n_test = 0;
  dataset::write_dataset(*scenes::make_scene("spheres"), dir.string(), ds);
  const auto data = train::load_train_data(dir.string(), 1, false);
  train::TrainSpec sp;
  sp.preset = preset;
  sp.iters = iters;
  sp.batch_rays = batch;
  sp.n_coarse = nc;
  sp.threads = threads;
  sp.use_grid = false;
  sp.progress = false;
  const auto t0 = Clock::now();
  const auto r = train::train(data, sp);
  const double wall = since(t0);
  std::filesystem::remove_all(dir);
  const double train_sps = static_cast<double>(r.samples) / wall;
  const double train_gflops = r.flops / wall / 1e9;

  const double gemm = gemm_gflops(1024, threads, args.seconds);
  const double gemm1 = gemm_gflops(1024, 1, args.seconds);

  // ANN inference through the backend, one batch of 64k samples per call.
  const nerf::Model& m = r.model;
  sim::AnnBackend ann(m);
  sim::SampleBatch b;
  b.n_rays = 1024;
  b.samples_per_ray = 64;
  b.n_inputs = m.pe.n_x() + m.pe.n_d();
  b.inputs.resize(static_cast<size_t>(b.n_samples()) * static_cast<size_t>(b.n_inputs));
  for (size_t i = 0; i < b.inputs.size(); ++i) b.inputs[i] = static_cast<float>((i * 2654435761u) % 2000) / 1000.f - 1.f;
  std::vector<uint64_t> done(static_cast<size_t>(threads));
  std::vector<std::thread> ts;
  const auto ti = Clock::now();
  for (int t = 0; t < threads; ++t)
    ts.emplace_back([&, t] {
      sim::AnnBackend a(m);
      uint64_t n = 0;
      const auto s = Clock::now();
      do n += a.run(b).counters.samples;
      while (since(s) < args.seconds);
      done[static_cast<size_t>(t)] = n;
    });
  for (auto& t : ts) t.join();
  uint64_t inf = 0;
  for (auto n : done) inf += n;
  const double inf_sps = static_cast<double>(inf) / since(ti);
  const double inf_gflops = inf_sps * 2.0 * static_cast<double>(nerf::macs_per_sample(m.coarse)) / 1e9;

  fmt::print("bench train: preset {} ({} MAC/sample), {} threads, {} rays x {} samples, {} iters\n", preset,
             nerf::macs_per_sample(m.coarse), threads, batch, nc, iters);
  fmt::print("  trainer      {:>12.0f} samples/s  {:>7.2f} GFLOP/s  ({:.1f}% of GEMM on {} threads)\n", train_sps,
             train_gflops, 100.0 * train_gflops / gemm, threads);
  fmt::print("  eigen gemm   1024^3 float           {:>7.2f} GFLOP/s on {} threads, {:.2f} on 1\n", gemm, threads, gemm1);
  fmt::print("  ann backend  {:>12.0f} samples/s  {:>7.2f} GFLOP/s  ({:.1f}% of GEMM)\n", inf_sps, inf_gflops,
             100.0 * inf_gflops / gemm);
  if (!args.out_json.empty()) {
    nlohmann::json j{{"schema", "spikenerf.bench.train/1"},
                     {"preset", preset},
                     {"threads", threads},
                     {"batch_rays", batch},
                     {"n_coarse", nc},
                     {"iters", iters},
                     {"trainer_samples_per_s", train_sps},
                     {"trainer_gflops", train_gflops},
                     {"gemm_gflops", gemm},
                     {"gemm_gflops_1thread", gemm1},
                     {"trainer_fraction_of_gemm", train_gflops / gemm},
                     {"ann_samples_per_s", inf_sps},
                     {"ann_gflops", inf_gflops}};
    write_file_atomic(args.out_json, j.dump(2) + "\n");
  }
  return 0;
}

BenchRegistrar reg("train", "trainer samples/s and GFLOP/s vs a large Eigen GEMM; ANN inference samples/s", run);

}  // namespace
}  // namespace spikenerf::cli
