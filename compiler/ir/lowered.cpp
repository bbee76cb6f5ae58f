#include "compiler/ir/lowered.hpp"

#include "compiler/isa/numerics.hpp"
#include "workloads/io/error.hpp"

#include <fmt/format.h>

namespace spikenerf::ir {

uint32_t QLayer::fan_in() const {
  uint32_t f = 0;
  for (const auto& s : src) f += s.n;
  return f;
}

void verify(const LoweredModel& m, const std::string& where) {
  if (m.nets.empty() || m.nets.size() > 2) fail("{}: {} networks (expected 1 or 2)", where, m.nets.size());
  if (m.T < 1 || m.T > isa::kMaxStep || m.t_temp < 1 || m.t_temp > m.T)
    fail("{}: T = {}, T_temp = {} (expected 1 <= T_temp <= T <= {})", where, m.T, m.t_temp, isa::kMaxStep);
  for (const auto& n : m.nets) {
    for (size_t l = 0; l < n.layers.size(); ++l) {
      const QLayer& q = n.layers[l];
      const std::string at = fmt::format("{}: {} layer {} '{}'", where, n.name, l, q.name);
      const uint64_t fi = q.fan_in();
      if (q.W.size() != fi * q.n_out) fail("{}: {} weights (expected fan_in {} x n_out {})", at, q.W.size(), fi, q.n_out);
      if (q.b.size() != q.n_out) fail("{}: {} biases (expected {})", at, q.b.size(), q.n_out);
      const uint32_t fmax = q.kind == isa::LayerKind::IF ? m.vmem_bits - 2 : num::kAccBits - 2;
      if (q.F > fmax) fail("{}: F = {} exceeds {}", at, q.F, fmax);
      if (q.sgn && q.kind != isa::LayerKind::IF) fail("{}: signed spikes on an OUT layer", at);
      uint32_t row = 0;
      for (const auto& s : q.src) {
        if (s.row != row) fail("{}: segment rows are not consecutive", at);
        row += s.n;
        if (s.kind == isa::SrcKind::LAYER && (s.layer >= l || n.layers[s.layer].kind != isa::LayerKind::IF))
          fail("{}: source layer {} is not an earlier IF layer", at, s.layer);
      }
      if (m.mapped && q.cores.empty()) fail("{}: mapped model without a placement", at);
    }
    if (n.sigma_layer >= n.layers.size() || n.rgb_layer >= n.layers.size())
      fail("{}: {} output map names layers {}/{} of {}", where, n.name, n.sigma_layer, n.rgb_layer, n.layers.size());
    if (m.scheduled && n.code.empty()) fail("{}: {} scheduled without code", where, n.name);
  }
}

std::string to_text(const LoweredModel& m) {
  std::string s = fmt::format("lowered T={} t_temp={} coding={} seed={} tau={} weight_bits={} vmem_bits={}\n", m.T,
                              m.t_temp, m.coding == isa::Coding::POISSON ? "poisson" : "deterministic", m.seed, m.tau,
                              m.weight_bits, m.vmem_bits);
  if (m.mapped)
    s += fmt::format("arch {} hash 0x{:016x} cores {} max_packet_samples {}\n", m.arch_name, m.arch_hash, m.cores,
                     m.max_packet_samples);
  for (const auto& n : m.nets) {
    s += fmt::format("net {} inputs {} sigma {}:{} rgb {}:{} tau_q {}\n", n.name, n.n_inputs, n.sigma_layer,
                     n.sigma_neuron, n.rgb_layer, n.rgb_neuron, n.tau);
    for (size_t l = 0; l < n.layers.size(); ++l) {
      const QLayer& q = n.layers[l];
      s += fmt::format("  layer {} {} {} n_out {} fan_in {} F {} max|W| {:.6g} max|b| {:.6g} clipped {}", l, q.name,
                       isa::kind_name(q.kind, q.sgn), q.n_out, q.fan_in(), q.F, q.max_abs_w,
                       q.max_abs_b, q.clipped);
      s += fmt::format(" bound [{}, {}] rails [{}, {}] {}\n", q.bound.z_min, q.bound.z_max, q.bound.rail_min,
                       q.bound.rail_max, q.bound.sat_reachable ? "SATURATION REACHABLE" : "no saturation");
      for (const auto& g : q.src)
        s += fmt::format("    src {} {} [{}, {}) rows {}..\n", g.kind == isa::SrcKind::INPUT ? "input" : "layer",
                         g.layer, g.begin, g.begin + g.n, g.row);
      for (const auto& c : q.cores)
        s += fmt::format("    core {} neurons [{}, {}) weight {} B vmem {} B/sample\n", c.core, c.begin, c.begin + c.n,
                         c.weight_bytes, c.vmem_bytes);
    }
    if (m.mapped)
      s += fmt::format("  core 0 weight SRAM {} B, vmem {} B/sample\n", n.weight_bytes_core0, n.vmem_bytes_per_sample);
    for (size_t i = 0; i < n.code.size(); ++i) {
      const auto& in = n.code[i];
      s += fmt::format("  {:4}: {} {} {}\n", i, isa::to_string(in.op), in.a, in.b);
    }
  }
  return s;
}

}  // namespace spikenerf::ir
