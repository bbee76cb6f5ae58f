// Signed spikes (issue 13, `convert --neuron signed`, docs/numerics.md "Signed spikes"): an IF
// neuron that may also fire −1 while its net count is positive takes back an early overshoot,
// downstream layers subtract its weight row, the SNN file keeps the flag (version 2), and so does
// quantize (the ISA's signed IF layers; golden's hand trace is in tests/sim_golden).
#include "compiler/ir/snn.hpp"
#include "compiler/passes/quantize.hpp"
#include "sim/reference/reference_backend.hpp"
#include "tests/sim_reference/helpers.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/safetensors.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <filesystem>
#include <unistd.h>
#include <string>

using namespace spikenerf;
using namespace spikenerf::testing;

namespace {

// Two inputs (λ = 1) → one IF neuron (W = 1, 2; b = 0) → OUT (W = 1 on all four outputs: each
// output is the neuron's net spike count / T). With x = (0.5, −0.25) and deterministic coding at
// T = 8, input 0 fires +1 at t = 2, 4, 6, 8 and input 1 fires −1 at t = 4, 8 (rates 2^30, 2^29),
// so the neuron's drive is +1, −1, +1, −1 at t = 2, 4, 6, 8: Σ = 0.
//   IF:     fires at t = 2 (v 1 → 0), then v = −1, 0, −1: one spike, output 1/8 (the overshoot).
//   signed: fires +1 at 2, −1 at 4 (v −1 → 0, count 1 → 0), +1 at 6, −1 at 8: net 0, output 0,
//           at the price of 4 spikes.
ir::SnnModel overshoot(bool sgn) {
  ir::SnnNetwork n;
  n.n_inputs = 2;
  n.groups = {{"gx", 0, 2, 1.0}};
  auto h = layer("h", ir::SnnLayerKind::IF, 1, {in_seg(0, 2)});
  h.W(0, 0) = 1;
  h.W(1, 0) = 2;
  h.signed_spikes = sgn;
  auto o = layer("out", ir::SnnLayerKind::OUT, 4, {layer_seg(0, 0, 1)});
  o.W.setOnes();
  n.layers = {h, o};
  n.out = {1, 0, 1, 1};
  return model_of(n, 8, 8, "deterministic");
}

// A fresh folder under the system's temp directory, removed when the test ends.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag)
      : path(std::filesystem::temp_directory_path() / ("spikenerf_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string file(const char* name) const { return (path / name).string(); }
};

sim::BackendResult run(const ir::SnnModel& m) {
  return sim::ReferenceBackend(m, {}).run(batch_of(2, {0.5f, -0.25f}, {}));
}

}  // namespace

TEST(Signed, TakesBackAnEarlyOvershoot) {
  const auto plain = run(overshoot(false));
  const auto sgn = run(overshoot(true));
  EXPECT_DOUBLE_EQ(plain.values[0], 1.0 / 8);
  EXPECT_EQ(plain.counters.spikes_per_layer[0], 1u);
  EXPECT_DOUBLE_EQ(sgn.values[0], 0.0);
  EXPECT_EQ(sgn.counters.spikes_per_layer[0], 4u);
  // Every spike, +1 or −1, reaches the OUT layer's 4 synapses: 4 × 4 accumulates there.
  EXPECT_EQ(sgn.counters.ac_per_layer[1], 16u);
}

TEST(Signed, NeverTakesBackASpikeItDidNotFire) {
  // Drive −1 at t = 4, 8 only (input 0 off): the count stays 0, no −1 spike, output 0.
  auto m = overshoot(true);
  const auto r = sim::ReferenceBackend(m, {}).run(batch_of(2, {0.f, -0.25f}, {}));
  EXPECT_DOUBLE_EQ(r.values[0], 0.0);
  EXPECT_EQ(r.counters.spikes_per_layer[0], 0u);
}

TEST(Signed, SnnFileAndQuantizeKeepTheNeuron) {
  const TempDir dir("signed");
  const std::string ps = dir.file("s.snn"), pp = dir.file("p.snn");
  ir::save_snn(ps, overshoot(true));
  ir::save_snn(pp, overshoot(false));
  const auto ls = ir::load_snn(ps), lp = ir::load_snn(pp);
  EXPECT_TRUE(ls.nets[0].layers[0].signed_spikes);
  EXPECT_FALSE(lp.nets[0].layers[0].signed_spikes);
  EXPECT_DOUBLE_EQ(run(ls).values[0], 0.0);
  EXPECT_DOUBLE_EQ(run(lp).values[0], 1.0 / 8);

  passes::QuantizeSpec q;  // the ISA path keeps the flag (isa::LayerDesc::sgn, format version 3)
  EXPECT_FALSE(passes::quantize(overshoot(false), q).nets[0].layers[0].sgn);
  EXPECT_TRUE(passes::quantize(overshoot(true), q).nets[0].layers[0].sgn);
  auto bad = overshoot(true);
  bad.nets[0].layers[1].signed_spikes = true;  // OUT layers have no spikes to sign
  EXPECT_THROW(ir::verify(bad.nets[0], "test"), Error);
}

TEST(Signed, SnnFileRefusesAVersionThatDoesNotMatchItsLayers) {
  const TempDir dir("signed_v");
  const std::string ps = dir.file("s.snn"), pp = dir.file("p.snn"), bad = dir.file("bad.snn");
  ir::save_snn(ps, overshoot(true));
  ir::save_snn(pp, overshoot(false));
  EXPECT_EQ(safetensors::read(ps).metadata.at("version"), "2");
  EXPECT_EQ(safetensors::read(pp).metadata.at("version"), "1");
  // Rewrites the metadata of `from` into `bad` and returns load_snn's error ("" if it loads).
  const auto load_patched = [&](const std::string& from, const std::function<void(safetensors::File&, nlohmann::json&)>& edit) {
    auto f = safetensors::read(from);
    auto j = nlohmann::json::parse(f.metadata.at("snn"));
    edit(f, j);
    f.metadata["snn"] = j.dump();
    safetensors::write(bad, f);
    try {
      ir::load_snn(bad);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // A signed layer in a version-1 file (what a reader of version 1 would run as IF).
  EXPECT_NE(load_patched(pp, [](safetensors::File&, nlohmann::json& j) { j["nets"][0]["layers"][0]["neuron"] = "signed"; })
                .find("version 1 with signed layers"),
            std::string::npos);
  // Version 2 without a signed layer.
  EXPECT_NE(load_patched(ps, [](safetensors::File&, nlohmann::json& j) { j["nets"][0]["layers"][0].erase("neuron"); })
                .find("version 2 without signed layers"),
            std::string::npos);
  // An unknown neuron, and a signed OUT layer.
  EXPECT_NE(load_patched(ps, [](safetensors::File&, nlohmann::json& j) { j["nets"][0]["layers"][0]["neuron"] = "lif"; })
                .find("field 'neuron' = 'lif'"),
            std::string::npos);
  EXPECT_NE(load_patched(ps, [](safetensors::File&, nlohmann::json& j) { j["nets"][0]["layers"][1]["neuron"] = "signed"; })
                .find("signed spikes on an OUT layer"),
            std::string::npos);
  // The untouched files still load.
  EXPECT_EQ(load_patched(ps, [](safetensors::File&, nlohmann::json&) {}), "");
  EXPECT_EQ(load_patched(pp, [](safetensors::File&, nlohmann::json&) {}), "");
}
