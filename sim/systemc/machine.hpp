#pragma once
// What the SNPU modules share: the run's configuration (fixed for one packet) and the contents
// of the on-chip memories (architectural state, docs/isa.md). A module reads and writes only
// the part its hardware owns: a core its neurons' vmem/acc/spikes, the encoder sin/enc, the
// ETS unit the continue mask. Statistics (Counters) are per unit and summed after the run.
#include "arch/src/spec.hpp"
#include "compiler/isa/numerics.hpp"
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "sim/systemc/timing.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::sim::sc {

constexpr uint32_t kMaxCores = 64;  // cores elaborated once per process (SystemC elaborates once)

struct RunConfig {
  const isa::Network* net = nullptr;
  const arch::ArchSpec* arch = nullptr;
  const FixedBatch* batch = nullptr;  // what the host DMA moves in
  Timing tm;
  bool skip_idle = true;
  uint32_t run_id = 0;
};

struct MachineState {
  FixedBatch in;  // input buffer (DMA target)
  std::vector<std::vector<num::Vmem>> v;   // per layer, n_samples × n_out (IF)
  std::vector<std::vector<num::Acc>> acc;  // per layer (OUT)
  // Spike vectors of the steps of the current window (docs/isa.md, "Windows"): slot k is step
  // t + k; one slot without windows. Per layer (IF) slots × n_samples × n_out, and the inputs
  // slots × n_samples × n_inputs. A spike is +1, or −1 of a signed IF layer (docs/isa.md, LAYER).
  std::vector<std::vector<int8_t>> s;
  std::vector<std::vector<uint16_t>> cnt;  // per signed IF layer, n_samples × n_out: the net count
  std::vector<uint32_t> enc;
  std::vector<int8_t> sin;
  std::vector<uint8_t> active;
  std::vector<uint16_t> t_act;
  uint32_t slots = 1;
  size_t samples() const { return active.size(); }
  size_t slot_sample(uint32_t k, size_t p) const { return size_t{k} * samples() + p; }
  // `slots`: the largest window of the program (1 without WIN).
  void clear(const isa::Network& net, int n_samples, uint32_t slots = 1);  // CLR
};
// The largest WIN window of a network's code, 1 without one.
uint32_t window_slots(const isa::Network& net);

// One core's record of one layer step (docs/architecture.md, stalls on the critical core).
struct StepRecord {
  CoreStep step;
};

// Stall and busy cycles by cause and unit (docs/architecture.md); plain fields on the hot path.
struct UnitStats {
  uint64_t weight_fetch = 0, bank_conflict = 0, fifo_full = 0, spike_drain = 0, ets_wait = 0;
  uint64_t controller = 0, encoder = 0, router = 0, ets = 0, dma = 0;
  std::vector<uint64_t> core = std::vector<uint64_t>(kMaxCores, 0);
};

struct Snpu {
  UnitStats units;
  RunConfig cfg;
  MachineState st;
  Counters ctrl_stats, enc_stats, ets_stats, dma_stats;
  std::vector<Counters> core_stats = std::vector<Counters>(kMaxCores);
  std::vector<std::vector<StepRecord>> core_steps = std::vector<std::vector<StepRecord>>(kMaxCores);
  uint64_t cycles = 0;
  uint64_t progress = 0;  // bumped by every instruction issue and core step (watchdog)
  uint32_t where_pc = 0, where_t = 0;  // last issue, for the watchdog's message
  bool halted = false;
  std::string error;  // set by a module when the run cannot continue
  // Output map of the network: (layer, neuron) of σ, r, g, b.
  uint32_t out_layer[4] = {0, 0, 0, 0}, out_neuron[4] = {0, 0, 0, 0};
  // Output unit results.
  std::vector<num::Acc> out_acc;  // n_samples × 4
  std::vector<uint16_t> out_t;
};

}  // namespace spikenerf::sim::sc
