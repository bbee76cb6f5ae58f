#pragma once
// Each subcommand lives in its own cli/cmd_<name>.cpp and registers itself here with a
// static Registrar. The files are compiled straight into the executable (not a static
// library), so no registrar is dropped by the linker.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace spikenerf::cli {

// `setup` adds the subcommand's options to `sub` and returns the function that runs it
// (returning the process exit code). Errors are thrown as spikenerf::Error.
using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App& sub)>;

struct Command {
  std::string name;
  std::string help;
  Setup setup;
};

std::vector<Command>& commands();

struct Registrar {
  Registrar(std::string name, std::string help, Setup setup) {
    commands().push_back({std::move(name), std::move(help), std::move(setup)});
  }
};

}  // namespace spikenerf::cli
