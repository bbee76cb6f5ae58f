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
#include "sim/systemc/timing.hpp"

#include <vector>

namespace spikenerf::sim::sc {

class NeuronCore : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> run_seq{"run_seq"}, go{"go"}, cmd_a{"cmd_a"};
  // LAYER's loop order (1 time_batched), the window's steps and its sample batch.
  sc_core::sc_in<uint32_t> cmd_b{"cmd_b"}, cmd_n{"cmd_n"}, cmd_batch{"cmd_batch"};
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
  void compute(size_t p, uint32_t k);  // the functional layer step of sample p at window slot k
  void compute_tb(size_t i);           // batch i of a time_batched window (docs/architecture.md)
  // psum_ of sample p at slot k over this core's neurons; returns the spikes; marks `rows`.
  uint64_t accumulate(size_t p, uint32_t k, std::vector<uint8_t>* rows);
  // The neuron update of (p, k) from psum_: spikes counted per chunk into `fired` (and their
  // spike-vector ids into `ids` per chunk when they travel through the router).
  void update(size_t p, uint32_t k, uint32_t* fired, std::vector<std::vector<uint32_t>>* ids);
  bool tick_pushes();      // cycle-stepped time_batched step: one cycle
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
  // The steps of this LAYER: (sample, slot) pairs, slot-major, or the non-empty sample batches
  // of a time_batched window (offset and count into batch_samples_).
  struct Item {
    uint32_t p, k;
  };
  std::vector<Item> items_;
  std::vector<uint32_t> batch_samples_;
  bool tb_ = false;
  uint32_t win_n_ = 1;
  size_t n_steps_ = 0;
  size_t i_ = 0;                   // current step
  std::vector<Push> pushes_;       // time_batched: the step's FIFO pushes
  size_t push_i_ = 0;
  uint64_t item_left_ = 0;
  std::vector<uint8_t> rows_;   // rows spiking in the batch's window
  std::vector<uint32_t> grp_;   // per (sample, row): 1 + the last slot group that spiked on it
  uint64_t tb_weight_fetch_ = 0;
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
