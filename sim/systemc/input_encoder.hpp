#pragma once
// Input encoder: ENC for every active sample (docs/numerics.md, Encoder), E inputs per cycle,
// so ceil(n_inputs / E) cycles per active sample and step (a window encodes its n steps).
#include "sim/systemc/clocked_module.hpp"
#include "sim/systemc/machine.hpp"

namespace spikenerf::sim::sc {

class InputEncoder : public ClockedModule {
 public:
  sc_core::sc_in<uint32_t> go{"go"}, cmd_t{"cmd_t"}, cmd_n{"cmd_n"};  // cmd_n: the window's steps
  sc_core::sc_out<uint32_t> done{"done"};
  InputEncoder(sc_core::sc_module_name n, Snpu& m);

 private:
  void step() override;
  void encode_all(uint32_t t, uint32_t n);
  Snpu& m_;
  uint32_t seq_ = 0;
  uint64_t left_ = 0;  // cycles until the edge that starts the last busy cycle
  bool busy_ = false;
};

}  // namespace spikenerf::sim::sc
