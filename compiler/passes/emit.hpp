#pragma once
// `emit`: the lowered model becomes the self-contained isa::Program (docs/isa.md): code,
// descriptors, weights, biases and CONSTS per network, and META with everything a backend and
// the host renderer need (T, T_temp, coding, seed, input groups and λ, output map, PE
// settings, near/far, sample counts, background, bound analysis, provenance).
#include "compiler/ir/lowered.hpp"

#include <nlohmann/json.hpp>

namespace spikenerf::passes {

// `provenance` is stored as META "provenance" (keep it free of timestamps: equal inputs give
// byte-identical programs).
isa::Program emit(const ir::LoweredModel& m, const nlohmann::json& provenance = nlohmann::json::object());

}  // namespace spikenerf::passes
