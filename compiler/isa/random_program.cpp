#include "compiler/isa/random_program.hpp"

#include "compiler/isa/numerics.hpp"
#include "compiler/isa/program_io.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace spikenerf::isa {

namespace {

struct Rng {
  std::mt19937_64 g;
  explicit Rng(uint64_t s) : g(s) {}
  int64_t uni(int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(g); }
  double real(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); }
  bool chance(double p) { return real(0, 1) < p; }
};

// 1..4 segments from the inputs and earlier IF layers; rows are consecutive.
std::vector<Segment> random_sources(Rng& r, uint32_t n_inputs, const std::vector<LayerDesc>& earlier) {
  std::vector<uint32_t> if_layers;
  for (uint32_t l = 0; l < earlier.size(); ++l)
    if (earlier[l].kind == LayerKind::IF) if_layers.push_back(l);
  const int n_seg = static_cast<int>(r.uni(1, 4));
  std::vector<Segment> src;
  uint32_t row = 0;
  for (int k = 0; k < n_seg; ++k) {
    Segment s;
    // Prefer the previous layer (a chain), then anything earlier, then inputs.
    const bool from_layer = !if_layers.empty() && (k == 0 ? r.chance(0.8) : r.chance(0.6));
    uint32_t size = n_inputs;
    if (from_layer) {
      s.kind = SrcKind::LAYER;
      s.layer = k == 0 ? if_layers.back() : if_layers[static_cast<size_t>(r.uni(0, if_layers.size() - 1))];
      size = earlier[s.layer].n_out;
    }
    s.begin = r.chance(0.5) ? 0 : static_cast<uint32_t>(r.uni(0, size - 1));
    s.n = r.chance(0.5) ? size - s.begin : static_cast<uint32_t>(r.uni(1, size - s.begin));
    s.row = row;
    row += s.n;
    src.push_back(s);
  }
  return src;
}

}  // namespace

Program random_program(uint64_t seed, const RandomProgramOptions& o) {
  Rng r(seed * 0x9E3779B97F4A7C15ull + 1);
  Program p;
  p.arch_hash = static_cast<uint64_t>(r.uni(0, INT64_MAX));
  const int n_nets = o.nets > 0 ? o.nets : static_cast<int>(r.uni(1, 2));
  const uint32_t T = static_cast<uint32_t>(r.uni(1, std::max(1, o.max_T)));
  const uint32_t t_temp = r.chance(0.25) ? T : static_cast<uint32_t>(r.uni(1, T));
  const uint32_t coding = o.coding >= 0 ? static_cast<uint32_t>(o.coding) : static_cast<uint32_t>(r.uni(0, 1));
  const uint32_t rseed = static_cast<uint32_t>(r.uni(0, UINT32_MAX));
  p.meta = {{"T", T}, {"t_temp", t_temp}, {"coding", coding ? "deterministic" : "poisson"}, {"seed", rseed},
            {"provenance", {{"generator", "isa::random_program"}, {"seed", seed}}}};
  p.meta["nets"] = nlohmann::json::array();
  for (int ni = 0; ni < n_nets; ++ni) {
    Network n;
    Consts& c = n.consts;
    c.seed = rseed;
    c.coding = static_cast<Coding>(coding);
    c.weight_bits = o.weight_bits ? static_cast<uint32_t>(o.weight_bits) : static_cast<uint32_t>(r.uni(2, 16));
    c.vmem_bits = o.vmem_bits ? static_cast<uint32_t>(o.vmem_bits) : static_cast<uint32_t>(r.uni(8, 32));
    c.n_inputs = static_cast<uint32_t>(r.uni(1, o.max_width));
    const int wb = static_cast<int>(c.weight_bits), vb = static_cast<int>(c.vmem_bits);
    const int64_t wlo = num::weight_min(wb), whi = num::weight_max(wb);

    auto add_layer = [&](LayerKind kind, uint32_t n_out) {
      LayerDesc d;
      d.kind = kind;
      d.n_out = n_out;
      d.src = random_sources(r, c.n_inputs, n.layers);
      // Thresholds near the weight scale fire often; an extreme one rarely or always.
      const int fmax = kind == LayerKind::IF ? vb - 2 : num::kAccBits - 2;
      d.thr_exp = r.chance(o.extreme) ? static_cast<uint32_t>(r.uni(0, fmax))
                                      : static_cast<uint32_t>(std::clamp<int64_t>(r.uni(wb - 4, wb + 1), 0, fmax));
      d.w_off = static_cast<uint32_t>(n.weights.size());
      d.b_off = static_cast<uint32_t>(n.biases.size());
      for (uint64_t i = 0; i < uint64_t{d.fan_in()} * n_out; ++i) {
        int64_t w = r.uni(wlo, whi);
        if (r.chance(o.extreme)) w = r.chance(0.5) ? wlo : whi;
        else if (r.chance(0.1)) w = 0;
        n.weights.push_back(static_cast<int16_t>(w));
      }
      const int64_t thr = int64_t{1} << d.thr_exp;
      for (uint32_t i = 0; i < n_out; ++i) {
        int64_t b = r.uni(-thr, thr);
        if (r.chance(o.extreme)) {
          const int64_t ext[4] = {num::vmem_min(vb), num::vmem_max(vb), INT32_MIN, INT32_MAX};
          b = ext[r.uni(0, 3)];
        }
        n.biases.push_back(static_cast<int32_t>(std::clamp<int64_t>(b, INT32_MIN, INT32_MAX)));
      }
      n.layers.push_back(std::move(d));
    };
    const int k_if = static_cast<int>(r.uni(o.min_if_layers, o.max_if_layers));
    for (int l = 0; l < k_if; ++l) {
      add_layer(LayerKind::IF, static_cast<uint32_t>(r.uni(1, o.max_width)));
      if (o.signed_if > 0) n.layers.back().sgn = r.chance(o.signed_if);  // no draw otherwise: old seeds stay
    }
    // σ and rgb either share one OUT layer (the nerf-pytorch head) or have one each.
    uint32_t sigma_layer, rgb_layer, rgb_neuron;
    if (r.chance(0.5)) {
      add_layer(LayerKind::OUT, static_cast<uint32_t>(r.uni(4, 6)));
      sigma_layer = rgb_layer = static_cast<uint32_t>(n.layers.size() - 1);
      rgb_neuron = 1;
    } else {
      add_layer(LayerKind::OUT, static_cast<uint32_t>(r.uni(1, 3)));
      sigma_layer = static_cast<uint32_t>(n.layers.size() - 1);
      add_layer(LayerKind::OUT, static_cast<uint32_t>(r.uni(3, 6)));
      rgb_layer = static_cast<uint32_t>(n.layers.size() - 1);
      rgb_neuron = static_cast<uint32_t>(r.uni(0, n.layers.back().n_out - 3));
    }
    // τ around the typical Σσδ so that both ETS outcomes happen: L ~ σq·δq, σq ~ t_temp·2^F.
    const double scale = std::ldexp(static_cast<double>(t_temp), static_cast<int>(n.layers[sigma_layer].thr_exp) + 12);
    c.tau = r.chance(o.extreme) ? (r.chance(0.5) ? 0 : num::kLogTMax)
                                : static_cast<uint64_t>(std::min(scale * r.real(0, 8), 1e18));
    n.code = canonical_code(static_cast<uint32_t>(n.layers.size()), T, t_temp, sigma_layer, 0);

    nlohmann::json groups = nlohmann::json::array();
    uint32_t b = 0;
    const int n_groups = static_cast<int>(r.uni(1, 3));
    for (int g = 0; g < n_groups && b < c.n_inputs; ++g) {
      const uint32_t k = g + 1 == n_groups ? c.n_inputs - b : static_cast<uint32_t>(r.uni(1, c.n_inputs - b));
      groups.push_back({{"name", "g" + std::to_string(g)}, {"begin", b}, {"n", k}, {"lambda", r.real(0.5, 4.0)}});
      b += k;
    }
    p.meta["nets"].push_back({{"name", ni == 0 ? "coarse" : "fine"},
                              {"n_inputs", c.n_inputs},
                              {"groups", groups},
                              {"outputs", {{"sigma", {sigma_layer, 0}}, {"rgb", {rgb_layer, rgb_neuron}}}}});
    p.nets.push_back(std::move(n));
  }
  validate_program(p, "random_program");
  return p;
}

Program reschedule(const Program& p, const LoopSchedule& s) {
  Program q = p;
  const uint32_t T = p.meta.at("T").get<uint32_t>(), t_temp = p.meta.at("t_temp").get<uint32_t>();
  for (auto& n : q.nets) {
    uint32_t ets_layer = 0, ets_neuron = 0;
    for (const auto& in : n.code)
      if (in.op == Op::ETS) ets_layer = in.a, ets_neuron = in.b;
    n.code = canonical_code(static_cast<uint32_t>(n.layers.size()), T, t_temp, ets_layer, ets_neuron, s);
  }
  return q;
}

}  // namespace spikenerf::isa
