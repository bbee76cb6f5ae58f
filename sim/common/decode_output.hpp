#pragma once
// The host's reading of an OUT neuron (docs/isa.md, Outputs), shared by every fixed-point
// backend: golden, systemc and rtl each decode their own accumulators with it, so none of the
// checkers borrows it from the checked model.
#include "compiler/isa/numerics.hpp"

#include <cstdint>

namespace spikenerf::sim {

// Decoded output of one OUT neuron: acc / (t_act · 2^F); 0 if t_act = 0.
double decode_output(num::Acc acc, uint16_t t_act, uint32_t thr_exp);

}  // namespace spikenerf::sim
