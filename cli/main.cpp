// The one `spikenerf` binary. Every error reaches here as an exception and leaves as one
// line on stderr with a non-zero exit; nothing aborts with an uncaught exception or signal.
#include "cli/registry.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <exception>
#include <map>
#include <new>

namespace spikenerf::cli {
std::vector<Command>& commands() {
  static std::vector<Command> c;
  return c;
}
}  // namespace spikenerf::cli

int main(int argc, char** argv) {
  using namespace spikenerf;
  CLI::App app{"spikenerf: a codesign toolkit for neuromorphic NeRF hardware"};
  app.set_version_flag("--version", std::string("spikenerf ") + SPIKENERF_VERSION);
  app.require_subcommand(1);
  auto& cmds = cli::commands();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, cli::Runner> runners;
  try {
    for (auto& c : cmds) {
      CLI::App* sub = app.add_subcommand(c.name, c.help);
      runners[sub] = c.setup(*sub);
    }
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    fmt::print(stderr, "spikenerf: error: {}\n", e.what());
    return 2;
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const Error& e) {
    fmt::print(stderr, "spikenerf: error: {}\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "spikenerf: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "spikenerf: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
