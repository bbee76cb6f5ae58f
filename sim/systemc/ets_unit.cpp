#include "sim/systemc/ets_unit.hpp"

#include <algorithm>

namespace spikenerf::sim::sc {

EtsUnit::EtsUnit(sc_core::sc_module_name n, Snpu& m) : ClockedModule(n, m.cfg.skip_idle), m_(m) {
  SC_HAS_PROCESS(EtsUnit);
  SC_METHOD(clocked);
  sensitive << clk.pos();
  dont_initialize();
}

void EtsUnit::decide(uint32_t l, uint32_t n) {
  MachineState& st = m_.st;
  Counters& c = m_.ets_stats;
  const size_t w = m_.cfg.net->layers[l].n_out;
  const int S = st.in.samples_per_ray;
  const uint64_t tau = m_.cfg.net->consts.tau;
  for (int r = 0; r < st.in.n_rays; ++r) {
    num::LogTransmittance L = 0;
    for (int k = 0; k < S; ++k) {
      const size_t p = static_cast<size_t>(r) * static_cast<size_t>(S) + static_cast<size_t>(k);
      if (!st.active[p]) continue;
      const int64_t sq = std::max<int64_t>(st.acc[l][p * w + n], 0);
      if (sq == 0 || L >= tau) {  // Eq. 21, hardware form
        st.active[p] = 0;
        ++c.ets_stopped;
      } else {
        ++c.ets_continued;
      }
      L = num::logt_add(L, sq, st.in.delta[p]);
    }
  }
  const uint64_t K = ets_cycles(static_cast<uint64_t>(st.in.n_rays), static_cast<uint64_t>(S), m_.cfg.tm);
  m_.units.ets_wait += K;
  left_ = K - 1;
}

void EtsUnit::step() {
  const bool skip = m_.cfg.skip_idle;
  if (!busy_) {
    if (go.read() == seq_) {
      if (skip) sleep_on(go.value_changed_event());
      return;
    }
    seq_ = go.read();
    decide(cmd_a.read(), cmd_b.read());
    busy_ = true;
    m_.units.ets += skip ? left_ + 1 : 1;
  } else if (skip) {
    left_ = 0;
  } else {
    --left_;
    m_.units.ets += 1;
  }
  if (left_ == 0) {
    done.write(seq_);
    busy_ = false;
    return;
  }
  if (skip) sleep_cycles(left_);
}

}  // namespace spikenerf::sim::sc
