#pragma once
// Small hand-built SNN models and architectures shared by the compiler and golden tests.
#include "arch/src/spec.hpp"
#include "compiler/ir/snn.hpp"
#include "workloads/io/error.hpp"

#include <fmt/format.h>

#include <functional>
#include <random>
#include <string>

namespace spikenerf::test {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

inline arch::ArchSpec test_arch(const std::string& weight_size = "64 KiB", int cores = 2, const std::string& vmem_size = "32 KiB") {
  const std::string y = fmt::format(R"(name: test
kind: snn
tech_node: 45nm
clock: 200 MHz
bit_widths: {{weight_bits: 16, vmem_bits: 32}}
cores: {}
lanes_per_core: 8
weight_sram: {{size: {}, width_bits: 64, banks: 1, ports: 1}}
vmem_sram: {{size: {}, width_bits: 64, banks: 1, ports: 1}}
spike_fifo: {{depth: 8}}
packet: {{samples: 1024}}
router: {{topology: crossbar, hop_cycles: 1}}
encoder: {{lanes: 4}}
ets: {{lanes: 1}}
)",
                                    cores, weight_size, vmem_size);
  return arch::parse_arch(y, "<test>");
}

// inputs (one group, λ) → IF hidden(width) → OUT (4: σ, r, g, b). Weights uniform in ±w_amp.
inline ir::SnnModel tiny_snn(uint64_t seed, int n_in, int width, double w_amp, double b_amp, int T, int t_temp,
                      double hidden_bias_offset = 0.0) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  ir::SnnNetwork n;
  n.n_inputs = n_in;
  n.groups = {{"x", 0, n_in, 1.5}};
  ir::SnnLayer h;
  h.name = "hidden";
  h.kind = ir::SnnLayerKind::IF;
  h.n_out = width;
  h.src = {{ir::SegSource::INPUT, 0, 0, n_in, "Eq.18"}};
  h.W.resize(n_in, width);
  for (int r = 0; r < n_in; ++r)
    for (int c = 0; c < width; ++c) h.W(r, c) = w_amp * u(g);
  h.b.resize(width);
  for (int c = 0; c < width; ++c) h.b(c) = b_amp * u(g) + hidden_bias_offset;
  ir::SnnLayer o;
  o.name = "out";
  o.kind = ir::SnnLayerKind::OUT;
  o.n_out = 4;
  o.src = {{ir::SegSource::LAYER, 0, 0, width, "Eq.15"}};
  o.W.resize(width, 4);
  for (int r = 0; r < width; ++r)
    for (int c = 0; c < 4; ++c) o.W(r, c) = w_amp * u(g);
  o.b.resize(4);
  for (int c = 0; c < 4; ++c) o.b(c) = 0.1 * u(g);
  o.b(0) = 0.5;  // σ mostly positive so the ETS sees both outcomes
  n.layers = {h, o};
  n.out = {1, 0, 1, 1};
  ir::SnnModel m;
  m.nets = {n};
  m.T = T;
  m.t_temp = t_temp;
  m.coding = "poisson";
  m.seed = 42;
  m.tau = 2.0;
  m.meta = {{"near", 2.0}, {"far", 6.0}, {"n_coarse", 64}, {"pe", {{"lx", 10}}}};
  return m;
}

}  // namespace spikenerf::test
