#pragma once
// The SNPU: one clock (ClockGen, 1 ns = one cycle), the controller, host DMA, input encoder,
// kMaxCores neuron cores with their spike FIFOs, the router, the ETS unit and the output unit,
// bound port to signal by name. SystemC 2.3 elaborates once per process, so the top is built
// once (snpu_top()) and every run re-arms it: the backend writes the run's configuration and
// a new `run_seq`, calls sc_start(), and the output unit calls sc_pause() after HALT.
#include "sim/systemc/clock_gen.hpp"
#include "sim/systemc/controller.hpp"
#include "sim/systemc/ets_unit.hpp"
#include "sim/systemc/host_dma.hpp"
#include "sim/systemc/input_encoder.hpp"
#include "sim/systemc/machine.hpp"
#include "sim/systemc/neuron_core.hpp"
#include "sim/systemc/output_unit.hpp"
#include "sim/systemc/spike_router.hpp"

#include <systemc>

#include <memory>
#include <string>
#include <vector>

namespace spikenerf::sim::sc {

class SnpuTop : public sc_core::sc_module {
 public:
  explicit SnpuTop(sc_core::sc_module_name n, const std::string& vcd_path = "");
  ~SnpuTop() override;

  Snpu m;
  sc_core::sc_signal<bool> clk{"clk"};
  sc_core::sc_signal<uint32_t> run_seq{"run_seq"}, dma_done{"dma_done"};
  sc_core::sc_signal<uint32_t> enc_go{"enc_go"}, enc_done{"enc_done"}, layer_go{"layer_go"};
  sc_core::sc_signal<uint32_t> ets_go{"ets_go"}, ets_done{"ets_done"}, halt{"halt"};
  sc_core::sc_signal<uint32_t> cmd_a{"cmd_a"}, cmd_b{"cmd_b"}, cmd_t{"cmd_t"}, pc{"pc"};
  sc_core::sc_signal<uint32_t> cmd_n{"cmd_n"}, cmd_batch{"cmd_batch"};
  sc_core::sc_vector<sc_core::sc_signal<uint64_t>> fin{"fin", kMaxCores};
  std::vector<SpikeFifo> fifos = std::vector<SpikeFifo>(kMaxCores);
  std::vector<SpikeLink> links = std::vector<SpikeLink>(kMaxCores);

  ClockGen clock{"clock", m.cfg.skip_idle};
  Controller ctrl{"ctrl", m};
  HostDma dma{"dma", m};
  InputEncoder enc{"enc", m};
  std::vector<std::unique_ptr<NeuronCore>> cores;
  SpikeRouter router{"router", m, fifos, links};
  EtsUnit ets{"ets", m};
  OutputUnit out{"out", m};

 private:
  sc_core::sc_trace_file* vcd_ = nullptr;
};

// The process-wide instance; `vcd_path` is honoured only by the call that creates it.
SnpuTop& snpu_top(const std::string& vcd_path = "");

}  // namespace spikenerf::sim::sc
