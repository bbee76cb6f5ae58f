// `spikenerf sweep --spec reports/sweeps/NAME.yaml --out DIR`: every design point of the spec's
// Cartesian product, one `spikenerf render` process per point, all cores; resumable
// (reports/src/sweep.hpp). `spikenerf report --in DIR` turns DIR/results.jsonl into a report.
#include "cli/registry.hpp"
#include "reports/src/sweep.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <climits>
#include <memory>
#include <string>

namespace spikenerf::cli {
namespace {

std::string self_exe() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) fail("sweep: cannot find the spikenerf binary (/proc/self/exe)");
  return std::string(buf, static_cast<size_t>(n));
}

Registrar reg("sweep", "run a design-space sweep (reports/sweeps/*.yaml); resumable, one JSON line per point", [](CLI::App& sub) {
  auto spec = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto jobs = std::make_shared<int>(-1);
  auto list = std::make_shared<bool>(false);
  auto quiet = std::make_shared<bool>(false);
  sub.add_option("--spec", *spec, "sweep spec (YAML)")->required();
  sub.add_option("--out", *out, "output folder (results.jsonl, work/)")->required();
  sub.add_option("--jobs", *jobs, "parallel points (default: the spec's, 0 = every core)")->check(CLI::Range(0, 1024));
  sub.add_flag("--list", *list, "print the points and exit");
  sub.add_flag("--quiet", *quiet, "no progress bar");
  return [=]() -> int {
    reports::SweepSpec s = reports::load_sweep_spec(*spec);
    if (*jobs >= 0) s.jobs = *jobs;
    const auto points = reports::expand(s);
    if (*list) {
      for (const auto& p : points) fmt::print("{}\n", p.key());
      return 0;
    }
    const auto st = reports::run_sweep(s, points, *out, reports::process_runner(s, self_exe(), *out), !*quiet);
    fmt::print("sweep {}: {} points, {} already done, {} ran, {} failed -> {}/results.jsonl\n", s.name, st.points,
               st.skipped, st.ran, st.failed, *out);
    if (st.failed) fmt::print("  failures: {}/failures.jsonl (re-run the same command to retry them)\n", *out);
    return st.failed ? 1 : 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
