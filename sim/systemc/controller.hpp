#pragma once
// Controller/decoder: fetches and issues the ISA in order (docs/isa.md), one issue cycle per
// instruction, and dispatches ENC, LAYER and ETS to their units with a sequence-numbered
// valid (`*_go`) and waits for their done (docs/architecture.md, "Cycle model").
#include "sim/systemc/clocked_module.hpp"
#include "sim/systemc/machine.hpp"

#include <systemc>

namespace spikenerf::sim::sc {

class Controller : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> run_seq{"run_seq"}, dma_done{"dma_done"};
  sc_core::sc_in<uint32_t> enc_done{"enc_done"}, ets_done{"ets_done"};
  sc_core::sc_vector<sc_core::sc_in<uint64_t>> core_fin{"core_fin", kMaxCores};
  sc_core::sc_out<uint32_t> enc_go{"enc_go"}, layer_go{"layer_go"}, ets_go{"ets_go"}, halt{"halt"};
  sc_core::sc_out<uint32_t> cmd_a{"cmd_a"}, cmd_b{"cmd_b"}, cmd_t{"cmd_t"}, pc_o{"pc_o"};
  // The window registers (docs/isa.md, "Windows"): steps of the current window (1 outside one)
  // and its sample batch; LAYER puts its loop order on cmd_b.
  sc_core::sc_out<uint32_t> cmd_n{"cmd_n"}, cmd_batch{"cmd_batch"};

  Controller(sc_core::sc_module_name n, Snpu& m);

 private:
  enum class State { IDLE, WAIT_DMA, RUN, WAIT_ENC, WAIT_LAYER, WAIT_ETS, HALTED };
  void step() override;
  void issue();
  bool layer_done() const;
  void finish_layer();
  uint64_t count_active() const;
  uint64_t count_batches() const;
  void fail_run(const std::string& what);

  Snpu& m_;
  State state_ = State::IDLE;
  uint32_t run_ = 0, seq_ = 0, pc_ = 0, t_ = 1, t_end_ = 0;
  uint64_t start_cycle_ = 0, layer_issue_cycle_ = 0, layer_steps_ = 0, executed_ = 0;
  uint64_t fin_expected_ = 0;
  uint32_t layer_ = 0;
  uint32_t win_ = 1, batch_ = 1;
  bool in_win_ = false;
  sc_core::sc_event_or_list fin_events_;
  uint32_t fin_events_cores_ = 0;
};

}  // namespace spikenerf::sim::sc
