#pragma once
// Verilated single-unit models of rtl/src (snpu_neuron, snpu_encoder, snpu_ets,
// snpu_spike_fifo) behind plain C++ calls, for the per-module benches in tests/rtl. Each bench
// owns its VerilatedContext; sequential ones have tick() and reset().
#include <cstdint>
#include <memory>
#include <vector>

namespace spikenerf::rtl {

struct NeuronIo {
  bool is_out = false;
  bool sgn = false;   // signed IF: the word is {count, v} (snpu_neuron.sv)
  int vmem_bits = 32, thr_exp = 0;
  int64_t state = 0;  // v or acc (48-bit signed)
  uint32_t count = 0; // signed IF: the net spike count c (13 bits)
  int32_t bias = 0, psum = 0;
  // outputs
  int64_t state_out = 0;
  uint32_t count_out = 0;
  bool fire = false, neg = false, sat = false;  // neg: the spike is -1
};
void eval_neuron(NeuronIo& io);  // snpu_neuron, combinational

// snpu_encoder with its compiled ELanes = kEncoderBenchLanes.
constexpr int kEncoderBenchLanes = 4;
struct EncoderIo {
  bool deterministic = false;
  uint32_t seed = 0, sample_id = 0, t = 0, i0 = 0;
  int32_t rate[kEncoderBenchLanes] = {};
  uint32_t enc[kEncoderBenchLanes] = {};
  // outputs
  bool fire[kEncoderBenchLanes] = {}, neg[kEncoderBenchLanes] = {};
  uint32_t enc_out[kEncoderBenchLanes] = {};
};
void eval_encoder(EncoderIo& io);

class EtsBench {  // snpu_ets: one sample per step()
 public:
  EtsBench();
  ~EtsBench();
  // Presents one sample; returns the stop decision (meaningful when active).
  bool step(bool ray_start, bool active, int64_t acc, uint16_t delta, uint64_t tau);
  uint64_t logt();  // L after the last step
 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class FifoBench {  // snpu_spike_fifo, MaxD = 8, NLanes = 4
 public:
  FifoBench();
  ~FifoBench();
  // Offers the spikes of `lanes` (indices idx[n]); pushes them iff they fit (like the core).
  // Returns {fits, popped, head popped}.
  struct Cycle {
    bool fits = false, popped = false;
    uint16_t head = 0;
    bool head_neg = false;  // the head's sign
  };
  // neg_mask: the signs of the offered spikes (1: -1); they come back with the head.
  Cycle cycle(uint16_t depth, uint8_t fire_mask, const uint16_t idx[4], bool push, uint8_t neg_mask = 0);
  uint16_t count();
 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spikenerf::rtl
