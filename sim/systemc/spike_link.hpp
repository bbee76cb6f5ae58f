#pragma once
// A core's broadcast path through the router (docs/architecture.md, "Router"): the link
// registers its spike ids move through, hop_cycles per hop, hops_c hops to the farthest core.
// A spike id enters when the router pops it from the core's FIFO, moves one register per
// cycle (advance(), on the router's falling edge) and is delivered into the layer's spike
// vector when it leaves the last one; the core's step ends only when none of its spikes would
// still be in a register after the current cycle (persists()). A −1 spike of a signed layer
// travels with its sign, kNegative in the id (docs/isa.md, LAYER): the same registers and cycles.
#include <cstdint>
#include <vector>

namespace spikenerf::sim::sc {

class SpikeLink {
 public:
  static constexpr uint32_t kNegative = 1u << 31;
  // A new step: spikes go to `dst` (this sample's spike vector of the layer).
  void reset(int8_t* dst) {
    dst_ = dst;
    regs_.clear();
  }
  void enter(uint32_t id, uint64_t registers) { regs_.push_back({id, registers}); }
  // One cycle: every id moves one link register on; those leaving the last are delivered.
  void advance() {
    size_t w = 0;
    for (size_t r = 0; r < regs_.size(); ++r) {
      if (--regs_[r].left == 0) {
        const uint32_t id = regs_[r].id;
        dst_[id & ~kNegative] = (id & kNegative) ? -1 : 1;
        ++delivered_;
      } else {
        regs_[w++] = regs_[r];
      }
    }
    regs_.resize(w);
  }
  // Some id is still in a register after this cycle's advance.
  bool persists() const {
    for (const Reg& r : regs_)
      if (r.left >= 2) return true;
    return false;
  }
  uint64_t delivered() const { return delivered_; }

 private:
  struct Reg {
    uint32_t id;
    uint64_t left;  // registers still to pass
  };
  std::vector<Reg> regs_;
  int8_t* dst_ = nullptr;
  uint64_t delivered_ = 0;
};

}  // namespace spikenerf::sim::sc
