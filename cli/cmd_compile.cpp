// `spikenerf compile`: SNN model + architecture → program file (compiler/passes/pipeline.hpp).
#include "arch/src/spec.hpp"
#include "cli/registry.hpp"
#include "compiler/isa/asm.hpp"
#include "compiler/isa/program_io.hpp"
#include "compiler/passes/pipeline.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/core.h>

#include <iostream>
#include <memory>

namespace spikenerf::cli {
namespace {

struct CompileArgs {
  std::string snn, arch = "default", out, asm_out;
  uint32_t T = 0, t_temp = 0, weight_bits = 0, vmem_bits = 0;
  std::vector<std::string> dump_after;
};

Registrar reg("compile", "lower an SNN model to an SNPU program (quantize, map, schedule, emit)", [](CLI::App& sub) {
  auto a = std::make_shared<CompileArgs>();
  sub.add_option("--snn", a->snn, "SNN model file (spikenerf convert --model ANN, or --onnx FILE for an ONNX network)")->required();
  sub.add_option("--arch", a->arch, "architecture: a config name in arch/configs or a YAML path")->capture_default_str();
  sub.add_option("--out", a->out, "program file to write (.snp)")->required();
  sub.add_option("--asm", a->asm_out, "also write the assembly text here");
  sub.add_option("--T", a->T, "time steps (default: as recorded in the SNN file)")->check(CLI::Range(1, 8191));
  sub.add_option("--t-temp", a->t_temp, "ETS phase-1 steps T_temp (default: as recorded, at most T)")
      ->check(CLI::Range(1, 8191));
  sub.add_option("--weight-bits", a->weight_bits, "signed weight width (default: the architecture's)")
      ->check(CLI::Range(2, 16));
  sub.add_option("--vmem-bits", a->vmem_bits, "signed membrane width (default: the architecture's)")
      ->check(CLI::Range(8, 32));
  sub.add_option("--dump-after", a->dump_after, "print the IR after this pass to stdout (repeatable): quantize, map, schedule, emit");
  return [a]() -> int {
    passes::CompileState st;
    st.arch = arch::load_arch_named(a->arch);
    st.snn = ir::load_snn(a->snn);
    st.opt.T = a->T;
    st.opt.t_temp = a->t_temp;
    if (a->t_temp && !a->T && a->t_temp > static_cast<uint32_t>(st.snn->T))
      fail("--t-temp {} exceeds the recorded T = {}", a->t_temp, st.snn->T);
    if (a->T && !a->t_temp) st.opt.t_temp = std::min<uint32_t>(a->T, static_cast<uint32_t>(st.snn->t_temp));
    st.opt.weight_bits = a->weight_bits;
    st.opt.vmem_bits = a->vmem_bits;
    st.opt.provenance = {{"tool", "spikenerf compile"}, {"version", SPIKENERF_VERSION}, {"arch", st.arch.name}};
    const auto timing = passes::run_pipeline(passes::snn_pipeline(), st, a->dump_after, &std::cout);
    isa::save_program(a->out, st.program);
    if (!a->asm_out.empty()) write_file_atomic(a->asm_out, isa::disassemble(st.program));
    double total = 0;
    std::string per;
    for (const auto& t : timing) {
      total += t.seconds;
      per += fmt::format(" {}={:.3f}s", t.name, t.seconds);
    }
    size_t sat = 0;
    for (const auto& n : st.low.nets)
      for (const auto& l : n.layers) sat += l.bound.sat_reachable;
    fmt::print(stderr, "compile: {} -> {} (arch {}, T={} T_temp={}, weight_bits={} vmem_bits={}; {} layer(s) can saturate;{})\n",
               a->snn, a->out, st.arch.name, st.low.T, st.low.t_temp, st.low.weight_bits, st.low.vmem_bits, sat, per);
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
