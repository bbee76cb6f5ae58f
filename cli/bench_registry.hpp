#pragma once
// `spikenerf bench NAME`: each benchmark lives in cli/bench_<name>.cpp and registers itself.
// A benchmark prints its measurement next to a baseline measured in the same run (the
// machine's own peak from a simple kernel, another backend, or the ANN) and returns 0.
#include <functional>
#include <string>
#include <vector>

namespace spikenerf::cli {

struct BenchArgs {
  double seconds = 2.0;   // rough time budget per measurement
  std::string out_json;   // optional: write the numbers as JSON here
  std::vector<std::string> extra;  // KEY=VALUE options, benchmark-specific
};

struct Bench {
  std::string name;
  std::string help;
  std::function<int(const BenchArgs&)> run;
};

std::vector<Bench>& benches();

struct BenchRegistrar {
  BenchRegistrar(std::string name, std::string help, std::function<int(const BenchArgs&)> run) {
    benches().push_back({std::move(name), std::move(help), std::move(run)});
  }
};

}  // namespace spikenerf::cli
