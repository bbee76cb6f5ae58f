#pragma once
// Dataflow-level energy estimate (issue 14; SystemC and the RTL execute time_batched and their
// counters equal these counts for batches within one hardware packet): from golden's spike
// events it counts, per memory level and register file,
// what a layer step costs under
//  - `event` (today's SNPU loop order: per sample, per step, per spike a weight-row chunk read),
//  - `time_batched` (window W, sample batch B): a layer runs W steps × B samples at a time; a
//    core keeps one weight-row chunk in the lane registers while every (step, sample) of the
//    window that spiked on that row adds it into its psum register (W·B psums per lane), so a
//    weight word is read once per (row, window, batch) in which the row spiked at all; the
//    membrane potentials stay in lane registers (B per lane) across the window and go to the
//    vmem SRAM once per (neuron, sample, window); biases are read once per (window, batch).
// The counts feed the same pricing as the backends' counters (energy_arch, snn_price). The
// `event` counts must equal the counters the backends measure, and the `time_batched` counts
// those golden and systemc measure on the program rescheduled with WIN W, B (docs/isa.md,
// "Windows"; tests/sim_systemc, tests/sim_golden/test_dataflow_property.cpp). The cycle
// estimate stays an estimate; systemc's cycles are the measurement.
#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"
#include "sim/common/energy_arch.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <mutex>
#include <vector>

namespace spikenerf::sim {

// One packet's spike trace, filled by golden during its run: per layer, per sample, per source
// row (the layer's source segments concatenated, in order) a bitset over steps of the non-zero
// spikes, and per layer and sample the steps the layer ran.
class SpikeTrace {
 public:
  void reset(const isa::Network& net, int n_samples, uint32_t t_max);
  void ran(int p, uint32_t l, uint32_t t) { set(ran_[l], static_cast<size_t>(p), t); }
  void spike(int p, uint32_t l, uint32_t row, uint32_t t) {
    set(bits_[l], static_cast<size_t>(p) * rows_[l] + row, t);
  }
  void boundary(uint32_t t) { boundaries_.push_back(t); }  // an ETS after step t

  int n_samples() const { return n_samples_; }
  uint32_t words() const { return words_; }
  uint32_t rows(uint32_t l) const { return rows_[l]; }
  const uint64_t* row_bits(uint32_t l, int p, uint32_t row) const {
    return bits_[l].data() + (static_cast<size_t>(p) * rows_[l] + row) * words_;
  }
  const uint64_t* ran_bits(uint32_t l, int p) const { return ran_[l].data() + static_cast<size_t>(p) * words_; }
  const std::vector<uint32_t>& boundaries() const { return boundaries_; }
  uint32_t t_max() const { return t_max_; }

 private:
  void set(std::vector<uint64_t>& v, size_t idx, uint32_t t) { v[idx * words_ + t / 64] |= uint64_t{1} << (t % 64); }
  int n_samples_ = 0;
  uint32_t words_ = 0, t_max_ = 0;
  std::vector<uint32_t> rows_;
  std::vector<std::vector<uint64_t>> bits_, ran_;
  std::vector<uint32_t> boundaries_;
};

struct DataflowGrid {
  std::vector<uint32_t> windows = {1}, batches = {1};
  // P of the time_batched points (the arch's time_batch.parallel_steps), min(P, W) per window.
  uint32_t parallel_steps = 1;
  // Pu: neuron-update units per lane (the arch's time_batch.update_units).
  uint32_t update_units = 1;
  size_t size() const { return windows.size() * batches.size(); }
};

// Sums over packets, per network and layer, of what the dataflows need.
struct LayerTally {
  uint64_t layer_steps = 0;   // Σ (sample, step) the layer ran
  uint64_t spike_events = 0;  // Σ non-zero source spikes (the n_spk of every step)
  // Per grid point (window-major: index = w · batches + b):
  std::vector<uint64_t> unique_rows;     // Σ over (batch, window) of rows that spiked at least once
  std::vector<uint64_t> batch_windows;   // (batch, window) pairs in which the layer ran
  std::vector<uint64_t> sample_windows;  // (sample, window) pairs in which the layer ran
  // With P parallel steps a window's slots form groups of min(P, W) (docs/architecture.md,
  // "Parallel steps"): (row, sample, group) with a spike (a row's add cycles; the spikes for
  // P = 1), and (sample, group) in which the layer ran (layer_steps for P = 1).
  std::vector<uint64_t> row_groups, sample_groups;
  // Σ over (batch, step the batch ran) of ceil(batch samples / Pu): the update cycles of Pu
  // update units (layer_steps for Pu = 1 when a batch's samples run the same steps).
  std::vector<uint64_t> update_groups;
};

class DataflowTally {
 public:
  explicit DataflowTally(const isa::Program& p, DataflowGrid g);
  // Adds one packet of network `net` (thread-safe).
  void add_packet(size_t net, const SpikeTrace& tr);
  const DataflowGrid& grid() const { return grid_; }
  const std::vector<std::vector<LayerTally>>& layers() const { return nets_; }
  uint64_t packets() const { return packets_; }
  uint32_t t_max() const { return t_max_; }
  void merge(const DataflowTally& o);

 private:
  const isa::Program* prog_;
  DataflowGrid grid_;
  std::vector<std::vector<LayerTally>> nets_;
  uint64_t packets_ = 0;
  uint32_t t_max_ = 0;
  std::mutex mu_;
};

enum class Dataflow { EVENT, TIME_BATCHED };

// The accesses of one dataflow point; `c` supplies what no dataflow changes (ACs, spikes,
// encoder and ETS work, samples). `cycles` is the dataflow's cycle estimate
// (dataflow_cycles); busy counts are scaled with it.
SnnAccesses dataflow_accesses(const DataflowTally& t, size_t grid_index, Dataflow df, const Counters& c,
                              const isa::Program& p, const arch::ArchSpec& a);
// Core-critical-path cycle estimate (docs/architecture.md, cycle model v1 without FIFO
// stalls): event Σ chunks_0 · (steps · (1 + vm) + n_spk · wf); time_batched chunks_0 ·
// (max(unique rows · wf, row groups) + sample groups · 2) (psum write-back and vmem register
// update per update cycle, the loads overlapped with the adds; with P = 1 the row groups are
// n_spk and the sample groups the steps); both plus ENC and ETS cycles and one issue cycle per
// instruction of every packet.
uint64_t dataflow_cycles(const DataflowTally& t, size_t grid_index, Dataflow df, const Counters& c,
                         const isa::Program& p, const arch::ArchSpec& a);

// The report fragment `dataflow_model` (docs/reports.md).
nlohmann::json dataflow_report(const DataflowTally& t, const Counters& c, const isa::Program& p,
                               const arch::ArchSpec& snn, const arch::EnergyTable& st, const arch::ArchSpec& ann,
                               const arch::EnergyTable& at, const std::vector<uint64_t>& samples_per_net);

}  // namespace spikenerf::sim
