#include "sim/render/overrides.hpp"

#include "compiler/isa/program_io.hpp"
#include "workloads/io/error.hpp"

namespace spikenerf::render {

void apply_overrides(isa::Program& p, const SnnOverrides& o, const std::string& where) {
  if (!p.meta.contains("T") || !p.meta.contains("t_temp")) fail("{}: META has no T / t_temp", where);
  const int T0 = p.meta.at("T").get<int>(), tt0 = p.meta.at("t_temp").get<int>();
  const bool ets = tt0 < T0;
  if (o.coding && *o.coding != "poisson" && *o.coding != "deterministic")
    fail("--coding '{}': expected poisson or deterministic", *o.coding);
  if (o.t_temp && *o.t_temp != tt0 && !(o.T && !ets && *o.t_temp == *o.T))
    fail("--t-temp {}: {} was compiled with T_temp = {}; T_temp is compiled into the ETS cut (CONSTS tau) and the "
         "phase split, so it cannot change at render time (recompile: spikenerf compile ... --t-temp {})",
         *o.t_temp, where, tt0, *o.t_temp);
  if (o.T && *o.T != T0) {
    const int T = *o.T;
    if (T < 1 || T > 8191) fail("--T {}: the ISA's SETT holds 1..8191", T);
    if (ets && T <= tt0)
      fail("--T {}: {} runs ETS after T_temp = {}, so T must be > {} (or recompile with --t-temp)", T, where, tt0, tt0);
    for (auto& net : p.nets) {
      // The last SETT sets the end of the last phase: SETT 1,T without ETS, SETT T_temp+1,T with it.
      isa::Instr* last = nullptr;
      for (auto& ins : net.code)
        if (ins.op == isa::Op::SETT) last = &ins;
      if (!last || static_cast<int>(last->b) != T0)
        fail("{}: the code is not in the canonical form (no final SETT ..., {}), so --T cannot be applied", where, T0);
      last->b = static_cast<uint32_t>(T);
    }
    p.meta["T"] = T;
    if (!ets) p.meta["t_temp"] = T;
  }
  for (auto& net : p.nets) {
    if (o.seed) net.consts.seed = *o.seed;
    if (o.coding) net.consts.coding = *o.coding == "poisson" ? isa::Coding::POISSON : isa::Coding::DETERMINISTIC;
  }
  if (o.seed) p.meta["seed"] = *o.seed;
  if (o.coding) p.meta["coding"] = *o.coding;
  isa::validate_program(p, where);
}

}  // namespace spikenerf::render
