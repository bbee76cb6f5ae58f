// `spikenerf bench sweep`: a 24-point sweep (tiny model, spheres 32x32, golden, T x coding x
// weight bits on a crop) run with --jobs 1 (the baseline) and then with --jobs N (default 2) in
// the same run, each from an empty folder; prints both wall times, their ratio, the CPU time of
// each (the point processes' and this process's), and whether the two result files agree point
// by point on every deterministic key (reports::compare_results). Exit 1 if they do not. The
// baseline beside it: the throughput N spinning processes get against 1 in the same run, i.e.
// the parallel speedup the (shared) machine offers at that moment.
#include <fmt/core.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include "spikenerf_paths.hpp"

#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/bench_common.hpp"
#include "cli/bench_registry.hpp"
#include "reports/src/sweep.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/scenes/scene.hpp"

namespace spikenerf::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double cpu_s() {
  double t = 0;
  for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    ::getrusage(who, &u);
    t += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return t;
}

// Iterations per second of a spin loop summed over `procs` child processes running for
// `seconds`: what the machine gives this many workers right now (load from others included).
double spin_rate(int procs, double seconds) {
  std::vector<int> fds;
  std::vector<pid_t> kids;
  for (int p = 0; p < procs; ++p) {
    int fd[2];
    if (::pipe(fd) != 0) fail("bench sweep: pipe failed");
    const pid_t pid = ::fork();
    if (pid < 0) fail("bench sweep: fork failed");
    if (pid == 0) {
      ::close(fd[0]);
      volatile uint64_t x = 0;
      uint64_t n = 0;
      const auto t0 = std::chrono::steady_clock::now();
      while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
        for (int i = 0; i < 100000; ++i) x = x + static_cast<uint64_t>(i);
        ++n;
      }
      const double rate = static_cast<double>(n) / seconds;
      if (::write(fd[1], &rate, sizeof rate) != static_cast<ssize_t>(sizeof rate)) _exit(1);
      _exit(0);
    }
    ::close(fd[1]);
    fds.push_back(fd[0]);
    kids.push_back(pid);
  }
  double total = 0;
  for (size_t i = 0; i < kids.size(); ++i) {
    double r = 0;
    if (::read(fds[i], &r, sizeof r) == static_cast<ssize_t>(sizeof r)) total += r;
    ::close(fds[i]);
    int st = 0;
    ::waitpid(kids[i], &st, 0);
  }
  return total;
}

struct Run {
  double wall_s = 0, cpu_s = 0;
  size_t ran = 0, failed = 0;
};

Run run_once(const reports::SweepSpec& spec, const std::string& out) {
  const auto points = reports::expand(spec);
  const double c0 = cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  const auto st =
      reports::run_sweep(spec, points, out, reports::process_runner(spec, reports::this_executable(), out), true);
  Run r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = cpu_s() - c0;
  r.ran = st.ran;
  r.failed = st.failed;
  return r;
}

int run(const BenchArgs& args) {
  const BenchOptions o("sweep", args.extra);
  const int jobs = o.get_int("jobs", 2);
  const std::string model = o.get("model", std::string(SPIKENERF_SOURCE_DIR) + "/workloads/models/tiny.safetensors");
  const std::string crop = o.get("crop", "8,8,16,16");
  if (jobs < 2) fail("bench sweep: --set jobs={} must be >= 2 (1 is the baseline)", jobs);
  const fs::path dir = fs::temp_directory_path() / fmt::format("spikenerf_bench_sweep_{}", ::getpid());
  fs::remove_all(dir);
  dataset::DatasetSpec ds;
  ds.res = 32;
  ds.n_train = 8;
  ds.n_val = 1;
  ds.n_test = 1;
  dataset::write_dataset(*scenes::make_scene("spheres"), (dir / "data").string(), ds);
  const std::string yaml = fmt::format(
      "name: bench_sweep\nscenes:\n  - {{name: spheres32, data: {}, ann: {}}}\nsplit: test\nviews: \"0\"\n"
      "crop: \"{}\"\nT: [8, 16, 32, 64, 128, 256]\ncoding: [poisson, deterministic]\nweight_bits: [8, 16]\n"
      "backend: [golden]\n",
      (dir / "data").string(), model, crop);
  reports::SweepSpec spec = reports::parse_sweep_spec(yaml, "bench_sweep", "");
  const size_t n = reports::expand(spec).size();
  // The same-run baseline: how much more a second (third, ...) worker gets from this machine.
  const double spin1 = spin_rate(1, args.seconds), spinN = spin_rate(jobs, args.seconds);
  spec.jobs = 1;
  const Run base = run_once(spec, (dir / "jobs1").string());
  spec.jobs = jobs;
  const Run par = run_once(spec, (dir / fmt::format("jobs{}", jobs)).string());
  const reports::Comparison cmp =
      reports::compare_results((dir / "jobs1").string(), (dir / fmt::format("jobs{}", jobs)).string());
  const bool same = cmp.same() && cmp.points == n;
  fs::remove_all(dir);

  fmt::print("bench sweep: {} points (golden, tiny model, crop {}), {} hardware threads\n", n, crop,
             std::thread::hardware_concurrency());
  fmt::print("  baseline: {} spinning processes get {:.2f}x the throughput of 1 (ideal {}; lower = machine busy)\n",
             jobs, spinN / spin1, jobs);
  fmt::print("  --jobs 1  {:>8.2f} s wall  {:>8.2f} s CPU  ({} ran, {} failed)\n", base.wall_s, base.cpu_s, base.ran,
             base.failed);
  fmt::print("  --jobs {}  {:>8.2f} s wall  {:>8.2f} s CPU  ({} ran, {} failed)\n", jobs, par.wall_s, par.cpu_s,
             par.ran, par.failed);
  fmt::print(
      "  wall ratio jobs{}/jobs1 = {:.3f}, CPU ratio {:.3f}; results {} ({} points, {} values compared, {} differ)\n", jobs,
      par.wall_s / base.wall_s, par.cpu_s / base.cpu_s, same ? "identical on every deterministic key" : "DIFFER",
      cmp.points, cmp.values, cmp.differ.size());
  if (!args.out_json.empty())
    write_file_atomic(args.out_json, json{{"schema", "spikenerf.bench.sweep/1"},
                                          {"points", n},
                                          {"jobs", jobs},
                                          {"jobs1_wall_s", base.wall_s},
                                          {"jobs1_cpu_s", base.cpu_s},
                                          {"jobsN_wall_s", par.wall_s},
                                          {"jobsN_cpu_s", par.cpu_s},
                                          {"wall_ratio", par.wall_s / base.wall_s},
                                          {"spin_speedup", spinN / spin1},
                                          {"identical", same}}
                                             .dump(2) +
                                         "\n");
  return same && !base.failed && !par.failed ? 0 : 1;
}

BenchRegistrar reg("sweep", "a 24-point sweep with --jobs N (default 2) vs --jobs 1 in the same run; identical results",
                   run);

}  // namespace
}  // namespace spikenerf::cli
