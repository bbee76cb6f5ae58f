#include "sim/systemc/machine.hpp"

namespace spikenerf::sim::sc {

void MachineState::clear(const isa::Network& net, int n_samples) {
  const size_t P = static_cast<size_t>(n_samples), L = net.layers.size();
  v.resize(L);
  acc.resize(L);
  s.resize(L);
  for (size_t l = 0; l < L; ++l) {
    const size_t n = net.layers[l].n_out * P;
    if (net.layers[l].kind == isa::LayerKind::IF) {
      v[l].assign(n, 0);
      s[l].assign(n, 0);
      acc[l].clear();
    } else {
      acc[l].assign(n, 0);
      v[l].clear();
      s[l].clear();
    }
  }
  enc.assign(P * net.consts.n_inputs, 0);
  sin.assign(P * net.consts.n_inputs, 0);
  active.assign(P, 1);
  t_act.assign(P, 0);
}

}  // namespace spikenerf::sim::sc
