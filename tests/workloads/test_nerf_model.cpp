// NeRF model: PE order, presets, Eq. 22, forward shapes and TCL, and the model file reader.
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/safetensors.hpp"
#include "workloads/nerf/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace spikenerf;
using namespace spikenerf::nerf;

namespace {
std::string tmp(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("spikenerf_test_nerf_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return (d / name).string();
}
Model small_model() {
  Model m;
  m.preset = "tiny";
  m.coarse = make_network(preset("tiny"), m.pe, 600.f, 3);
  m.n_coarse = 16;
  return m;
}
}  // namespace

TEST(NerfModel, PositionalEncodingOrderIsNerfPytorch) {
  const float p[3] = {0.5f, -1.f, 2.f};
  float out[3 + 6 * 2];
  encode(p, 2, true, out);
  EXPECT_FLOAT_EQ(out[0], 0.5f);
  EXPECT_FLOAT_EQ(out[2], 2.f);
  EXPECT_FLOAT_EQ(out[3], std::sin(0.5f));   // sin(2^0 x)
  EXPECT_FLOAT_EQ(out[5], std::sin(2.f));    // sin(2^0 z)
  EXPECT_FLOAT_EQ(out[6], std::cos(0.5f));   // cos(2^0 x)
  EXPECT_FLOAT_EQ(out[9], std::sin(1.f));    // sin(2^1 x)
  EXPECT_FLOAT_EQ(out[14], std::cos(4.f));   // cos(2^1 z)
  PEConfig pe;
  EXPECT_EQ(pe.n_x(), 63);
  EXPECT_EQ(pe.n_d(), 27);
}

TEST(NerfModel, PresetsAndEq22) {
  PEConfig pe;
  const Network v = make_network(preset("vanilla"), pe, 600.f, 0);
  ASSERT_EQ(v.trunk.size(), 8u);
  EXPECT_EQ(v.trunk[5].in(), 63 + 256);  // skip into the 6th layer
  // Eq. 22: 63·256 + 4·256² + (256+63)·256 + 2·256² + 256·1 + 256² + (256+27)·128 + 128·3
  const uint64_t want = 63 * 256 + 4 * 65536 + 319 * 256 + 2 * 65536 + 256 + 65536 + 283 * 128 + 128 * 3;
  EXPECT_EQ(macs_per_sample(v), want);
  EXPECT_EQ(make_network(preset("case_a"), pe, 1.f, 0).trunk[0].out(), 384);
  EXPECT_EQ(make_network(preset("case_b"), pe, 1.f, 0).trunk[0].out(), 128);
  EXPECT_EQ(make_network(preset("case_c"), pe, 1.f, 0).trunk.size(), 10u);
  EXPECT_EQ(make_network(preset("case_d"), pe, 1.f, 0).trunk.size(), 6u);
  EXPECT_THROW(preset("huge"), Error);
  for (const auto& n : preset_names()) EXPECT_NO_THROW(preset(n));
}

TEST(NerfModel, ForwardShapesAndClipping) {
  Model m = small_model();
  MatrixXf gx = MatrixXf::Random(5, m.pe.n_x()) * 3.f, gd = MatrixXf::Random(5, m.pe.n_d());
  std::vector<MatrixXf> hidden;
  const MatrixXf out = forward(m.coarse, gx, gd, &hidden);
  EXPECT_EQ(out.rows(), 5);
  EXPECT_EQ(out.cols(), 4);
  ASSERT_EQ(hidden.size(), m.coarse.alpha.size());
  // with α tiny every positive unit is clipped to exactly α
  for (auto& a : m.coarse.alpha) a = 0.01f;
  forward(m.coarse, gx, gd, &hidden);
  for (const auto& h : hidden) {
    EXPECT_LE(h.maxCoeff(), 0.01f);
    EXPECT_GE(h.minCoeff(), 0.f);
  }
  EXPECT_THROW(forward(m.coarse, gd, gd), Error);
}

TEST(NerfModel, SaveLoadRoundTrip) {
  Model m = small_model();
  m.n_fine = 8;
  m.fine = make_network(preset("tiny"), m.pe, 600.f, 4);
  m.grid = OccupancyGrid(8, {-1.5f, -1.5f, -1.5f}, {1.5f, 1.5f, 1.5f}, true);
  m.grid->occ[3] = 0;
  m.provenance = {{"seed", 3}, {"psnr_val", 21.5}};
  const auto p = tmp("rt.safetensors");
  save_model(p, m);
  const Model r = load_model(p);
  EXPECT_EQ(r.preset, "tiny");
  EXPECT_EQ(r.n_fine, 8);
  ASSERT_TRUE(r.fine.has_value());
  EXPECT_EQ(r.coarse.trunk[1].W, m.coarse.trunk[1].W);
  EXPECT_EQ(r.fine->rgb.b, m.fine->rgb.b);
  EXPECT_EQ(r.coarse.alpha, m.coarse.alpha);
  ASSERT_TRUE(r.grid.has_value());
  EXPECT_EQ(r.grid->occ, m.grid->occ);
  EXPECT_EQ(r.provenance["psnr_val"].get<double>(), 21.5);
}

namespace {
// Writes a copy of a valid model with one thing changed and expects a clear error containing `what`.
void expect_rejected(const std::function<void(safetensors::File&)>& edit, const std::string& what) {
  Model m = small_model();
  const auto p = tmp("bad.safetensors");
  save_model(p, m);
  auto f = safetensors::read(p);
  edit(f);
  safetensors::write(p, f);
  try {
    load_model(p);
    ADD_FAILURE() << "accepted a model with " << what;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "message does not name the file: " << e.what();
  }
}
}  // namespace

TEST(NerfModel, LoadRejectsBadFiles) {
  expect_rejected([](safetensors::File& f) { f.metadata["version"] = "99"; }, "version");
  expect_rejected([](safetensors::File& f) { f.metadata.erase("model"); }, "model");
  expect_rejected([](safetensors::File& f) { f.metadata["model"] = "{not json"; }, "JSON");
  expect_rejected(
      [](safetensors::File& f) {
        auto v = f.tensors["coarse.trunk.1.weight"].as_f32("w");
        v[7] = std::nanf("");
        f.tensors["coarse.trunk.1.weight"] = safetensors::Tensor::from_f32(f.tensors["coarse.trunk.1.weight"].shape, v);
      },
      "non-finite");
  expect_rejected(
      [](safetensors::File& f) {
        auto v = f.tensors["coarse.rgb.weight"].as_f32("w");
        v.resize(v.size() - 32);
        f.tensors["coarse.rgb.weight"] = safetensors::Tensor::from_f32({2, 32}, v);
      },
      "shape");
  expect_rejected(
      [](safetensors::File& f) {
        auto j = nlohmann::json::parse(f.metadata["model"]);
        j["coarse"]["width"] = 48;
        f.metadata["model"] = j.dump();
      },
      "shape");
  expect_rejected([](safetensors::File& f) { f.tensors.erase("coarse.sigma.bias"); }, "coarse.sigma.bias");
  expect_rejected(
      [](safetensors::File& f) {
        auto j = nlohmann::json::parse(f.metadata["model"]);
        j["coarse"]["alpha"][0] = 1.0;
        f.metadata["model"] = j.dump();
      },
      "alpha");
  // a bad header is the safetensors reader's error, with the file name
  const auto p = tmp("garbage.safetensors");
  write_file_atomic(p, std::string("\x10\0\0\0\0\0\0\0[1,2]", 13));
  EXPECT_THROW(load_model(p), Error);
}
