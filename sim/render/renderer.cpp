#include "sim/render/renderer.hpp"

#include "compiler/ir/snn.hpp"
#include "compiler/isa/numerics.hpp"
#include "compiler/isa/program.hpp"
#include "workloads/io/error.hpp"
#include "workloads/nerf/render.hpp"
#include "workloads/nerf/volrend.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

namespace spikenerf::render {

// ---------------------------------------------------------------------------------------------
// Settings

nlohmann::json RenderSettings::to_json() const {
  return {{"pe", {{"lx", pe.lx}, {"ld", pe.ld}, {"identity", pe.identity}}},
          {"near", near},
          {"far", far},
          {"n_coarse", n_coarse},
          {"n_fine", n_fine},
          {"white_bkgd", white_bkgd},
          {"macs_per_sample", {macs_per_sample[0], macs_per_sample[1]}}};
}

static void validate(const RenderSettings& s, const std::string& where) {
  if (!(s.near >= 0) || !(s.far > s.near))
    fail("{}: near/far: expected 0 <= near < far, got near={} far={}", where, s.near, s.far);
  if (s.n_coarse < 1 || s.n_coarse > 4096) fail("{}: n_coarse: expected 1..4096, got {}", where, s.n_coarse);
  if (s.n_fine < 0 || s.n_fine > 4096) fail("{}: n_fine: expected 0..4096, got {}", where, s.n_fine);
  if (s.pe.lx < 0 || s.pe.lx > 24 || s.pe.ld < 0 || s.pe.ld > 24)
    fail("{}: pe: expected 0 <= lx, ld <= 24, got lx={} ld={}", where, s.pe.lx, s.pe.ld);
}

RenderSettings settings_from_model(const nerf::Model& m) {
  RenderSettings s;
  s.pe = m.pe;
  s.near = m.near;
  s.far = m.far;
  s.n_coarse = m.n_coarse;
  s.n_fine = m.n_fine;
  s.white_bkgd = m.white_bkgd;
  s.macs_per_sample[0] = nerf::macs_per_sample(m.coarse);
  s.macs_per_sample[1] = m.fine ? nerf::macs_per_sample(*m.fine) : s.macs_per_sample[0];
  validate(s, "model");
  return s;
}

namespace {
const nlohmann::json& need(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) fail("{}: meta: missing key '{}'", where, key);
  return j.at(key);
}
template <typename T>
T get_num(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto& v = need(j, key, where);
  if (!v.is_number()) fail("{}: meta: key '{}' must be a number, got {}", where, key, v.dump());
  return v.get<T>();
}
}  // namespace

RenderSettings settings_from_meta(const nlohmann::json& meta, const std::string& where) {
  RenderSettings s;
  const auto& pe = need(meta, "pe", where);
  s.pe.lx = get_num<int>(pe, "lx", where);
  s.pe.ld = get_num<int>(pe, "ld", where);
  if (pe.contains("identity")) {
    if (!pe.at("identity").is_boolean()) fail("{}: meta: pe.identity must be true or false", where);
    s.pe.identity = pe.at("identity").get<bool>();
  }
  s.near = get_num<double>(meta, "near", where);
  s.far = get_num<double>(meta, "far", where);
  s.n_coarse = get_num<int>(meta, "n_coarse", where);
  s.n_fine = meta.contains("n_fine") ? get_num<int>(meta, "n_fine", where) : 0;
  if (meta.contains("white_bkgd")) {
    if (!meta.at("white_bkgd").is_boolean()) fail("{}: meta: white_bkgd must be true or false", where);
    s.white_bkgd = meta.at("white_bkgd").get<bool>();
  }
  if (meta.contains("macs_per_sample")) {
    const auto& m = meta.at("macs_per_sample");
    if (!m.is_array() || m.empty() || m.size() > 2 || !m[0].is_number_unsigned())
      fail("{}: meta: macs_per_sample must be [coarse, fine] unsigned integers", where);
    s.macs_per_sample[0] = m[0].get<uint64_t>();
    s.macs_per_sample[1] = m.size() == 2 ? m[1].get<uint64_t>() : s.macs_per_sample[0];
  }
  validate(s, where);
  return s;
}

RenderSettings settings_from_snn(const ir::SnnModel& m, const std::string& where) {
  RenderSettings s = settings_from_meta(m.meta, where);
  if (s.n_inputs() != m.nets.at(0).n_raw_inputs())
    fail("{}: meta: PE gives {} inputs but the coarse SNN takes {}", where, s.n_inputs(), m.nets[0].n_raw_inputs());
  for (size_t k = 0; k < m.nets.size() && k < 2; ++k)
    s.direct_macs_per_sample[k] =
        static_cast<uint64_t>(m.nets[k].direct.fan_in()) * static_cast<uint64_t>(m.nets[k].direct.n_out);
  if (s.n_fine > 0 && m.nets.size() < 2) fail("{}: meta: n_fine = {} but the file has no fine network", where, s.n_fine);
  return s;
}

RenderSettings settings_from_program(const isa::Program& p, const std::string& where) {
  // docs/isa.md META: the render settings sit under "scene" (older programs: at the top).
  RenderSettings s = settings_from_meta(p.meta.contains("scene") ? p.meta.at("scene") : p.meta, where);
  if (p.nets.empty()) fail("{}: the program has no network", where);
  if (static_cast<uint32_t>(s.n_inputs()) != isa::raw_inputs(p, 0))
    fail("{}: META: PE gives {} inputs but CONSTS n_inputs is {} (raw, without a direct layer's)", where, s.n_inputs(),
         isa::raw_inputs(p, 0));
  for (size_t k = 0; k < p.nets.size() && k < 2; ++k) {
    const isa::DirectLayer d = isa::direct_layer(p, k);
    s.direct_macs_per_sample[k] = static_cast<uint64_t>(d.fan_in()) * d.n_out;
  }
  if (s.n_fine > 0 && p.nets.size() < 2) fail("{}: META: n_fine = {} but the program has no fine network", where, s.n_fine);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Rendering

Pixel composite_ray(const float* sigma, const float* rgb3, const float* t, const float* delta, int n,
                    bool white_bkgd, double far) {
  Pixel p;
  const float b = white_bkgd ? 1.f : 0.f, bg[3] = {b, b, b};
  float rgb[3], acc = 0;
  std::vector<float> w(static_cast<size_t>(std::max(n, 0)));
  nerf::composite(sigma, rgb3, delta, n, bg, rgb, w.data(), &acc);
  for (int k = 0; k < 3; ++k) p.rgb[k] = rgb[k];
  p.acc = acc;
  for (int i = 0; i < n; ++i) p.depth += static_cast<double>(w[i]) * t[i];
  p.depth += (1.0 - p.acc) * far;
  return p;
}

uint32_t sample_id(uint32_t view, uint32_t pixel, int net, int k) {
  return num::hash(0x5eedu, view, pixel, (static_cast<uint32_t>(net) << 16) ^ static_cast<uint32_t>(k));
}

void RenderStats::add(const RenderStats& o) {
  counters.add(o.counters);
  per_net[0].add(o.per_net[0]);
  per_net[1].add(o.per_net[1]);
  rays += o.rays;
  samples_total += o.samples_total;
  samples_evaluated += o.samples_evaluated;
  evaluated_net[0] += o.evaluated_net[0];
  evaluated_net[1] += o.evaluated_net[1];
  skipped_occupancy += o.skipped_occupancy;
  skipped_early += o.skipped_early;
  t_actual_sum += o.t_actual_sum;
  batches += o.batches;
  backend_s += o.backend_s;
  compare_s += o.compare_s;
  compared_outputs += o.compared_outputs;
  mismatches += o.mismatches;
}

int n_packets(size_t n_rays, const RenderOptions& opt) {
  const size_t r = static_cast<size_t>(std::max(opt.packet_rays, 1));
  return static_cast<int>((n_rays + r - 1) / r);
}

namespace {

// Depths and δ (already × |d|) of the samples of every ray of a packet, S per ray.
struct PassIn {
  int S = 0;
  std::vector<float> z, delta;
};
// Activated outputs per sample: σ = ReLU, rgb = sigmoid. Samples that never reached the
// backend keep σ = 0 (empty space), so they add nothing to Eq. 2.
struct PassOut {
  std::vector<float> sigma, rgb;
  std::vector<float> c_sigma, c_rgb;  // compare backend
};

class PacketWorker {
 public:
  PacketWorker(const RenderSettings& s, const RenderOptions& o, sim::Backend* primary, sim::Backend* compare)
      : s_(s), opt_(o), primary_(primary), compare_(compare) {}

  void run(const RayIn* rays, int nr, Pixel* px, Pixel* cpx);
  RenderStats stats;

 private:
  void pass(int net, const RayIn* rays, int nr, const PassIn& in, PassOut& out);
  void composite_all(int nr, const PassIn& in, const std::vector<float>& sigma, const std::vector<float>& rgb,
                     Pixel* px) const;

  const RenderSettings& s_;
  const RenderOptions& opt_;
  sim::Backend* primary_;
  sim::Backend* compare_;
  std::vector<float> gd_;  // γ(d) per ray of the packet
};

// σ = ReLU, c = sigmoid, in float exactly as nerf::composite_samples.
inline void activate(const double* v, float* sigma, float* rgb) {
  *sigma = std::max(0.f, static_cast<float>(v[0]));
  for (int k = 0; k < 3; ++k) rgb[k] = 1.f / (1.f + std::exp(-static_cast<float>(v[1 + k])));
}

void check_result(const sim::BackendResult& r, const sim::Backend& b, int n) {
  if (r.n_outputs < 4 || r.values.size() != static_cast<size_t>(n) * r.n_outputs)
    fail("backend {}: returned {} values with n_outputs = {} for {} samples (expected {} x >= 4)", b.name(),
         r.values.size(), r.n_outputs, n, n);
  if (!r.t_actual.empty() && r.t_actual.size() != static_cast<size_t>(n))
    fail("backend {}: returned {} actual T for {} samples", b.name(), r.t_actual.size(), n);
  if (!r.raw.empty() && r.raw.size() != r.values.size())
    fail("backend {}: returned {} raw outputs for {} values", b.name(), r.raw.size(), r.values.size());
}

void PacketWorker::pass(int net, const RayIn* rays, int nr, const PassIn& in, PassOut& out) {
  const int S = in.S, nx = s_.pe.n_x(), nd = s_.pe.n_d(), ni = nx + nd;
  const size_t n = static_cast<size_t>(nr) * S;
  out.sigma.assign(n, 0.f);
  out.rgb.assign(3 * n, 0.f);
  if (compare_) {
    out.c_sigma.assign(n, 0.f);
    out.c_rgb.assign(3 * n, 0.f);
  }
  // The same float expression as nerf::append_ray/encode_samples, so the grid and γ(x) see
  // bit-identical points.
  auto point = [&](int r, int k, float x[3]) {
    const float t = in.z[static_cast<size_t>(r) * S + k];
    const float* o = rays[r].o;
    const float* d = rays[r].d;
    x[0] = o[0] + t * d[0];
    x[1] = o[1] + t * d[1];
    x[2] = o[2] + t * d[2];
  };
  std::vector<char> needed(n, 1);
  if (opt_.occupied) {
    float x[3];
    for (int r = 0; r < nr; ++r)
      for (int k = 0; k < S; ++k) {
        point(r, k, x);
        if (!opt_.occupied(x)) {
          needed[static_cast<size_t>(r) * S + k] = 0;
          ++stats.skipped_occupancy;
        }
      }
  }
  std::vector<double> od(static_cast<size_t>(nr), 0.0);  // host Σ σδ per ray (early stop)
  std::vector<char> alive(static_cast<size_t>(nr), 1);
  const int chunk = opt_.early_stop ? std::max(1, opt_.march_chunk) : S;
  std::vector<std::vector<int>> by_count(static_cast<size_t>(chunk) + 1);
  sim::SampleBatch batch;
  std::vector<size_t> where;  // flat packet index of each batch sample
  for (int c0 = 0; c0 < S; c0 += chunk) {
    const int c1 = std::min(S, c0 + chunk);
    for (auto& v : by_count) v.clear();
    for (int r = 0; r < nr; ++r) {
      int cnt = 0;
      for (int k = c0; k < c1; ++k) cnt += needed[static_cast<size_t>(r) * S + k];
      if (!alive[r]) {
        stats.skipped_early += cnt;
        continue;
      }
      if (cnt) by_count[cnt].push_back(r);
    }
    // Rays with the same number of surviving samples share a batch: SampleBatch is R × S and
    // a ray's samples stay together and in depth order, as the ETS needs.
    for (int cnt = 1; cnt <= chunk; ++cnt) {
      const auto& rl = by_count[cnt];
      if (rl.empty()) continue;
      batch.net = net;
      batch.n_rays = static_cast<int>(rl.size());
      batch.samples_per_ray = cnt;
      batch.n_inputs = ni;
      const size_t bn = static_cast<size_t>(batch.n_samples());
      batch.inputs.resize(bn * ni);
      batch.delta.resize(bn);
      batch.sample_id.resize(bn);
      where.resize(bn);
      size_t j = 0;
      float x[3];
      for (int r : rl)
        for (int k = c0; k < c1; ++k) {
          const size_t p = static_cast<size_t>(r) * S + k;
          if (!needed[p]) continue;
          point(r, k, x);
          float* row = batch.inputs.data() + j * ni;
          nerf::encode(x, s_.pe.lx, s_.pe.identity, row);
          std::copy(gd_.begin() + static_cast<size_t>(r) * nd, gd_.begin() + static_cast<size_t>(r + 1) * nd, row + nx);
          batch.delta[j] = in.delta[p];
          batch.sample_id[j] = sample_id(rays[r].view, rays[r].pixel, net, k);
          where[j] = p;
          ++j;
        }
      auto t0 = std::chrono::steady_clock::now();
      sim::BackendResult res = primary_->run(batch);
      auto t1 = std::chrono::steady_clock::now();
      stats.backend_s += std::chrono::duration<double>(t1 - t0).count();
      check_result(res, *primary_, static_cast<int>(bn));
      res.counters.mac += bn * s_.direct_macs_per_sample[net];  // a direct input layer's MACs (0 without)
      ++stats.batches;
      stats.samples_evaluated += bn;
      stats.evaluated_net[net] += bn;
      for (size_t i = 0; i < bn; ++i) {
        const double* v = res.values.data() + i * res.n_outputs;
        activate(v, &out.sigma[where[i]], &out.rgb[3 * where[i]]);
        if (!res.t_actual.empty()) stats.t_actual_sum += res.t_actual[i];
      }
      stats.counters.add(res.counters);
      stats.per_net[net].add(res.counters);
      if (compare_) {
        t0 = std::chrono::steady_clock::now();
        sim::BackendResult cr = compare_->run(batch);
        t1 = std::chrono::steady_clock::now();
        stats.compare_s += std::chrono::duration<double>(t1 - t0).count();
        check_result(cr, *compare_, static_cast<int>(bn));
        // Bit-exactness is about the fixed-point accumulators when both have them.
        const bool raw = !res.raw.empty() && !cr.raw.empty();
        const size_t m = std::min(res.values.size(), cr.values.size());
        for (size_t i = 0; i < m; ++i) {
          const bool same = raw ? res.raw[i] == cr.raw[i] : res.values[i] == cr.values[i];
          stats.mismatches += !same;
        }
        stats.compared_outputs += m;
        if (res.t_actual.size() == cr.t_actual.size()) {
          for (size_t i = 0; i < res.t_actual.size(); ++i) stats.mismatches += res.t_actual[i] != cr.t_actual[i];
          stats.compared_outputs += res.t_actual.size();
        }
        for (size_t i = 0; i < bn; ++i) {
          const double* v = cr.values.data() + i * cr.n_outputs;
          activate(v, &out.c_sigma[where[i]], &out.c_rgb[3 * where[i]]);
        }
      }
    }
    if (opt_.early_stop)
      for (int r = 0; r < nr; ++r) {
        if (!alive[r]) continue;
        for (int k = c0; k < c1; ++k) {
          const size_t p = static_cast<size_t>(r) * S + k;
          od[r] += nerf::optical_depth(out.sigma[p], in.delta[p]);
        }
        if (od[r] >= opt_.tau) alive[r] = 0;
      }
  }
}

void PacketWorker::composite_all(int nr, const PassIn& in, const std::vector<float>& sigma,
                                 const std::vector<float>& rgb, Pixel* px) const {
  for (int r = 0; r < nr; ++r) {
    const size_t o = static_cast<size_t>(r) * in.S;
    px[r] = composite_ray(sigma.data() + o, rgb.data() + 3 * o, in.z.data() + o, in.delta.data() + o, in.S,
                          s_.white_bkgd, s_.far);
  }
}

void PacketWorker::run(const RayIn* rays, int nr, Pixel* px, Pixel* cpx) {
  const int nc = s_.n_coarse, nf = s_.n_fine, nd = s_.pe.n_d();
  const float near = static_cast<float>(s_.near), far = static_cast<float>(s_.far);
  std::vector<float> dnorm(static_cast<size_t>(nr));
  gd_.resize(static_cast<size_t>(nr) * nd);
  for (int r = 0; r < nr; ++r) {
    const float* d = rays[r].d;
    dnorm[r] = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);  // float, as nerf::append_ray
    if (!(dnorm[r] > 0) || !std::isfinite(dnorm[r]))
      fail("ray of view {} pixel {}: degenerate direction ({}, {}, {})", rays[r].view, rays[r].pixel, d[0], d[1], d[2]);
    const float u[3] = {d[0] / dnorm[r], d[1] / dnorm[r], d[2] / dnorm[r]};
    nerf::encode(u, s_.pe.ld, s_.pe.identity, gd_.data() + static_cast<size_t>(r) * nd);
  }
  stats.rays += nr;
  // Coarse: the evaluation procedure of workloads/nerf/render.hpp (midpoint samples).
  std::vector<float> tc(static_cast<size_t>(nc));
  nerf::coarse_t(near, far, nc, false, 0, 0, tc.data());
  PassIn cin;
  cin.S = nc;
  cin.z.resize(static_cast<size_t>(nr) * nc);
  cin.delta.resize(cin.z.size());
  for (int r = 0; r < nr; ++r) {
    std::copy(tc.begin(), tc.end(), cin.z.begin() + static_cast<size_t>(r) * nc);
    nerf::deltas_from_t(tc.data(), nc, near, far, dnorm[r], cin.delta.data() + static_cast<size_t>(r) * nc);
  }
  stats.samples_total += cin.z.size();
  PassOut cres;
  pass(0, rays, nr, cin, cres);
  if (nf == 0) {
    composite_all(nr, cin, cres.sigma, cres.rgb, px);
    if (cpx) composite_all(nr, cin, cres.c_sigma, cres.c_rgb, cpx);
    return;
  }
  // Fine: nerf::fine_t (deterministic sample_pdf over the coarse weights), merged and sorted.
  PassIn fin;
  fin.S = nc + nf;
  fin.z.resize(static_cast<size_t>(nr) * fin.S);
  fin.delta.resize(fin.z.size());
  std::vector<float> w(static_cast<size_t>(nc));
  const float bg[3] = {0, 0, 0};
  float rgb_unused[3], acc_unused;
  for (int r = 0; r < nr; ++r) {
    const size_t o = static_cast<size_t>(r) * nc;
    nerf::composite(cres.sigma.data() + o, cres.rgb.data() + 3 * o, cin.delta.data() + o, nc, bg, rgb_unused,
                    w.data(), &acc_unused);
    float* t = fin.z.data() + static_cast<size_t>(r) * fin.S;
    nerf::fine_t(tc.data(), w.data(), nc, nf, false, 0, 0, t);
    nerf::deltas_from_t(t, fin.S, near, far, dnorm[r], fin.delta.data() + static_cast<size_t>(r) * fin.S);
  }
  stats.samples_total += fin.z.size();
  PassOut fres;
  pass(1, rays, nr, fin, fres);
  composite_all(nr, fin, fres.sigma, fres.rgb, px);
  if (cpx) composite_all(nr, fin, fres.c_sigma, fres.c_rgb, cpx);
}

}  // namespace

RenderOutput render_rays(const std::vector<RayIn>& rays, const RenderSettings& s,
                         const std::vector<sim::Backend*>& primary, const std::vector<sim::Backend*>& compare,
                         const RenderOptions& opt) {
  if (primary.empty()) fail("render: no backend");
  if (!compare.empty() && compare.size() != primary.size())
    fail("render: {} compare backends for {} threads", compare.size(), primary.size());
  RenderOutput out;
  out.pixels.resize(rays.size());
  if (!compare.empty()) out.compare_pixels.resize(rays.size());
  const int np = n_packets(rays.size(), opt);
  const int R = std::max(opt.packet_rays, 1);
  const int nt = std::min<int>(static_cast<int>(primary.size()), std::max(np, 1));
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr err;
  std::mutex mu;
  std::vector<RenderStats> st(static_cast<size_t>(nt));
  auto work = [&](int t) {
    try {
      PacketWorker w(s, opt, primary[t], compare.empty() ? nullptr : compare[t]);
      for (int p; !stop && (p = next++) < np;) {
        const size_t b = static_cast<size_t>(p) * R;
        const int nr = static_cast<int>(std::min(rays.size() - b, static_cast<size_t>(R)));
        const uint64_t before = w.stats.samples_evaluated;
        w.run(rays.data() + b, nr, out.pixels.data() + b, compare.empty() ? nullptr : out.compare_pixels.data() + b);
        if (opt.progress) opt.progress->add(1, w.stats.samples_evaluated - before);
      }
      st[t] = w.stats;
    } catch (...) {
      std::lock_guard<std::mutex> lk(mu);
      if (!err) err = std::current_exception();
      stop = true;
    }
  };
  if (nt <= 1) {
    work(0);
  } else {
    std::vector<std::thread> th;
    for (int t = 0; t < nt; ++t) th.emplace_back(work, t);
    for (auto& x : th) x.join();
  }
  if (err) std::rethrow_exception(err);
  for (const auto& x : st) out.stats.add(x);
  return out;
}

}  // namespace spikenerf::render
