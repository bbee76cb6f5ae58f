#include "sim/systemc/host_dma.hpp"

namespace spikenerf::sim::sc {

HostDma::HostDma(sc_core::sc_module_name n, Snpu& m) : ClockedModule(n, m.cfg.skip_idle), m_(m) {
  SC_HAS_PROCESS(HostDma);
  SC_METHOD(clocked);
  sensitive << clk.pos();
  dont_initialize();
}

void HostDma::step() {
  if (run_seq.read() == run_) {
    if (m_.cfg.skip_idle) sleep_on(run_seq.value_changed_event());
    return;
  }
  run_ = run_seq.read();
  const FixedBatch& b = *m_.cfg.batch;
  m_.st.in = b;
  const uint64_t P = static_cast<uint64_t>(b.n_samples());
  // In: sample id, δ and the inputs; out: 4 accumulators and t_act (one 32-bit word each).
  m_.units.dma += P * (static_cast<uint64_t>(b.n_inputs) + 2) + P * (4 + 1);
  done.write(run_);
}

}  // namespace spikenerf::sim::sc
