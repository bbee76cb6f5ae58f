#include "cli/bench_registry.hpp"
#include "cli/registry.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>

#include <algorithm>

namespace spikenerf::cli {

std::vector<Bench>& benches() {
  static std::vector<Bench> b;
  return b;
}

namespace {
Registrar reg("bench", "run a benchmark against a baseline measured in the same run", [](CLI::App& sub) {
  auto name = std::make_shared<std::string>();
  auto args = std::make_shared<BenchArgs>();
  auto list = std::make_shared<bool>(false);
  sub.add_option("name", *name, "benchmark to run (see --list)");
  sub.add_flag("--list", *list, "list the benchmarks");
  sub.add_option("--seconds", args->seconds, "time budget per measurement")->check(CLI::PositiveNumber);
  sub.add_option("--json", args->out_json, "also write the results as JSON");
  sub.add_option("--set", args->extra, "benchmark option KEY=VALUE (repeatable)");
  return [=]() -> int {
    auto& b = benches();
    std::sort(b.begin(), b.end(), [](const Bench& x, const Bench& y) { return x.name < y.name; });
    if (*list || name->empty()) {
      for (const auto& x : b) fmt::print("{:<16} {}\n", x.name, x.help);
      return 0;
    }
    for (const auto& x : b)
      if (x.name == *name) return x.run(*args);
    std::string names;
    for (const auto& x : b) names += (names.empty() ? "" : ", ") + x.name;
    fail("bench: unknown benchmark '{}' (expected one of: {})", *name, names);
  };
});
}  // namespace
}  // namespace spikenerf::cli
