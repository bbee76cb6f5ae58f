// Same numbers on every build (issue 15, acceptance 6). One small spheres crop through the
// whole host path that feeds the quantiser and golden: a tiny dataset (ground truth), the
// shipped tiny spheres model's calibration (λ per layer), conversion and compilation (the program file),
// ray sampling o + t·d and positional encoding (the float inputs the backend receives), golden's
// raw accumulators and t_act, and the composited pixels. Each stage's bits are hashed and
// compared with tests/sim_golden/data/repro_spheres_crop.json, written once by a release build
// with -march=native. CI runs this in the release build and in the ASan + UBSan build
// (scripts/sanitize, -DSPIKENERF_NATIVE=OFF); docs/verification.md gives the one-off check with
// a plain portable build. A stage that differs names itself.
//
// To rewrite the reference (only after a deliberate change of the numerics):
//   SPIKENERF_REPRO_WRITE=1 build/tests/test_sim_golden --gtest_filter='Repro.*'
#include "arch/src/spec.hpp"
#include "compiler/isa/program_io.hpp"
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "compiler/passes/pipeline.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/render/frame.hpp"
#include "sim/render/parse.hpp"
#include "sim/render/renderer.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/scenes/scene.hpp"
#include "spikenerf_paths.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace spikenerf;

namespace {

// FNV-1a, 64 bit, over the bytes of each value fed in.
struct Digest {
  uint64_t h = 1469598103934665603ull;
  uint64_t n = 0;  // values fed
  void bytes(const void* p, size_t len) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < len; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  template <typename T>
  void add(const T& v) {
    bytes(&v, sizeof v);
    ++n;
  }
  template <typename T>
  void add_all(const std::vector<T>& v) {
    for (const T& x : v) add(x);
  }
  std::string hex() const { return fmt::format("{:016x}", h); }
};

// Golden, recording what it is given (the float inputs after sampling and encoding, δ, ids) and
// what it returns (raw accumulators and t_act).
class RecordingGolden : public sim::Backend {
 public:
  explicit RecordingGolden(const isa::Program& p) : g_(p) {}
  std::string name() const override { return "golden"; }
  sim::BackendResult run(const sim::SampleBatch& b) override {
    inputs.add_all(b.inputs);
    inputs.add_all(b.delta);
    inputs.add_all(b.sample_id);
    sim::BackendResult r = g_.run(b);
    raw.add_all(r.raw);
    raw.add_all(r.t_actual);
    return r;
  }
  Digest inputs, raw;

 private:
  sim::GoldenBackend g_;
};

std::map<std::string, std::string> run_crop() {
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("spikenerf_repro_{}", ::getpid());
  std::filesystem::remove_all(dir);
  const std::string data = (dir / "scene").string();
  dataset::DatasetSpec ds;  // 32×32 (the tiny model's resolution), 4 training views, 1 test view
  ds.res = 32;
  ds.n_train = 4;
  ds.n_val = ds.n_test = 1;
  ds.threads = 1;
  dataset::write_dataset(*scenes::make_scene("spheres"), data, ds);

  const nerf::Model ann = nerf::load_model(std::string(SPIKENERF_SOURCE_DIR) + "/workloads/models/tiny.safetensors");
  const auto calib = passes::calibration_inputs(ann, data, 1, 64, 4096, 7);
  passes::ConvertSpec spec;
  spec.T = 16;
  spec.t_temp = 8;
  const ir::SnnModel snn = passes::convert(ann, calib, spec);
  Digest lam;
  for (const auto& net : snn.nets) {
    for (const auto& g : net.groups) lam.add(g.lambda);
    for (const auto& l : net.layers) lam.add(l.lambda);
  }
  const isa::Program prog = passes::compile_snn(snn, arch::load_arch_named("default"));
  Digest pf;
  const std::string bytes = isa::serialize_program(prog);
  pf.bytes(bytes.data(), bytes.size());
  pf.n = bytes.size();

  const dataset::Dataset test = dataset::load_dataset(data, "test");
  const auto rays = render::window_rays(test.cams.at(0), 0, render::resolve_crop({14, 14, 4, 4}, test.width(), test.height()));
  RecordingGolden g(prog);
  render::RenderOptions opt;
  opt.threads = 1;
  opt.packet_rays = 8;
  const render::RenderOutput out = render::render_rays(rays, render::settings_from_program(prog, "repro"), {&g}, {}, opt);
  Digest px;
  for (const auto& p : out.pixels) {
    for (double c : p.rgb) px.add(c);
    px.add(p.depth);
    px.add(p.acc);
  }
  std::filesystem::remove_all(dir);
  auto entry = [](const Digest& d) { return fmt::format("{} ({} values)", d.hex(), d.n); };
  return {{"1_calibration_lambda", entry(lam)}, {"2_program_file", fmt::format("{} ({} bytes)", pf.hex(), pf.n)},
          {"3_sampling_encoding_inputs", entry(g.inputs)}, {"4_golden_raw_t_act", entry(g.raw)},
          {"5_pixels", entry(px)}};
}

}  // namespace

TEST(Repro, SpheresCropIsBitIdenticalToTheCommittedReference) {
  const std::string ref_path = std::string(SPIKENERF_SOURCE_DIR) + "/tests/sim_golden/data/repro_spheres_crop.json";
  const auto got = run_crop();
  if (const char* w = std::getenv("SPIKENERF_REPRO_WRITE"); w && std::string(w) == "1") {
    nlohmann::ordered_json j;
    j["what"] = "tests/sim_golden/test_repro_build.cpp: FNV-1a digests of each stage, spheres (tiny model, 32×32) test view 0, crop 14,14,4,4";
    for (const auto& [k, v] : got) j["stages"][k] = v;
    write_file_atomic(ref_path, j.dump(2) + "\n");
    GTEST_SKIP() << "wrote " << ref_path;
  }
  std::ifstream f(ref_path);
  ASSERT_TRUE(f) << ref_path << ": reference missing";
  std::stringstream ss;
  ss << f.rdbuf();
  const auto ref = nlohmann::json::parse(ss.str())["stages"];
  ASSERT_EQ(ref.size(), got.size());
  for (const auto& [k, v] : got) EXPECT_EQ(v, ref.at(k).get<std::string>()) << "stage " << k << " differs from " << ref_path;
}
