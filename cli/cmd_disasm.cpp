// `spikenerf disasm P`: the assembly text of a program file on stdout (docs/isa.md, Assembly).
#include "cli/registry.hpp"
#include "compiler/isa/asm.hpp"
#include "compiler/isa/program_io.hpp"

#include <fmt/core.h>

#include <memory>

namespace spikenerf::cli {
namespace {

Registrar reg("disasm", "print a program file as assembly (stdout)", [](CLI::App& sub) {
  auto path = std::make_shared<std::string>();
  sub.add_option("program", *path, "program file (.snp)")->required();
  return [path]() -> int {
    fmt::print("{}", isa::disassemble(isa::load_program(*path)));
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
