#include "sim/systemc/machine.hpp"

#include <algorithm>

namespace spikenerf::sim::sc {

uint32_t window_slots(const isa::Network& net) {
  uint32_t w = 1;
  for (const auto& in : net.code)
    if (in.op == isa::Op::WIN) w = std::max(w, in.a);
  return w;
}

void MachineState::clear(const isa::Network& net, int n_samples, uint32_t n_slots) {
  const size_t P = static_cast<size_t>(n_samples), L = net.layers.size();
  slots = std::max<uint32_t>(n_slots, 1);
  v.resize(L);
  acc.resize(L);
  s.resize(L);
  cnt.resize(L);
  for (size_t l = 0; l < L; ++l) {
    const size_t n = net.layers[l].n_out * P;
    if (net.layers[l].kind == isa::LayerKind::IF) {
      v[l].assign(n, 0);
      s[l].assign(n * slots, 0);
      cnt[l].assign(net.layers[l].sgn ? n : 0, 0);
      acc[l].clear();
    } else {
      acc[l].assign(n, 0);
      v[l].clear();
      s[l].clear();
      cnt[l].clear();
    }
  }
  enc.assign(P * net.consts.n_inputs, 0);
  sin.assign(P * net.consts.n_inputs * slots, 0);
  active.assign(P, 1);
  t_act.assign(P, 0);
}

}  // namespace spikenerf::sim::sc
