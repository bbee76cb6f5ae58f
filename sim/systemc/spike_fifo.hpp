#pragma once
// A core's spike FIFO (docs/architecture.md, "Spike FIFO"): the core writes a chunk's spikes in
// one cycle only when they all fit (valid/ready: a refused write is retried next cycle, as
// gem5's recvTimingReq returning false), the router pops one spike per cycle.
#include <cstdint>

namespace spikenerf::sim::sc {

class SpikeFifo {
 public:
  void reset(uint32_t depth) {
    depth_ = depth;
    occ_ = 0;
  }
  bool try_write(uint32_t n) {
    if (occ_ + n > depth_) return false;
    occ_ += n;
    return true;
  }
  bool pop() {
    if (occ_ == 0) return false;
    --occ_;
    return true;
  }
  uint32_t occupancy() const { return occ_; }

 private:
  uint32_t depth_ = 1, occ_ = 0;
};

}  // namespace spikenerf::sim::sc
