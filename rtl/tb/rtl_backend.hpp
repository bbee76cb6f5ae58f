#pragma once
// The `rtl` backend: rtl/src (snpu_top) verilated, driven through its host port exactly as a
// host DMA would (docs/verification.md): load code, descriptors, weights, biases and consts,
// write the packet, pulse start, clock until done, read acc, t_act and the counters back.
// Bit-identical to golden; cycle counts per docs/architecture.md ("Cycle model").
#include "arch/src/spec.hpp"
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace spikenerf::rtl {

struct RtlOptions {
  std::string fst_trace;          // FST waveform path; empty: no tracing
  bool check_arch_hash = true;    // reject a program compiled for another architecture
  std::string coverage_file;      // coverage builds: where this instance writes its .dat
                                  // (empty: $SPIKENERF_RTL_COVERAGE_DIR/rtl_<n>.dat if set)
};

// The two verilated builds of snpu_top (docs/architecture.md, "Two verilated models"): the
// windowed model has the spike buffer's window slots, the lane files and the time_batched
// sequencer; the event model is built without them (Windows = 0, WMax = SMax = BMax = 1), so the
// event loop order pays nothing for windows.
enum class RtlModel { EVENT, WINDOWED };
const char* to_string(RtlModel m);
// The one place the harness chooses: a program with a WIN instruction in any network runs on
// the windowed model, every other program on the event model.
RtlModel rtl_model_for(const isa::Program& p);

// The compiled-in maxima of a verilated model (rtl/CMakeLists.txt, SPIKENERF_RTL_ARCH); the
// two models differ only in fifo_ring and the window maxima (max_window .. max_update_units).
struct RtlLimits {
  std::string arch;
  int cores, lanes, enc_lanes, ets_lanes, fifo_ring, max_links;  // max_links: link registers per router path
  int max_samples, max_layers, max_inputs, max_width, max_code;
  int weight_depth, bias_depth, vmem_depth;  // words per lane bank
  bool coverage;
  int max_window;  // spike-buffer slots: the largest WIN window
  int max_batch;   // samples of a time_batched batch (SMax): min(B, packet.samples) bound
  int max_psum;    // entries of the lane psum file (BMax): W · min(B, packet.samples) bound
  int max_update_units;  // neuron-update units per lane: time_batch.update_units

};
RtlLimits rtl_limits(RtlModel m = RtlModel::WINDOWED);

class RtlBackend : public sim::Backend {
 public:
  RtlBackend(const isa::Program& p, const arch::ArchSpec& a, RtlOptions o = {});
  ~RtlBackend() override;
  RtlBackend(const RtlBackend&) = delete;
  RtlBackend& operator=(const RtlBackend&) = delete;

  std::string name() const override { return "rtl"; }
  RtlModel model() const;  // rtl_model_for(the program)
  sim::BackendResult run(const sim::SampleBatch& batch) override;
  sim::BackendResult run_fixed(const sim::FixedBatch& b);

  // Raw state after the last run (unit benches): v (IF) or acc (OUT) of neuron o of layer l,
  // and the continue mask, of sample p of the last hardware packet.
  int64_t state(uint32_t l, uint32_t o, uint32_t p);
  // The net spike count c of neuron o of a signed IF layer l (0 for other layers).
  uint32_t count(uint32_t l, uint32_t o, uint32_t p);
  bool active(uint32_t p);
  uint64_t total_ticks() const;  // clock cycles simulated by this instance (incl. DMA)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spikenerf::rtl
