#pragma once
// The golden model: an interpreter of the ISA (docs/isa.md) that is bit-exact by definition.
// systemc and rtl are checked against it. `GoldenCore` runs one network on already-quantized
// inputs and exposes the raw architectural state; `GoldenBackend` is the sim::Backend that
// quantizes a float batch, runs the core and decodes the outputs (Eq. 14).
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"
#include "sim/common/dataflow_model.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace spikenerf::sim {

// Per-sample architectural state after a run (docs/isa.md, "Architectural state").
// Per layer l, arrays are n_samples × n_out of l, sample-major; empty where the kind does not
// have them (v and s for IF, cnt for signed IF, acc for OUT).
struct GoldenState {
  int n_samples = 0;
  std::vector<std::vector<num::Vmem>> v;
  std::vector<std::vector<num::Acc>> acc;
  std::vector<std::vector<int8_t>> s;   // spikes of the last step a sample executed (−1 signed only)
  std::vector<std::vector<uint16_t>> cnt;  // net spike count c of a signed IF layer (else empty)
  std::vector<uint32_t> enc;            // n_samples × n_inputs (deterministic encoder)
  std::vector<int8_t> sin;              // n_samples × n_inputs, last step's input spikes
  std::vector<uint8_t> active;
  std::vector<uint16_t> t_act;
};

class GoldenCore {
 public:
  // `net` must come from a validated program (isa::validate_program / parse_program).
  explicit GoldenCore(const isa::Network& net, int threads = 1);
  // Runs the network's code on one packet, starting from the CLR state; adds to `c`.
  void run(const FixedBatch& b, Counters& c);
  const GoldenState& state() const { return st_; }
  const isa::Network& network() const { return net_; }
  // Optional: record every non-zero source spike and layer step of the next runs into `tr`
  // (the dataflow model's input; nullptr stops recording).
  void set_trace(SpikeTrace* tr) { trace_ = tr; }

 private:
  struct TraceOp {
    isa::Op op;
    uint32_t arg;
    uint32_t t;
    // Inside a WIN window (docs/isa.md, "Windows"): the layer's loop order, the window's index
    // in the region, whether t is the window's first step, and the window's sample batch.
    isa::LoopOrder order = isa::LoopOrder::EVENT;
    uint32_t window = 0;
    bool first = true;
    uint32_t batch = 1;
  };
  // The accesses a time_batched layer makes beyond the event counters (Counters::reuse).
  struct Reuse {
    std::vector<uint64_t> seen, ran;  // per (window, row) / (window, layer) of the current batch
    int64_t batch = -1;
    uint64_t bias_reads = 0, wreg_writes = 0, wreg_reads = 0, psum = 0, vreg_reads = 0, vreg_writes = 0;
  };
  void trace_region(uint32_t& pc, uint32_t& t, uint32_t& t_end, std::vector<TraceOp>& out) const;
  void run_samples(const std::vector<TraceOp>& tr, const FixedBatch& b, int begin, int end, Counters& c);
  void clear_sample(int p);
  void encode(int p, uint32_t t, const FixedBatch& b, Counters& c);
  void layer_step(int p, const TraceOp& op, std::vector<int32_t>& psum, Counters& c, Reuse& ru);
  void ets(uint32_t l, uint32_t n, const FixedBatch& b, Counters& c);

  isa::Network net_;
  int threads_ = 1;
  size_t n_in_ = 0;
  GoldenState st_;
  SpikeTrace* trace_ = nullptr;
  std::vector<uint32_t> row_base_;  // first trace row of every layer (segments concatenated)
  uint32_t rows_ = 0;
};

class GoldenBackend : public Backend {
 public:
  explicit GoldenBackend(const isa::Program& p, int threads = 1);
  std::string name() const override { return "golden"; }
  BackendResult run(const SampleBatch& batch) override;
  // Same on already-quantized inputs; `core_out` (optional) receives the core for raw state.
  BackendResult run_fixed(const FixedBatch& b, const GoldenCore** core_out = nullptr);
  // Optional: every packet's spike trace goes into `t` (sim/common/dataflow_model).
  void set_dataflow_tally(DataflowTally* t) { tally_ = t; }

 private:
  isa::Program prog_;
  std::vector<GoldenCore> cores_;
  DataflowTally* tally_ = nullptr;
  SpikeTrace trace_;
};

}  // namespace spikenerf::sim
