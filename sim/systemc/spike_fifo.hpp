#pragma once
// A core's spike FIFO (docs/architecture.md, "Spike FIFO"): a ring of spike ids (neuron
// indices of the layer). The core writes a chunk's spikes in one cycle only when they all fit
// (valid/ready: a refused write is retried next cycle, as gem5's recvTimingReq returning
// false), the router pops one id per cycle.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace spikenerf::sim::sc {

class SpikeFifo {
 public:
  void reset(uint32_t depth) {
    depth_ = depth;
    ring_.assign(std::max<uint32_t>(depth, 1), 0);
    head_ = occ_ = 0;
  }
  bool try_write(const uint32_t* ids, uint32_t n) {
    if (occ_ + n > depth_) return false;
    for (uint32_t i = 0; i < n; ++i) ring_[(head_ + occ_ + i) % ring_.size()] = ids[i];
    occ_ += n;
    return true;
  }
  bool pop(uint32_t& id) {
    if (occ_ == 0) return false;
    id = ring_[head_];
    head_ = (head_ + 1) % static_cast<uint32_t>(ring_.size());
    --occ_;
    return true;
  }
  uint32_t occupancy() const { return occ_; }

 private:
  std::vector<uint32_t> ring_ = std::vector<uint32_t>(1, 0);
  uint32_t depth_ = 1, head_ = 0, occ_ = 0;
};

}  // namespace spikenerf::sim::sc
