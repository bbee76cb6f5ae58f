// Numerical hard cases of the float side and the host (issue 9, cases 1–6, 9, 12): the
// compositor of workloads/nerf/volrend.hpp and sim/render, the rounding rule of
// docs/numerics.md, calibration reports, and NaN/Inf rejected at load.
#include "compiler/ir/snn.hpp"
#include "compiler/passes/calibrate.hpp"
#include "sim/reference/reference_backend.hpp"
#include "sim/render/renderer.hpp"
#include "tests/robustness/helpers.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/safetensors.hpp"
#include "workloads/nerf/model.hpp"
#include "workloads/nerf/volrend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

using namespace spikenerf;
using isa::LayerKind;
using robust::error_of;
using robust::inputs;
namespace fs = std::filesystem;

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kMax = std::numeric_limits<float>::max();
const float kWhite[3] = {1, 1, 1};

struct Ray {
  std::vector<float> sigma, rgb, delta;
  void add(float s, float d, float r, float g, float b) {
    sigma.push_back(s);
    delta.push_back(d);
    rgb.insert(rgb.end(), {r, g, b});
  }
  int n() const { return static_cast<int>(sigma.size()); }
};
}  // namespace

// ---- case 1: σ·δ at its maximum and σ → ∞ ----
// α = −expm1(−σδ) is exactly 1 and the transmittance behind exactly 0, for σδ = ∞ (σ = ∞, or
// FLT_MAX·FLT_MAX overflowing), and for finite σδ beyond the point where exp(−σδ) rounds to 0.
TEST(HardCases, C01_AlphaIsExactlyOneAndTransmittanceZero) {
  for (const auto& [s, d] : std::vector<std::pair<float, float>>{{kInf, 1.f}, {kMax, kMax}, {kMax, 1e-30f}, {200.f, 1.f}}) {
    Ray r;
    r.add(s, d, 0.25f, 0.5f, 0.75f);
    r.add(3.f, 1.f, 1.f, 0.f, 0.f);  // fully hidden behind the first
    r.add(kInf, 1.f, 0.f, 1.f, 0.f);
    float out[3], w[3], acc = -1;
    nerf::composite(r.sigma.data(), r.rgb.data(), r.delta.data(), r.n(), kWhite, out, w, &acc);
    EXPECT_EQ(w[0], 1.f) << s << "·" << d;
    EXPECT_EQ(w[1], 0.f);
    EXPECT_EQ(w[2], 0.f);  // α = 1 times T = exp(−∞) = 0: no ∞·0
    EXPECT_EQ(acc, 1.f);
    EXPECT_EQ(out[0], 0.25f);
    EXPECT_EQ(out[1], 0.5f);
    EXPECT_EQ(out[2], 0.75f);
    const float t[3] = {2.5f, 3.f, 4.f};
    const render::Pixel px = render::composite_ray(r.sigma.data(), r.rgb.data(), t, r.delta.data(), r.n(), true, 6.0);
    EXPECT_EQ(px.acc, 1.0);
    EXPECT_EQ(px.depth, 2.5);  // all weight on the first sample; the background adds 0·far
  }
  // σ = ∞ with δ = 0 (a zero-length interval) is no NaN: the interval holds nothing.
  Ray z;
  z.add(kInf, 0.f, 0.f, 0.f, 0.f);
  z.add(std::nanf(""), 1.f, 0.f, 0.f, 0.f);  // NaN σ counts as 0 (it is rejected at load anyway)
  float out[3], acc = -1;
  nerf::composite<float>(z.sigma.data(), z.rgb.data(), z.delta.data(), z.n(), kWhite, out, nullptr, &acc);
  EXPECT_EQ(acc, 0.f);
  EXPECT_EQ(out[0], 1.f);
  // The same in float64 (the trainer's gradient check), and the backward pass stays finite.
  const double sd[2] = {std::numeric_limits<double>::infinity(), 1.0}, dd[2] = {1.0, 1.0};
  const double cd[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, bg[3] = {1, 1, 1}, dC[3] = {1, 1, 1};
  double od[3], wd[2], accd, dsig[2], drgb[6];
  nerf::composite(sd, cd, dd, 2, bg, od, wd, &accd);
  EXPECT_EQ(wd[0], 1.0);
  EXPECT_EQ(wd[1], 0.0);
  nerf::composite_backward(sd, cd, dd, 2, bg, dC, dsig, drgb);
  for (double g : dsig) EXPECT_TRUE(std::isfinite(g));
  for (double g : drgb) EXPECT_TRUE(std::isfinite(g));
}

// ---- case 2: an empty ray ----
TEST(HardCases, C02_EmptyRayGivesBackground) {
  for (bool white : {true, false}) {
    const float bgv = white ? 1.f : 0.f, bg[3] = {bgv, bgv, bgv};
    float out[3] = {-1, -1, -1}, acc = -1;
    nerf::composite<float>(nullptr, nullptr, nullptr, 0, bg, out, nullptr, &acc);  // no samples
    EXPECT_EQ(acc, 0.f);
    for (float c : out) EXPECT_EQ(c, bgv);
    const render::Pixel p0 = render::composite_ray(nullptr, nullptr, nullptr, nullptr, 0, white, 6.0);
    EXPECT_EQ(p0.acc, 0.0);
    EXPECT_EQ(p0.depth, 6.0);  // finite: the background sits at far
    for (double c : p0.rgb) EXPECT_EQ(c, bgv);
    // A miss: samples, but all empty (σ = 0, or negative raw σ before the ReLU).
    Ray r;
    for (int i = 0; i < 8; ++i) r.add(i % 2 ? 0.f : -3.f, 0.5f, 0.3f, 0.6f, 0.9f);
    const float t[8] = {2, 2.5, 3, 3.5, 4, 4.5, 5, 5.5};
    const render::Pixel p1 = render::composite_ray(r.sigma.data(), r.rgb.data(), t, r.delta.data(), r.n(), white, 6.0);
    EXPECT_EQ(p1.acc, 0.0);
    EXPECT_EQ(p1.depth, 6.0);
    for (double c : p1.rgb) EXPECT_EQ(c, bgv);
  }
}

// ---- case 3: 1024 steps at zero density: T stays exactly 1 ----
// After 1024 empty samples a fully opaque one still gets weight exactly 1.
TEST(HardCases, C03_ZeroDensityKeepsTransmittanceExactlyOne) {
  Ray r;
  for (int i = 0; i < 1024; ++i) r.add(0.f, 1.f / 256, 0.f, 0.f, 0.f);
  r.add(kInf, 1.f, 0.2f, 0.4f, 0.6f);
  std::vector<float> w(static_cast<size_t>(r.n()));
  float out[3], acc;
  nerf::composite(r.sigma.data(), r.rgb.data(), r.delta.data(), r.n(), kWhite, out, w.data(), &acc);
  for (int i = 0; i < 1024; ++i) ASSERT_EQ(w[static_cast<size_t>(i)], 0.f);
  EXPECT_EQ(w[1024], 1.f);
  EXPECT_EQ(acc, 1.f);
  EXPECT_EQ(out[0], 0.2f);
}

// ---- case 4 (float side): the compositor's cut is where exp(logT) underflows ----
// The fixed backends' cut is covered in test_hard_fixed.cpp (C04). Here: with σδ summing to
// exactly 103 and 104 before the last sample, float exp(−103) is a subnormal > 0 and exp(−104)
// rounds to 0: the last sample gets a positive weight in the first case and exactly 0 in the
// second; never NaN, never negative.
TEST(HardCases, C04_CompositorWeightAtTheUnderflowCut) {
  for (const auto& [L, positive] : std::vector<std::pair<float, bool>>{{103.f, true}, {104.f, false}}) {
    Ray r;
    r.add(L, 1.f, 0.f, 0.f, 0.f);
    r.add(kInf, 1.f, 1.f, 1.f, 1.f);
    float w[2], out[3], acc;
    nerf::composite(r.sigma.data(), r.rgb.data(), r.delta.data(), r.n(), kWhite, out, w, &acc);
    EXPECT_EQ(w[1] > 0.f, positive) << "logT = -" << L << ": w = " << w[1];
    EXPECT_GE(w[1], 0.f);
    EXPECT_TRUE(std::isfinite(acc));
    EXPECT_LE(acc, 1.f);
  }
}

// ---- case 5: exp/LUT edges ----
// The datapath has no exp LUT (ETS works in log space, docs/isa.md), so the only exp is the
// host compositor's: argument 0 (T = 1 exactly, α = 0 exactly), the smallest positive result,
// just past the point it rounds to zero, and a negative argument (negative σδ, i.e. a raw σ
// below 0 that the ReLU should have removed) which must not brighten the pixel.
TEST(HardCases, C05_ExpEdgesInTheCompositor) {
  // exp(0): an interval of zero optical depth has α = 0 and leaves T = 1.
  EXPECT_EQ(nerf::optical_depth(0.f, 1.f), 0.f);
  EXPECT_EQ(-std::expm1(-0.f), 0.f);
  // Last positive and first zero of exp in float: e^−103.97 is the last subnormal step.
  EXPECT_GT(std::exp(-103.f), 0.f);
  EXPECT_EQ(std::exp(-104.f), 0.f);
  // Negative σ or δ: optical depth 0, never negative, so T never exceeds 1 and α is never < 0.
  for (const auto& [s, d] : std::vector<std::pair<float, float>>{{-1.f, 1.f}, {1.f, -1.f}, {-kInf, 1.f}, {-kMax, -kMax}})
    EXPECT_EQ(nerf::optical_depth(s, d), 0.f) << s << " " << d;
  Ray r;
  r.add(-50.f, 1.f, 0.f, 0.f, 0.f);
  r.add(1.f, -5.f, 0.f, 0.f, 0.f);
  r.add(kInf, 1.f, 0.5f, 0.5f, 0.5f);
  float w[3], out[3], acc;
  nerf::composite(r.sigma.data(), r.rgb.data(), r.delta.data(), r.n(), kWhite, out, w, &acc);
  EXPECT_EQ(w[0], 0.f);
  EXPECT_EQ(w[1], 0.f);
  EXPECT_EQ(w[2], 1.f);  // T stayed exactly 1: the negative arguments did not make it 1+
  EXPECT_EQ(out[0], 0.5f);
}

// ---- case 6: rounding ties (docs/numerics.md: round half away from zero, then clamp) ----
// There are no rounding shifts in the datapath (every datapath operation is an exact integer
// add, compare or subtract); the rounding happens on the host, in num::round_clamp and its
// users to_rate and to_delta, and in the compiler's weight, bias and tau quantisation through
// the same function.
TEST(HardCases, C06_RoundingTiesPositiveAndNegative) {
  constexpr int64_t big = int64_t{1} << 62;
  for (const auto& [x, r] : std::vector<std::pair<double, int64_t>>{
           {0.5, 1}, {-0.5, -1}, {1.5, 2}, {-1.5, -2}, {2.5, 3}, {-2.5, -3}, {0.0, 0}, {-0.0, 0},
           {1.4999999999999998, 1}, {-1.4999999999999998, -1},
           // Just below one half: |x| + 0.5 rounds up to 1.0 in float64, so a floor(|x| + 0.5)
           // implementation gets this wrong.
           {0.49999999999999994, 0}, {-0.49999999999999994, 0},
           // Odd integers above 2^52 are exact and must stay put (|x| + 0.5 is not representable).
           {4503599627370497.0, 4503599627370497}, {-4503599627370497.0, -4503599627370497}})
    EXPECT_EQ(num::round_clamp(x, -big, big), r) << std::hexfloat << x;
  // Clamps: to the range, including ±∞; NaN is the caller's to reject (quantize_inputs does).
  EXPECT_EQ(num::round_clamp(9.5, -3, 7), 7);
  EXPECT_EQ(num::round_clamp(-9.5, -3, 7), -3);
  EXPECT_EQ(num::round_clamp(std::numeric_limits<double>::infinity(), -3, 7), 7);
  EXPECT_EQ(num::round_clamp(-std::numeric_limits<double>::infinity(), -3, 7), -3);
  // Rates: x·2^31 exactly on a tie, both signs; ±1 clamps to ±(2^31 − 1).
  for (int64_t k : {int64_t{0}, int64_t{1}, int64_t{2}, int64_t{1000}, (int64_t{1} << 30) + 7}) {
    const double tie = (static_cast<double>(k) + 0.5) / 2147483648.0;
    EXPECT_EQ(num::to_rate(tie), k + 1) << k;
    EXPECT_EQ(num::to_rate(-tie), -(k + 1)) << k;
  }
  EXPECT_EQ(num::to_rate(1.0), num::kRateMax);
  EXPECT_EQ(num::to_rate(-1.0), -num::kRateMax);
  EXPECT_EQ(num::to_rate(1e300), num::kRateMax);
  // δ in Q4.12: ties up, negative clamps to 0, the largest to 0xFFFF.
  EXPECT_EQ(num::to_delta(0.5 / 4096), 1);
  EXPECT_EQ(num::to_delta(2.5 / 4096), 3);
  EXPECT_EQ(num::to_delta(-0.5 / 4096), 0);
  EXPECT_EQ(num::to_delta(-3.0), 0);
  EXPECT_EQ(num::to_delta(65535.5 / 4096), 0xFFFF);
  EXPECT_EQ(num::to_delta(1e30), 0xFFFF);
}

// ---- case 9: calibration saturation and a layer below one spike in T steps ----
namespace {
// input → a (IF) → deep (IF, weight 1e-4) → out (OUT, σ and rgb). TCL clips: a at 10, deep at 1.
passes::AnnGraph calib_graph() {
  passes::AnnGraph g;
  auto& n = g.net;
  n.n_inputs = 1;
  n.groups.push_back({"x_id", 0, 1, 1.0});
  auto layer = [](const char* name, ir::SnnLayerKind k, int n_out, ir::SnnSegment s, double w) {
    ir::SnnLayer L;
    L.name = name;
    L.kind = k;
    L.n_out = n_out;
    L.src.push_back(s);
    L.W = ir::MatrixXd::Constant(s.n, n_out, w);
    L.b = Eigen::VectorXd::Zero(n_out);
    return L;
  };
  n.layers.push_back(layer("a", ir::SnnLayerKind::IF, 1, {ir::SegSource::INPUT, 0, 0, 1, ""}, 1.0));
  n.layers.push_back(layer("deep", ir::SnnLayerKind::IF, 1, {ir::SegSource::LAYER, 0, 0, 1, ""}, 1e-4));
  n.layers.push_back(layer("out", ir::SnnLayerKind::OUT, 4, {ir::SegSource::LAYER, 1, 0, 1, ""}, 1.0));
  n.out = {2, 0, 2, 1};
  g.alpha = {10.0, 1.0, std::numeric_limits<double>::infinity()};
  ir::verify(n, "calib_graph");
  return g;
}
}  // namespace

TEST(HardCases, C09_CalibrationReportsSaturationAndSilentLayers) {
  const passes::AnnGraph g = calib_graph();
  Eigen::MatrixXd x(1001, 1);
  for (int k = 0; k < 1000; ++k) x(k, 0) = (k + 1) / 1000.0;
  x(1000, 0) = 5.0;  // one outlier above the 99.9th percentile
  const passes::Calibration c = passes::calibrate(g, x, passes::LambdaMethod::P99_9, 256);
  ASSERT_EQ(c.layers.size(), 3u);
  EXPECT_EQ(c.layers[0].max, 5.0);
  EXPECT_LT(c.layers[0].lambda, 5.0);
  EXPECT_GT(c.layers[0].frac_saturated, 0.0);  // the outlier fires at rate 1 and loses 5 − λ
  EXPECT_LE(c.layers[0].frac_saturated, 2.0 / 1001);
  // With the TCL clip as λ, the deep layer's largest activation 5e-4 is below λ/T = 1/256:
  // every activation is under one spike in T steps, and that is reported.
  const passes::Calibration t = passes::calibrate(g, x, passes::LambdaMethod::TCL, 256);
  EXPECT_EQ(t.layers[1].lambda, 1.0);
  EXPECT_TRUE(t.layers[1].silent_at_T);
  EXPECT_EQ(t.layers[1].frac_sub_step, t.layers[1].frac_nonzero);
  EXPECT_FALSE(t.layers[0].silent_at_T);
  const nlohmann::json j = passes::to_json(t);
  EXPECT_NE(j.dump().find("silent_at_T"), std::string::npos);
}

// What the calibration report predicts, on the spiking side: an IF neuron whose input per step
// is above V_th fires at rate exactly 1 (it cannot fire more), and one whose input is below
// V_th/T fires nothing in T steps — the boundary is exact (bias 3/1024 vs 4/1024 at T = 256).
TEST(HardCases, C09_SaturatedRateIsOneAndSubStepRateIsSilent) {
  robust::Layer l0{LayerKind::IF, 3, 10, {inputs(0, 1)}, {0, 0, 0}, {2560, 3, 4}};
  robust::Layer out{LayerKind::OUT, 4, 0, {robust::from(0, 0, 3)}, {0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 0, 0, 0}};
  robust::NetOptions o;
  o.T = o.t_temp = 256;
  o.sigma_layer = o.rgb_layer = 1;
  o.rgb_neuron = 1;
  const isa::Program p = robust::program(1, {l0, out}, o);
  sim::SampleBatch b;
  b.n_rays = b.samples_per_ray = 1;
  b.n_inputs = 1;
  b.inputs = {0.f};
  b.delta = {0.f};
  b.sample_id = {1};
  sim::GoldenBackend g(p);
  const sim::BackendResult rg = g.run(b);
  EXPECT_EQ(rg.raw, (std::vector<int64_t>{0, 256, 0, 1}));
  sim::ReferenceBackend ref(robust::snn_of(p));
  const sim::BackendResult rr = ref.run(b);
  EXPECT_DOUBLE_EQ(rr.values[1], 1.0);  // rate 1
  EXPECT_DOUBLE_EQ(rr.values[2], 0.0);  // silent
  EXPECT_DOUBLE_EQ(rr.values[3], 1.0 / 256);
}

// ---- case 12: NaN or Inf in weights, inputs or poses: rejected at load ----
namespace {
// Replaces element 0 of tensor `name` (F32 or F64) by `v` and writes the file back.
void poison(const std::string& path, const std::string& name, double v) {
  safetensors::File f = safetensors::read(path);
  auto& t = f.tensors.at(name);
  if (t.dtype == safetensors::DType::F32) {
    const float x = static_cast<float>(v);
    std::memcpy(t.data.data(), &x, 4);
  } else {
    std::memcpy(t.data.data(), &v, 8);
  }
  safetensors::write(path, f);
}
std::vector<std::string> float_tensors(const std::string& path) {
  std::vector<std::string> v;
  for (const auto& [n, t] : safetensors::read(path).tensors)
    if ((t.dtype == safetensors::DType::F32 || t.dtype == safetensors::DType::F64) && !t.data.empty()) v.push_back(n);
  return v;
}
}  // namespace

TEST(HardCases, C12_NonFiniteModelWeightsRejectedAtLoad) {
  const std::string dir = robust::temp_dir("nan_model");
  nerf::Model m;
  m.pe = {2, 1, true};
  m.coarse = nerf::make_network(nerf::preset("tiny"), m.pe, 600.f, 3);
  const std::string good = dir + "/good.safetensors", bad = dir + "/bad.safetensors";
  nerf::save_model(good, m);
  ASSERT_NO_THROW(nerf::load_model(good));
  const auto names = float_tensors(good);
  ASSERT_FALSE(names.empty());
  for (const std::string& n : names)
    for (double v : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
      fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
      poison(bad, n, v);
      const std::string msg = error_of([&] { nerf::load_model(bad); });
      EXPECT_NE(msg.find(bad), std::string::npos) << n << ": " << msg;
    }
  fs::remove_all(dir);
}

TEST(HardCases, C12_NonFiniteSnnWeightsRejectedAtLoad) {
  const std::string dir = robust::temp_dir("nan_snn");
  robust::NetOptions o;
  o.T = o.t_temp = 4;
  o.rgb_neuron = 1;
  const isa::Program p = robust::program(2, {{LayerKind::OUT, 4, 3, {inputs(0, 2)}, {1, 2, 3, 4, 5, 6, 7, 8}, {1, 2, 3, 4}}}, o);
  ir::SnnModel m = robust::snn_of(p);
  const std::string good = dir + "/good.snn", bad = dir + "/bad.snn";
  ir::save_snn(good, m);
  ASSERT_NO_THROW(ir::load_snn(good));
  const auto names = float_tensors(good);
  ASSERT_FALSE(names.empty());
  for (const std::string& n : names)
    for (double v : {std::nan(""), std::numeric_limits<double>::infinity()}) {
      fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
      poison(bad, n, v);
      const std::string msg = error_of([&] { ir::load_snn(bad); });
      EXPECT_NE(msg.find(bad), std::string::npos) << n << ": " << msg;
    }
  fs::remove_all(dir);
}

TEST(HardCases, C12_NonFiniteInputsNeverReachAnImage) {
  robust::NetOptions o;
  o.T = o.t_temp = 4;
  o.rgb_neuron = 1;
  const isa::Program p = robust::program(2, {{LayerKind::OUT, 4, 3, {inputs(0, 2)}, {1, 2, 3, 4, 5, 6, 7, 8}, {1, 2, 3, 4}}}, o);
  sim::SampleBatch b;
  b.n_rays = 1;
  b.samples_per_ray = 2;
  b.n_inputs = 2;
  b.inputs = {0.1f, 0.2f, std::nanf(""), 0.3f};
  b.delta = {0.1f, 0.1f};
  b.sample_id = {1, 2};
  EXPECT_NE(error_of([&] { sim::quantize_inputs(b, p); }).find("input 0 of sample 1 is NaN"), std::string::npos);
  b.inputs[2] = 0.5f;
  b.delta[1] = std::nanf("");
  EXPECT_NE(error_of([&] { sim::quantize_inputs(b, p); }).find("delta of sample 1 is NaN"), std::string::npos);
  // ±∞ inputs clamp to the largest rate (and ∞ δ to 0xFFFF): the output stays finite.
  b.inputs = {kInf, -kInf, kInf, 0.f};
  b.delta = {kInf, 0.f};
  sim::GoldenBackend g(p);
  const sim::BackendResult r = g.run(b);
  for (double v : r.values) EXPECT_TRUE(std::isfinite(v));
  sim::ReferenceBackend ref(robust::snn_of(p));
  EXPECT_NE(error_of([&] {
              sim::SampleBatch n = b;
              n.inputs[0] = std::nanf("");
              ref.run(n);
            }),
            "");
}

TEST(HardCases, C12_NonFinitePosesRejectedAtLoad) {
  const std::string dir = robust::temp_dir("nan_pose");
  const std::string base = R"({"camera_angle_x": 0.69, "frames": [{"file_path": "./train/r_0", "transform_matrix":
      [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, X], [0, 0, 0, 1]]}]})";
  for (const char* bad : {"NaN", "Infinity", "-Infinity", "1e999"}) {
    std::string s = base;
    s.replace(s.find('X'), 1, bad);
    write_file_atomic(dir + "/transforms_train.json", s);
    const std::string msg = error_of([&] { dataset::load_dataset(dir, "train"); });
    EXPECT_NE(msg.find("transforms_train.json"), std::string::npos) << bad << ": " << msg;
    if (std::string(bad) != "1e999") {  // Python's tokens are reported by field
      EXPECT_NE(msg.find("frames[0].transform_matrix[2][3]"), std::string::npos) << bad << ": " << msg;
    }
  }
  std::string s = base;
  s.replace(s.find('X'), 1, "0");
  s.replace(s.find("0.69"), 4, "NaN");
  write_file_atomic(dir + "/transforms_train.json", s);
  EXPECT_NE(error_of([&] { dataset::load_dataset(dir, "train"); }).find("camera_angle_x"), std::string::npos);
  fs::remove_all(dir);
}

// A non-finite ray (a pose that slipped through, or a caller's bug) stops the render with an
// error instead of producing a NaN pixel.
TEST(HardCases, C12_NonFiniteRaysNeverReachAnImage) {
  render::RenderSettings s;
  s.pe = {0, 0, true};  // 3 + 3 inputs
  s.n_coarse = 4;
  robust::NetOptions o;
  o.T = o.t_temp = 4;
  o.rgb_neuron = 1;
  const isa::Program p = robust::program(6, {{LayerKind::OUT, 4, 3, {inputs(0, 6)}, std::vector<int16_t>(24, 1), {1, 2, 3, 4}}}, o);
  sim::GoldenBackend g(p);
  render::RenderOptions opt;
  opt.threads = 1;
  std::vector<render::RayIn> rays(3);
  for (auto& r : rays) {
    r.o[0] = r.o[1] = 0;
    r.o[2] = 4;
    r.d[0] = r.d[1] = 0;
    r.d[2] = -1;
  }
  ASSERT_NO_THROW(render::render_rays(rays, s, {&g}, {}, opt));
  for (float bad : {std::nanf(""), kInf, -kInf}) {
    auto r2 = rays;
    r2[2].d[1] = bad;
    EXPECT_NE(error_of([&] { render::render_rays(r2, s, {&g}, {}, opt); }), "") << "direction " << bad;
    r2 = rays;
    r2[1].o[0] = bad;
    if (std::isnan(bad)) {
      EXPECT_NE(error_of([&] { render::render_rays(r2, s, {&g}, {}, opt); }), "") << "origin " << bad;
    } else {
      // An infinite origin reaches the encoder as an infinite input, which the fixed-point
      // host path clamps to the largest rate (docs/numerics.md): the pixel stays finite.
      const render::RenderOutput out = render::render_rays(r2, s, {&g}, {}, opt);
      for (const auto& px : out.pixels) {
        for (double c : px.rgb) EXPECT_TRUE(std::isfinite(c)) << "origin " << bad;
        EXPECT_TRUE(std::isfinite(px.depth) && std::isfinite(px.acc)) << "origin " << bad;
      }
    }
  }
}
