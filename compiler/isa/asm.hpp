#pragma once
// Text form of a program (docs/isa.md, "Assembly"). disassemble → assemble reproduces the
// Program exactly, so the canonical file bytes round-trip. Grammar: see asm.cpp.
#include "compiler/isa/program.hpp"

#include <optional>
#include <string>

namespace spikenerf::isa {

std::string disassemble(const Program& p);
// `name` prefixes errors ("name:line N: ..."). `arch_hash`, when given, must equal the
// `.arch` directive if there is one, and is used when there is none.
Program assemble(const std::string& text, const std::string& name, std::optional<uint64_t> arch_hash = std::nullopt);

}  // namespace spikenerf::isa
