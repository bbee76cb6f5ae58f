#pragma once
// The compiler as a named, ordered list of passes (STYLE.md): each pass transforms the
// CompileState, the IR is verified after it, and `--dump-after NAME` prints the IR there.
// From an SNN file the pipeline is quantize → map → schedule → emit; the frontends prepend
// fold_linear → calibrate → convert (compiler/frontends).
#include "arch/src/spec.hpp"
#include "compiler/ir/lowered.hpp"
#include "compiler/ir/snn.hpp"
#include "compiler/isa/program.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace spikenerf::passes {

struct CompileOptions {
  uint32_t T = 0, t_temp = 0;               // 0: the values the SNN records
  uint32_t weight_bits = 0, vmem_bits = 0;  // 0: the architecture's bit widths
  nlohmann::json provenance = nlohmann::json::object();
};

struct CompileState {
  CompileOptions opt;
  arch::ArchSpec arch;
  std::optional<ir::SnnModel> snn;
  ir::LoweredModel low;
  isa::Program program;
  bool emitted = false;
};

struct Pass {
  std::string name;
  std::function<void(CompileState&)> run;
  std::function<std::string(const CompileState&)> dump;
};

// quantize, map, schedule, emit.
std::vector<Pass> snn_pipeline();

struct PassTiming {
  std::string name;
  double seconds = 0;
};

// Runs `passes` in order; after each pass named in `dump_after` writes its dump to `dump_out`.
// An unknown name in `dump_after` is an error listing the pipeline.
std::vector<PassTiming> run_pipeline(const std::vector<Pass>& passes, CompileState& st,
                                     const std::vector<std::string>& dump_after = {},
                                     std::ostream* dump_out = nullptr);

// Convenience: SNN model + architecture → program.
isa::Program compile_snn(const ir::SnnModel& m, const arch::ArchSpec& a, const CompileOptions& o = {});

}  // namespace spikenerf::passes
