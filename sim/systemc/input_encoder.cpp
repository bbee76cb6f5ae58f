#include "sim/systemc/input_encoder.hpp"

namespace spikenerf::sim::sc {

InputEncoder::InputEncoder(sc_core::sc_module_name n, Snpu& m) : ClockedModule(n, m.cfg.skip_idle), m_(m) {
  SC_HAS_PROCESS(InputEncoder);
  SC_METHOD(clocked);
  sensitive << clk.pos();
  dont_initialize();
}

// Steps t .. t+n-1 (a window, docs/isa.md "Windows"; n = 1 outside one) into slots 0 .. n-1.
void InputEncoder::encode_all(uint32_t t0, uint32_t n) {
  MachineState& st = m_.st;
  Counters& c = m_.enc_stats;
  const isa::Consts& k = m_.cfg.net->consts;
  const size_t n_in = k.n_inputs;
  uint64_t samples = 0;
  for (size_t p = 0; p < st.active.size(); ++p)
    for (uint32_t w = 0; w < n; ++w) {
    if (!st.active[p]) continue;
    ++samples;
    const uint32_t t = t0 + w;
    const num::Rate* q = st.in.in.data() + p * n_in;
    int8_t* sp = st.sin.data() + st.slot_sample(w, p) * n_in;
    uint64_t fired = 0;
    if (k.coding == isa::Coding::POISSON) {
      const uint32_t sid = st.in.sample_id[p];
      for (size_t i = 0; i < n_in; ++i) {
        sp[i] = static_cast<int8_t>(num::poisson_spike(k.seed, sid, static_cast<uint32_t>(i), t, q[i]));
        fired += sp[i] != 0;
      }
      c.rng_calls += n_in;
    } else {
      uint32_t* e = st.enc.data() + p * n_in;
      for (size_t i = 0; i < n_in; ++i) {
        sp[i] = static_cast<int8_t>(num::deterministic_spike(e[i], q[i]));
        fired += sp[i] != 0;
      }
    }
    c.input_spikes += fired;
    c.sample_steps += 1;
    st.t_act[p] = static_cast<uint16_t>(t);
  }
  const uint64_t K = enc_cycles(n_in, m_.cfg.tm) * samples;
  left_ = K - 1;
}

void InputEncoder::step() {
  const bool skip = m_.cfg.skip_idle;
  if (!busy_) {
    if (go.read() == seq_) {
      if (skip) sleep_on(go.value_changed_event());
      return;
    }
    seq_ = go.read();
    encode_all(cmd_t.read(), cmd_n.read());
    busy_ = true;
    m_.units.encoder += skip ? left_ + 1 : 1;
  } else if (skip) {
    left_ = 0;
  } else {
    --left_;
    m_.units.encoder += 1;
  }
  if (left_ == 0) {
    done.write(seq_);  // this edge starts the last busy cycle
    busy_ = false;
    return;
  }
  if (skip) sleep_cycles(left_);
}

}  // namespace spikenerf::sim::sc
