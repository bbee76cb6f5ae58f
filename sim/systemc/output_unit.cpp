#include "sim/systemc/output_unit.hpp"

namespace spikenerf::sim::sc {

OutputUnit::OutputUnit(sc_core::sc_module_name n, Snpu& m) : ClockedModule(n, m.cfg.skip_idle), m_(m) {
  SC_HAS_PROCESS(OutputUnit);
  SC_METHOD(clocked);
  sensitive << clk.pos();
  dont_initialize();
}

void OutputUnit::step() {
  if (halt.read() == run_) {
    if (m_.cfg.skip_idle) sleep_on(halt.value_changed_event());
    return;
  }
  run_ = halt.read();
  const MachineState& st = m_.st;
  const size_t P = st.active.size();
  m_.out_acc.resize(P * 4);
  for (size_t p = 0; p < P; ++p)
    for (int k = 0; k < 4; ++k) {
      const uint32_t l = m_.out_layer[k];
      m_.out_acc[p * 4 + static_cast<size_t>(k)] = st.acc[l][p * m_.cfg.net->layers[l].n_out + m_.out_neuron[k]];
    }
  m_.out_t = st.t_act;
  m_.halted = true;
  sc_core::sc_pause();
}

}  // namespace spikenerf::sim::sc
