#pragma once
// Neuron core c: owns neurons [c·n_c, c·n_c + m_c) of every layer (docs/architecture.md,
// Mapping), processes them in chunks of N AC lanes against its banked weight SRAM and vmem
// SRAM, and writes its spikes into its spike FIFO. The cores step through the active samples
// of a LAYER in lockstep: each announces on `fin` the step it finished (written on the edge
// that starts its last cycle) and all start the next sample once every core has finished.
#include "sim/systemc/clocked_module.hpp"
#include "sim/systemc/machine.hpp"
#include "sim/systemc/spike_fifo.hpp"

#include <vector>

namespace spikenerf::sim::sc {

class NeuronCore : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> run_seq{"run_seq"}, go{"go"}, cmd_a{"cmd_a"};
  sc_core::sc_vector<sc_core::sc_in<uint64_t>> fin_in{"fin_in", kMaxCores};
  sc_core::sc_out<uint64_t> fin{"fin"};

  NeuronCore(sc_core::sc_module_name n, uint32_t index, Snpu& m, SpikeFifo& fifo);

 private:
  // STEP/BARRIER: cycle-stepped. SK_MAX/SK_NEXT/SK_FIN: idle skipping (see step()).
  enum class State { IDLE, STEP, BARRIER, SK_MAX, SK_NEXT, SK_FIN };
  enum class Phase { CHUNK, TAIL };
  void step() override;
  void begin_step();
  void compute(size_t p);  // the functional layer step of sample p on this core's neurons
  bool tick_cycle();       // cycle-stepped mode: one cycle; true when it is the last one
  bool barrier_open() const;
  const sc_core::sc_event_or_list& fin_any();
  void finish_step();

  uint32_t c_;
  Snpu& m_;
  SpikeFifo& fifo_;
  State state_ = State::IDLE;
  uint32_t seq_ = 0, layer_ = 0;
  bool disabled_ = false;
  std::vector<uint32_t> samples_;  // active samples of this LAYER, packet order
  size_t i_ = 0;                   // current step (index into samples_)
  uint64_t fin_value_ = 0;
  CoreSlice slice_;
  uint64_t n_spk_ = 0;
  std::vector<uint32_t> fired_;    // f_k per chunk
  std::vector<int32_t> psum_;
  CoreStep closed_;                // the closed-form step (docs/architecture.md)
  // Cycle-stepped state.
  Phase phase_ = Phase::CHUNK;
  uint32_t k_ = 0;
  uint64_t cyc_ = 0, hop_ = 0, cycles_ = 0;
  bool pending_write_ = false;
  CoreStep ticked_;
  sc_core::sc_event_or_list fin_events_;
  uint32_t fin_events_cores_ = 0;
};

}  // namespace spikenerf::sim::sc
