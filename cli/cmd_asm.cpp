// `spikenerf asm P.s --arch A --out P2`: assemble the text form into a program file.
// disasm followed by asm reproduces the file byte for byte.
#include "arch/src/spec.hpp"
#include "cli/registry.hpp"
#include "compiler/isa/asm.hpp"
#include "compiler/isa/program_io.hpp"
#include "workloads/io/atomic_file.hpp"

#include <memory>

namespace spikenerf::cli {
namespace {

struct AsmArgs {
  std::string in, arch, out;
};

Registrar reg("asm", "assemble a program from its text form", [](CLI::App& sub) {
  auto a = std::make_shared<AsmArgs>();
  sub.add_option("source", a->in, "assembly text (.s)")->required();
  sub.add_option("--arch", a->arch, "architecture (config name or YAML path); must match .arch when present");
  sub.add_option("--out", a->out, "program file to write")->required();
  return [a]() -> int {
    std::optional<uint64_t> h;
    if (!a->arch.empty()) h = arch::arch_hash(arch::load_arch_named(a->arch));
    isa::save_program(a->out, isa::assemble(read_file(a->in), a->in, h));
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
