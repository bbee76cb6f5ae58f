#include "compiler/passes/emit.hpp"

#include "compiler/isa/program_io.hpp"
#include "workloads/io/error.hpp"

#include <fmt/format.h>

namespace spikenerf::passes {

isa::Program emit(const ir::LoweredModel& m, const nlohmann::json& provenance) {
  if (!m.mapped || !m.scheduled) fail("emit: the model must be mapped and scheduled first");
  isa::Program p;
  p.arch_hash = m.arch_hash;
  nlohmann::json meta;
  meta["version"] = 1;
  meta["T"] = m.T;
  meta["t_temp"] = m.t_temp;
  meta["coding"] = m.coding == isa::Coding::POISSON ? "poisson" : "deterministic";
  meta["seed"] = m.seed;
  meta["tau_float"] = m.tau;
  meta["weight_bits"] = m.weight_bits;
  meta["vmem_bits"] = m.vmem_bits;
  meta["arch"] = {{"name", m.arch_name},
                  {"hash", fmt::format("0x{:016x}", m.arch_hash)},
                  {"cores", m.cores},
                  {"max_packet_samples", m.max_packet_samples}};
  if (m.time_window > 0)  // absent for event: event programs keep their bytes
    meta["arch"]["time_batch"] = {{"time_window", m.time_window},
                                  {"sample_batch", m.sample_batch},
                                  {"spike_buffer_bytes_needed", m.spike_buffer_bytes}};
  nlohmann::json scene = nlohmann::json::object();
  if (m.model_meta.is_object())
    for (const char* k : {"preset", "pe", "near", "far", "n_coarse", "n_fine", "white_bkgd", "background"})
      if (m.model_meta.contains(k)) scene[k] = m.model_meta[k];
  meta["scene"] = scene;
  meta["model"] = m.model_meta.is_null() ? nlohmann::json::object() : m.model_meta;
  meta["provenance"] = provenance;
  meta["nets"] = nlohmann::json::array();
  for (const auto& qn : m.nets) {
    isa::Network n;
    n.code = qn.code;
    n.consts.seed = m.seed;
    n.consts.coding = m.coding;
    n.consts.tau = qn.tau;
    n.consts.n_inputs = qn.n_inputs;
    n.consts.weight_bits = m.weight_bits;
    n.consts.vmem_bits = m.vmem_bits;
    nlohmann::json layers = nlohmann::json::array();
    for (const auto& q : qn.layers) {
      isa::LayerDesc d;
      d.kind = q.kind;
      d.sgn = q.sgn;
      d.n_out = q.n_out;
      d.thr_exp = q.F;
      d.w_off = static_cast<uint32_t>(n.weights.size());
      d.b_off = static_cast<uint32_t>(n.biases.size());
      d.src = q.src;
      n.weights.insert(n.weights.end(), q.W.begin(), q.W.end());
      n.biases.insert(n.biases.end(), q.b.begin(), q.b.end());
      n.layers.push_back(d);
      layers.push_back({{"name", q.name},
                        {"kind", isa::kind_name(q.kind, q.sgn)},
                        {"n_out", q.n_out},
                        {"F", q.F},
                        {"clipped", q.clipped},
                        {"bound", {{"z_min", q.bound.z_min}, {"z_max", q.bound.z_max},
                                   {"sat_reachable", q.bound.sat_reachable}}}});
    }
    nlohmann::json nj{{"name", qn.name},
                      {"n_inputs", qn.n_inputs},
                      {"groups", qn.groups},
                      {"outputs", {{"sigma", {qn.sigma_layer, qn.sigma_neuron}}, {"rgb", {qn.rgb_layer, qn.rgb_neuron}}}},
                      {"layers", layers},
                      {"weight_bytes_core0", qn.weight_bytes_core0},
                      {"vmem_bytes_per_sample", qn.vmem_bytes_per_sample}};
    if (qn.direct.n_out > 0) {
      // docs/isa.md, META "direct": the host's first layer (issue 13, --input-layer direct).
      nlohmann::json src = nlohmann::json::array();
      for (const auto& sg : qn.direct.src) src.push_back({sg.begin, sg.n});
      nj["direct"] = {{"name", qn.direct.name}, {"n_out", qn.direct.n_out}, {"F", qn.direct.F},
                      {"src", src},           {"W", qn.direct.W},         {"b", qn.direct.b},
                      {"clipped", qn.direct.clipped}};
    }
    meta["nets"].push_back(nj);
    p.nets.push_back(std::move(n));
  }
  // META is stored as its dump; normalise it now (inf/NaN become null) so that the in-memory
  // program equals the loaded one.
  p.meta = nlohmann::json::parse(meta.dump());
  isa::validate_program(p, "emit");
  return p;
}

}  // namespace spikenerf::passes
