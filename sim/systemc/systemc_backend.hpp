#pragma once
// The `systemc` backend: the SNPU cycle model (sim/systemc/*, docs/architecture.md "Cycle
// model") running the same program files as golden, bit-identical to it, and filling
// counters.cycles, stalls by cause and busy cycles per unit.
//
// All SystemcBackend objects of a process share one elaborated SNPU (SystemC 2.3 elaborates
// once); each run re-arms it, so any number of runs, programs and architectures (up to
// sc::kMaxCores cores) work in one process. Not thread-safe: run one at a time.
#include "arch/src/spec.hpp"
#include "compiler/isa/program.hpp"
#include "sim/backend.hpp"
#include "sim/common/quantize_inputs.hpp"

#include <string>

namespace spikenerf::sim {

struct SystemcOptions {
  bool skip_idle = true;         // sleep through cycles where nothing can happen
  bool check_arch_hash = true;   // reject a program compiled for another architecture
  std::string vcd;               // VCD trace path; only honoured before the first run
};

class SystemcBackend : public Backend {
 public:
  SystemcBackend(const isa::Program& p, const arch::ArchSpec& a, SystemcOptions o = {});
  std::string name() const override { return "systemc"; }
  BackendResult run(const SampleBatch& batch) override;
  // Splits `b` into hardware packets (sim/common/packets.hpp) and runs them one by one.
  BackendResult run_fixed(const FixedBatch& b);
  void set_skip_idle(bool on) { opt_.skip_idle = on; }
  const arch::ArchSpec& arch() const { return arch_; }

 private:
  BackendResult run_packet(const FixedBatch& b);  // one hardware packet
  isa::Program prog_;
  arch::ArchSpec arch_;
  SystemcOptions opt_;
};

}  // namespace spikenerf::sim
