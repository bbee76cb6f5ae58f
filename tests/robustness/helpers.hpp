#pragma once
// Shared by the robustness tests: temporary folders, "this must throw spikenerf::Error",
// and hand-built programs for the fixed-point hard cases.
#include "compiler/isa/program.hpp"
#include "compiler/isa/program_io.hpp"
#include "sim/common/quantize_inputs.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace spikenerf::robust {

inline std::string temp_dir(const std::string& tag) {
  const auto p = std::filesystem::temp_directory_path() / fmt::format("spikenerf_robust_{}_{}", tag, ::getpid());
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// The message of the spikenerf::Error that `f` throws; a test failure if it throws nothing or
// anything else.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected spikenerf::Error, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected spikenerf::Error, nothing was thrown";
  return "";
}

// One layer of a hand-built network; segment rows are assigned consecutively.
struct Layer {
  isa::LayerKind kind = isa::LayerKind::IF;
  uint32_t n_out = 1;
  uint32_t thr_exp = 0;
  std::vector<isa::Segment> src;
  std::vector<int16_t> W;  // fan_in × n_out
  std::vector<int32_t> b;  // n_out
};

struct NetOptions {
  uint32_t T = 4, t_temp = 4;
  uint32_t sigma_layer = 0, rgb_layer = 0, rgb_neuron = 0;
  isa::Coding coding = isa::Coding::DETERMINISTIC;
  uint64_t tau = 0;
  uint32_t vmem_bits = 32, weight_bits = 16, seed = 1;
};

// A validated one-network program with the canonical code (docs/isa.md).
inline isa::Program program(uint32_t n_inputs, std::vector<Layer> layers, const NetOptions& o) {
  isa::Program p;
  isa::Network n;
  n.consts.seed = o.seed;
  n.consts.coding = o.coding;
  n.consts.tau = o.tau;
  n.consts.n_inputs = n_inputs;
  n.consts.vmem_bits = o.vmem_bits;
  n.consts.weight_bits = o.weight_bits;
  for (auto& l : layers) {
    isa::LayerDesc d;
    d.kind = l.kind;
    d.n_out = l.n_out;
    d.thr_exp = l.thr_exp;
    d.w_off = static_cast<uint32_t>(n.weights.size());
    d.b_off = static_cast<uint32_t>(n.biases.size());
    uint32_t row = 0;
    for (auto s : l.src) {
      s.row = row;
      row += s.n;
      d.src.push_back(s);
    }
    n.weights.insert(n.weights.end(), l.W.begin(), l.W.end());
    n.biases.insert(n.biases.end(), l.b.begin(), l.b.end());
    n.layers.push_back(d);
  }
  n.code = isa::canonical_code(static_cast<uint32_t>(n.layers.size()), o.T, o.t_temp, o.sigma_layer, 0);
  p.nets.push_back(n);
  p.meta = {{"T", o.T}, {"t_temp", o.t_temp}};
  p.meta["nets"] = nlohmann::json::array(
      {{{"n_inputs", n_inputs}, {"outputs", {{"sigma", {o.sigma_layer, 0}}, {"rgb", {o.rgb_layer, o.rgb_neuron}}}}}});
  isa::validate_program(p, "robustness");
  return p;
}

inline isa::Segment inputs(uint32_t begin, uint32_t n) { return {isa::SrcKind::INPUT, 0, begin, n, 0}; }
inline isa::Segment from(uint32_t layer, uint32_t begin, uint32_t n) { return {isa::SrcKind::LAYER, layer, begin, n, 0}; }

inline sim::FixedBatch fixed_batch(int n_rays, int spr, int n_inputs, std::vector<num::Rate> in,
                                   std::vector<num::Delta> delta, uint32_t first_id = 100) {
  sim::FixedBatch b;
  b.n_rays = n_rays;
  b.samples_per_ray = spr;
  b.n_inputs = n_inputs;
  b.in = std::move(in);
  b.delta = std::move(delta);
  for (int i = 0; i < n_rays * spr; ++i) b.sample_id.push_back(first_id + static_cast<uint32_t>(i));
  return b;
}

}  // namespace spikenerf::robust

// ---- the same network for every backend ----
#include "compiler/ir/snn.hpp"
#include "sim/golden/golden_backend.hpp"
#if __has_include("sim/systemc/systemc_backend.hpp")
#define SPIKENERF_ROBUST_SYSTEMC 1
#include "arch/src/spec.hpp"
#include "sim/systemc/systemc_backend.hpp"
#endif
// rtl/CMakeLists.txt builds the rtl backend only once rtl/src/snpu_top.sv exists; so do we.
#if __has_include("rtl/src/snpu_top.sv")
#define SPIKENERF_ROBUST_RTL 1
#include "arch/src/spec.hpp"
#include "rtl/tb/rtl_backend.hpp"
#endif

#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>

namespace spikenerf::robust {

// The float SNN that a fixed-point program is exactly a quantisation of: weights and biases
// divided by 2^F of their layer (exact: they are small integers), λ = 1 for every input, and
// the float τ of the program's fixed tau (docs/isa.md: tau = τ·T_temp·2^F_σ·2^12).
inline ir::SnnModel snn_of(const isa::Program& p) {
  ir::SnnModel m;
  m.T = p.meta["T"].get<int>();
  m.t_temp = p.meta["t_temp"].get<int>();
  const isa::Network& n = p.nets.at(0);
  m.coding = n.consts.coding == isa::Coding::POISSON ? "poisson" : "deterministic";
  m.seed = n.consts.seed;
  const isa::OutputRef o = isa::output_ref(p, 0);
  m.tau = std::ldexp(static_cast<double>(n.consts.tau), -static_cast<int>(n.layers[o.sigma_layer].thr_exp) - 12) / m.t_temp;
  ir::SnnNetwork s;
  s.n_inputs = static_cast<int>(n.consts.n_inputs);
  s.groups.push_back({"x_id", 0, s.n_inputs, 1.0});
  for (size_t l = 0; l < n.layers.size(); ++l) {
    const isa::LayerDesc& d = n.layers[l];
    ir::SnnLayer L;
    L.name = fmt::format("l{}", l);
    L.kind = d.kind == isa::LayerKind::IF ? ir::SnnLayerKind::IF : ir::SnnLayerKind::OUT;
    L.n_out = static_cast<int>(d.n_out);
    const double scale = std::ldexp(1.0, -static_cast<int>(d.thr_exp));
    const int fi = static_cast<int>(d.fan_in());
    L.W.resize(fi, L.n_out);
    L.b.resize(L.n_out);
    for (int r = 0; r < fi; ++r)
      for (int c = 0; c < L.n_out; ++c) L.W(r, c) = n.weights[d.w_off + static_cast<size_t>(r) * d.n_out + c] * scale;
    for (int c = 0; c < L.n_out; ++c) L.b(c) = n.biases[d.b_off + static_cast<size_t>(c)] * scale;
    for (const auto& sg : d.src)
      L.src.push_back({sg.kind == isa::SrcKind::INPUT ? ir::SegSource::INPUT : ir::SegSource::LAYER,
                       static_cast<int>(sg.layer), static_cast<int>(sg.begin), static_cast<int>(sg.n), "test"});
    s.layers.push_back(L);
  }
  s.out = {static_cast<int>(o.sigma_layer), static_cast<int>(o.sigma_neuron), static_cast<int>(o.rgb_layer),
           static_cast<int>(o.rgb_neuron)};
  m.nets.push_back(s);
  return m;
}

// A fixed-point backend run on already-quantized inputs.
struct FixedRunner {
  std::string name;
  std::function<sim::BackendResult(const sim::FixedBatch&)> run;
};

// golden, then systemc and rtl. A backend that cannot take this program (e.g. the verilated
// model's compiled-in maxima) is a test failure naming the reason, not a silent note: "every
// backend" means every backend. Only `with_rtl = false` leaves rtl out, and a backend that is not
// built at all fails under CI=true (elsewhere it is printed as left out).
inline void backend_left_out(const std::string& why) {
  const char* ci = std::getenv("CI");
  if (ci && std::string(ci) == "true")
    ADD_FAILURE() << "backend left out under CI=true: " << why;
  else
    std::cout << "[ info ] backend left out: " << why << "\n";
}

inline std::vector<FixedRunner> fixed_backends(isa::Program p, bool with_rtl = true) {
  std::vector<FixedRunner> v;
  auto g = std::make_shared<sim::GoldenBackend>(p);
  v.push_back({"golden", [g](const sim::FixedBatch& b) { return g->run_fixed(b); }});
#ifdef SPIKENERF_ROBUST_SYSTEMC
  {
    const arch::ArchSpec a = arch::load_arch_named("default");
    p.arch_hash = arch::arch_hash(a);
    try {
      auto s = std::make_shared<sim::SystemcBackend>(p, a);
      v.push_back({"systemc", [s](const sim::FixedBatch& b) { return s->run_fixed(b); }});
    } catch (const Error& e) {
      ADD_FAILURE() << "systemc cannot run this program: " << e.what();
    }
  }
#else
  backend_left_out("systemc: not built");
#endif
#ifdef SPIKENERF_ROBUST_RTL
  if (with_rtl) {
    const rtl::RtlLimits lim = rtl::rtl_limits();
    const arch::ArchSpec a = arch::load_arch_named(lim.arch);
    p.arch_hash = arch::arch_hash(a);
    try {
      auto r = std::make_shared<rtl::RtlBackend>(p, a);
      v.push_back({"rtl", [r](const sim::FixedBatch& b) { return r->run_fixed(b); }});
    } catch (const Error& e) {
      ADD_FAILURE() << "rtl cannot run this program: " << e.what();
    }
  }
#else
  if (with_rtl) backend_left_out("rtl: not built");
#endif
  return v;
}

}  // namespace spikenerf::robust
