#pragma once
// Render-time overrides of an SNN's run parameters (`--T`, `--t-temp`, `--coding`, `--seed`).
// For a compiled program they apply only where the ISA allows it (docs/isa.md): the seed and
// the coding are CONSTS fields, and T is the end of the last SETT. T_temp is compiled into the
// ETS cut (CONSTS tau = round(τ·T_temp·2^F·2^12)) and the phase split, so changing it is
// rejected with the compile command that would.
#include "compiler/isa/program.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace spikenerf::render {

struct SnnOverrides {
  std::optional<int> T, t_temp;
  std::optional<std::string> coding;  // "poisson" or "deterministic"
  std::optional<uint32_t> seed;
};

void apply_overrides(isa::Program& p, const SnnOverrides& o, const std::string& where);

}  // namespace spikenerf::render
