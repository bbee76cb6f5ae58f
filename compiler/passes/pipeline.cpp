#include "compiler/passes/pipeline.hpp"

#include "compiler/isa/asm.hpp"
#include "compiler/passes/emit.hpp"
#include "compiler/passes/map.hpp"
#include "compiler/passes/quantize.hpp"
#include "compiler/passes/schedule.hpp"
#include "workloads/io/error.hpp"

#include <chrono>

namespace spikenerf::passes {

std::vector<Pass> snn_pipeline() {
  auto lowered = [](const CompileState& s) { return ir::to_text(s.low); };
  return {
      {"quantize",
       [](CompileState& s) {
         if (!s.snn) fail("quantize: no SNN model in the pipeline");
         QuantizeSpec q;
         q.T = s.opt.T;
         q.t_temp = s.opt.t_temp;
         q.weight_bits = s.opt.weight_bits ? s.opt.weight_bits : s.arch.weight_bits;
         q.vmem_bits = s.opt.vmem_bits ? s.opt.vmem_bits : s.arch.vmem_bits;
         s.low = quantize(*s.snn, q);
       },
       lowered},
      {"map", [](CompileState& s) { map_to_arch(s.low, s.arch); }, lowered},
      {"schedule", [](CompileState& s) { schedule(s.low); }, lowered},
      {"emit",
       [](CompileState& s) {
         s.program = emit(s.low, s.opt.provenance);
         s.emitted = true;
       },
       [](const CompileState& s) { return isa::disassemble(s.program); }},
  };
}

std::vector<PassTiming> run_pipeline(const std::vector<Pass>& passes, CompileState& st,
                                     const std::vector<std::string>& dump_after, std::ostream* dump_out) {
  std::string names;
  for (const auto& p : passes) names += (names.empty() ? "" : ", ") + p.name;
  for (const auto& d : dump_after) {
    bool found = false;
    for (const auto& p : passes) found |= p.name == d;
    if (!found) fail("--dump-after: unknown pass '{}' (the pipeline is: {})", d, names);
  }
  std::vector<PassTiming> t;
  for (const auto& p : passes) {
    const auto t0 = std::chrono::steady_clock::now();
    p.run(st);
    t.push_back({p.name, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
    for (const auto& d : dump_after)
      if (d == p.name && dump_out) *dump_out << "; ---- IR after " << p.name << " ----\n" << p.dump(st);
  }
  return t;
}

isa::Program compile_snn(const ir::SnnModel& m, const arch::ArchSpec& a, const CompileOptions& o) {
  CompileState st;
  st.opt = o;
  st.arch = a;
  st.snn = m;
  run_pipeline(snn_pipeline(), st);
  return st.program;
}

}  // namespace spikenerf::passes
