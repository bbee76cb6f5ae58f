// One ReferenceBackend serves every render thread (cli/cmd_render.cpp hands the same pointer to
// each worker), so run() must keep no shared mutable state. A shared scratch buffer or spike list
// shows up here as a heap error or a data race under the sanitizer build (SPIKENERF_SANITIZE),
// and as outputs that differ from a serial run without it.
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/convert.hpp"
#include "sim/reference/reference_backend.hpp"
#include "sim/render/renderer.hpp"
#include "tests/sim_reference/helpers.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

using namespace spikenerf;
using namespace spikenerf::testing;

namespace {

constexpr int kThreads = 4;

// A converted small NeRF (width 48, so spike lists are long enough to reallocate if shared),
// T = 48 with ETS at T_temp = 16.
ir::SnnModel small_snn(const std::string& coding) {
  const auto g = passes::ann_graph(small_nerf(false, 11, 48), small_pe(), "coarse");
  const auto cal = passes::calibrate(g, inputs(256, 5), passes::LambdaMethod::MAX, 48);
  return model_of(passes::convert_network(g, cal, true), 48, 16, coding);
}

// Packets of 3 rays × 8 samples at distinct points and sample ids.
std::vector<sim::SampleBatch> packets(int n) {
  std::vector<sim::SampleBatch> v;
  for (int p = 0; p < n; ++p) {
    const auto x = inputs(24, 100 + static_cast<uint32_t>(p));
    std::vector<float> xf;
    for (int s = 0; s < x.rows(); ++s)
      for (int i = 0; i < 18; ++i) xf.push_back(static_cast<float>(x(s, i)));
    auto b = batch_of(18, xf, std::vector<float>(24, 0.05f), 3);
    for (auto& id : b.sample_id) id += 100u * static_cast<uint32_t>(p);
    v.push_back(std::move(b));
  }
  return v;
}

void expect_same(const sim::BackendResult& a, const sim::BackendResult& b, const std::string& what) {
  EXPECT_EQ(a.values, b.values) << what;
  EXPECT_EQ(a.t_actual, b.t_actual) << what;
  EXPECT_EQ(a.counters.ac, b.counters.ac) << what;
  EXPECT_EQ(a.counters.spikes, b.counters.spikes) << what;
  EXPECT_EQ(a.counters.ets_stopped, b.counters.ets_stopped) << what;
  EXPECT_EQ(a.counters.spikes_per_layer, b.counters.spikes_per_layer) << what;
}

}  // namespace

TEST(Threads, OneBackendServesManyThreadsBitExactly) {
  for (const std::string coding : {"poisson", "deterministic"}) {
    const sim::ReferenceBackend be(small_snn(coding));
    const auto in = packets(12);
    std::vector<sim::BackendResult> serial;
    for (const auto& b : in) serial.push_back(be.simulate(b, nullptr));
    ASSERT_GT(serial[0].counters.spikes, 0u) << "the network must spike for the test to mean anything";
    ASSERT_GT(serial[0].counters.ets_stopped + serial[0].counters.ets_continued, 0u);
    // Every thread runs every packet, each starting at a different one, with and without stats.
    std::vector<std::vector<sim::BackendResult>> got(kThreads);
    std::vector<std::thread> th;
    for (int t = 0; t < kThreads; ++t)
      th.emplace_back([&, t] {
        sim::ReferenceStats rs;
        for (size_t k = 0; k < in.size(); ++k) {
          const size_t p = (k + static_cast<size_t>(t) * 3) % in.size();
          got[static_cast<size_t>(t)].push_back(be.simulate(in[p], t % 2 ? &rs : nullptr));
        }
      });
    for (auto& x : th) x.join();
    for (int t = 0; t < kThreads; ++t)
      for (size_t k = 0; k < in.size(); ++k) {
        const size_t p = (k + static_cast<size_t>(t) * 3) % in.size();
        expect_same(got[static_cast<size_t>(t)][k], serial[p], coding + " thread " + std::to_string(t) + " packet " + std::to_string(p));
      }
  }
}

TEST(Threads, RendererSharingOneBackendMatchesOneThread) {
  // The render path of `spikenerf render --backend reference --threads N`: one backend, N
  // workers, packets of 2 rays so the workers interleave constantly.
  sim::ReferenceBackend be(small_snn("poisson"));
  render::RenderSettings s;
  s.pe = small_pe();
  s.near = 2.0;
  s.far = 6.0;
  s.n_coarse = 12;
  std::vector<render::RayIn> rays;
  for (int i = 0; i < 40; ++i) {
    render::RayIn r{{0.f, 0.f, 4.f}, {0.05f * static_cast<float>(i % 7 - 3), 0.04f * static_cast<float>(i / 7 - 3), -1.f}, 0,
                    static_cast<uint32_t>(i)};
    rays.push_back(r);
  }
  render::RenderOptions opt;
  opt.packet_rays = 2;
  const auto one = render::render_rays(rays, s, {&be}, {}, opt);
  const auto many = render::render_rays(rays, s, std::vector<sim::Backend*>(kThreads, &be), {}, opt);
  ASSERT_EQ(one.pixels.size(), many.pixels.size());
  ASSERT_GT(one.stats.counters.spikes, 0u);
  for (size_t i = 0; i < rays.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(one.pixels[i].rgb[k], many.pixels[i].rgb[k]) << "ray " << i << " channel " << k;
  EXPECT_EQ(one.stats.counters.ac, many.stats.counters.ac);
  EXPECT_EQ(one.stats.t_actual_sum, many.stats.t_actual_sum);
}

TEST(Threads, MixedHeaderBuildIsAnErrorNotHeapCorruption) {
  // What a caller compiled against another version of reference_backend.hpp passes.
  const auto snn = small_snn("poisson");
  try {
    sim::ReferenceBackend be(snn, {}, 1);
    FAIL() << "a layout mismatch must be rejected";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mixes objects built from different versions"), std::string::npos) << e.what();
  }
}
