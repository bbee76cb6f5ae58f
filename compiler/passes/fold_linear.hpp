#pragma once
// `fold_linear` (docs/numerics.md, "Conversion"): an activation-free linear layer A whose only
// user is a linear layer B — directly, or through a concat whose only user is B — becomes
// part of B: W' = W_B[:, A]·W_A, b' = W_B[:, A]·b_A + b_B, and B reads A's operand instead.
// Exact in real arithmetic; removes NeRF's feature layer. Returns the number of folds.
#include "compiler/ir/graph.hpp"

namespace spikenerf::passes {

int fold_linear(ir::Graph& g);
// Drops nodes that no head depends on and renumbers the rest (keeps the order).
void remove_dead(ir::Graph& g);

}  // namespace spikenerf::passes
