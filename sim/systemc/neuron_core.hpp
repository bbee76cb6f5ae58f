#pragma once
// Neuron core c: owns neurons [c·n_c, c·n_c + m_c) of every layer (docs/architecture.md,
// Mapping), processes them in chunks of N AC lanes against its banked weight SRAM and vmem
// SRAM, and writes its spikes into its spike FIFO. Cycle-stepped, it moves through the
// structure (weight beats, vmem port, FIFO, its router links) and its spikes reach the layer's
// spike vector only through the router; idle-skipping, it uses the closed form (timing.hpp). The cores step through the active samples
// of a LAYER in lockstep: each announces on `fin` the step it finished (written on the edge
// that starts its last cycle) and all start the next sample once every core has finished.
#include "sim/systemc/clocked_module.hpp"
#include "sim/systemc/machine.hpp"
#include "sim/systemc/spike_fifo.hpp"
#include "sim/systemc/spike_link.hpp"

#include <vector>

namespace spikenerf::sim::sc {

class NeuronCore : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> run_seq{"run_seq"}, go{"go"}, cmd_a{"cmd_a"};
  sc_core::sc_vector<sc_core::sc_in<uint64_t>> fin_in{"fin_in", kMaxCores};
  sc_core::sc_out<uint64_t> fin{"fin"};

  NeuronCore(sc_core::sc_module_name n, uint32_t index, Snpu& m, SpikeFifo& fifo, SpikeLink& link);

 private:
  // STEP/BARRIER: cycle-stepped. SK_MAX/SK_NEXT/SK_FIN: idle skipping (see step()).
  enum class State { IDLE, STEP, BARRIER, SK_MAX, SK_NEXT, SK_FIN };
  // A chunk: FIRST (bias read, first weight beat), FETCH (weight beats, adds), WB (the vmem
  // read-modify-write); TAIL: after the last chunk, until the core's spikes left the router.
  enum class Phase { FIRST, FETCH, WB, TAIL };
  void step() override;
  void begin_step();
  void compute(size_t p);  // the functional layer step of sample p on this core's neurons
  bool tick_cycle();       // cycle-stepped mode: one cycle; true when it is the last one
  void beat();             // one beat of the weight macro for the current spike's row
  bool spikes_gone() const;  // nothing in the FIFO, nothing on the links after this cycle
  bool barrier_open() const;
  const sc_core::sc_event_or_list& fin_any();
  void finish_step();

  uint32_t c_;
  Snpu& m_;
  SpikeFifo& fifo_;
  SpikeLink& link_;
  State state_ = State::IDLE;
  uint32_t seq_ = 0, layer_ = 0;
  bool disabled_ = false;
  std::vector<uint32_t> samples_;  // active samples of this LAYER, packet order
  size_t i_ = 0;                   // current step (index into samples_)
  uint64_t fin_value_ = 0;
  CoreSlice slice_;
  uint64_t n_spk_ = 0;
  std::vector<uint32_t> fired_;    // f_k per chunk
  std::vector<uint32_t> ids_;      // cycle-stepped: the fired neurons, chunk by chunk
  std::vector<int32_t> psum_;
  CoreStep closed_;                // the closed-form step (docs/architecture.md)
  // Cycle-stepped state.
  Phase phase_ = Phase::FIRST;
  uint32_t k_ = 0;
  uint64_t cycles_ = 0, spk_left_ = 0, bits_ = 0;
  size_t id_off_ = 0;
  bool pending_write_ = false, wb_read_ = false;
  CoreStep ticked_;
  sc_core::sc_event_or_list fin_events_;
  uint32_t fin_events_cores_ = 0;
};

}  // namespace spikenerf::sim::sc
