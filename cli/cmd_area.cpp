// `spikenerf area`: the analytic chip area of an arch spec (sim/common/energy_arch.cpp,
// snn_arch_area or ann_arch_area for a `kind: ann` spec, the `area_mm2` of every render report), and the energy table's SRAM area of
// given memory sizes. scripts/synth_area asks it for both, so the synthesis table and the
// analytic model use one area formula. With --program, an SNN spec's area also charges that
// program's buffers (snn_run_area: biases, spike and input buffers, as the render reports do).
#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "cli/registry.hpp"
#include "compiler/isa/program_io.hpp"
#include "workloads/io/error.hpp"
#include "sim/common/energy_arch.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <memory>
#include <vector>

namespace spikenerf::cli {
namespace {

struct AreaArgs {
  std::string arch = "default";
  std::vector<uint64_t> sram_bits;
  std::string program;
};

Registrar reg("area", "analytic area of an arch spec and the energy table's SRAM area of memory sizes (JSON)",
              [](CLI::App& sub) {
  auto a = std::make_shared<AreaArgs>();
  sub.add_option("--arch", a->arch, "architecture spec: a file or a name in arch/configs")->capture_default_str();
  sub.add_option("--program", a->program, "SNN program whose buffers (biases, spike and input buffers) the area charges");
  sub.add_option("--sram-bits", a->sram_bits, "memory sizes in bits whose SRAM macro area to print (repeatable)");
  return [a]() -> int {
    const arch::ArchSpec spec = arch::load_arch_named(a->arch);
    const arch::EnergyTable t = arch::load_energy_named(spec.tech_node);
    nlohmann::ordered_json j;
    j["arch"] = spec.name;
    j["tech_node"] = spec.tech_node;
    j["kind"] = arch::to_string(spec.kind);
    if (!a->program.empty() && spec.kind == arch::Kind::ANN) fail("area: --program needs an SNN spec, {} is an ANN", spec.name);
    j["area_mm2"] = (spec.kind == arch::Kind::ANN ? sim::ann_arch_area(spec, t)
                     : a->program.empty()        ? sim::snn_arch_area(spec, t)
                                                 : sim::snn_run_area(sim::SnnAccesses{}, isa::load_program(a->program), spec, t))
                        .to_json();
    nlohmann::ordered_json s = nlohmann::ordered_json::array();
    for (uint64_t b : a->sram_bits) s.push_back({{"bits", b}, {"mm2", t.sram_area((b + 7) / 8) * 1e6}});
    j["sram_mm2"] = s;
    j["sram_area_source"] = t.sram_area_source;
    fmt::print("{}\n", j.dump(2));
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
