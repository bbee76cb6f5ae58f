#include "compiler/isa/program.hpp"

#include "workloads/io/error.hpp"

namespace spikenerf::isa {

namespace {
// Field layout of docs/isa.md, "Instructions": op = w[31:26].
constexpr uint32_t kOpShift = 26;
constexpr uint32_t kMask13 = (1u << 13) - 1;
constexpr uint32_t kMask8 = 0xFF;
constexpr uint32_t kMask16 = 0xFFFF;

uint32_t used_bits(Op op) {
  switch (op) {
    case Op::NOP:
    case Op::HALT:
    case Op::CLR:
    case Op::ENC: return 0;
    case Op::SETT:
    case Op::WIN: return (1u << 26) - 1;
    case Op::LAYER: return kMask8 | (1u << 8);
    case Op::LOOP: return kMask16;
    case Op::ETS: return kMask16;
  }
  return 0;
}
}  // namespace

std::string to_string(Op op) {
  switch (op) {
    case Op::NOP: return "NOP";
    case Op::HALT: return "HALT";
    case Op::CLR: return "CLR";
    case Op::SETT: return "SETT";
    case Op::ENC: return "ENC";
    case Op::LAYER: return "LAYER";
    case Op::LOOP: return "LOOP";
    case Op::ETS: return "ETS";
    case Op::WIN: return "WIN";
  }
  return "?";
}

uint32_t Instr::encode() const {
  const uint32_t head = static_cast<uint32_t>(op) << kOpShift;
  auto check = [&](uint32_t v, uint32_t max, const char* field) {
    if (v > max) fail("instruction {}: field {} = {} exceeds {}", to_string(op), field, v, max);
  };
  switch (op) {
    case Op::NOP:
    case Op::HALT:
    case Op::CLR:
    case Op::ENC:
      check(a, 0, "a");
      check(b, 0, "b");
      return head;
    case Op::SETT:
    case Op::WIN:
      check(a, kMask13, "a");
      check(b, kMask13, "b");
      return head | (a << 13) | b;
    case Op::LAYER:
      check(a, kMask8, "layer");
      check(b, 1, "order");
      return head | (b << 8) | a;
    case Op::LOOP:
      check(a, kMask16, "target");
      check(b, 0, "b");
      return head | a;
    case Op::ETS:
      check(a, kMask8, "layer");
      check(b, kMask8, "neuron");
      return head | (a << 8) | b;
  }
  fail("instruction: unknown op {}", static_cast<int>(op));
}

Instr Instr::decode(uint32_t word, const std::string& where) {
  const uint32_t opc = word >> kOpShift;
  if (opc > static_cast<uint32_t>(Op::WIN))
    fail("{}: unknown opcode 0x{:02x} in word 0x{:08x} (expected 0x00..0x08)", where, opc, word);
  Instr in;
  in.op = static_cast<Op>(opc);
  const uint32_t payload = word & ((1u << kOpShift) - 1);
  const uint32_t reserved = payload & ~used_bits(in.op);
  if (reserved != 0)
    fail("{}: {} word 0x{:08x} has reserved bits set (mask 0x{:08x})", where, to_string(in.op), word, reserved);
  switch (in.op) {
    case Op::SETT:
    case Op::WIN:
      in.a = (payload >> 13) & kMask13;
      in.b = payload & kMask13;
      break;
    case Op::LAYER:
      in.a = payload & kMask8;
      in.b = payload >> 8;
      break;
    case Op::LOOP: in.a = payload; break;
    case Op::ETS:
      in.a = (payload >> 8) & kMask8;
      in.b = payload & kMask8;
      break;
    default: break;
  }
  return in;
}

uint32_t LayerDesc::fan_in() const {
  uint32_t f = 0;
  for (const auto& s : src) f += s.n;
  return f;
}

bool uses_windows(const std::vector<Instr>& code) {
  for (const auto& in : code)
    if (in.op == Op::WIN || (in.op == Op::LAYER && in.b != 0)) return true;
  return false;
}

bool uses_signed(const Program& p) {
  for (const auto& n : p.nets)
    for (const auto& d : n.layers)
      if (d.sgn) return true;
  return false;
}

std::vector<Instr> canonical_code(uint32_t n_layers, uint32_t T, uint32_t t_temp, uint32_t ets_layer,
                                  uint32_t ets_neuron, const LoopSchedule& sched) {
  if (T < 1 || T > kMaxStep) fail("canonical_code: T = {} outside [1, {}]", T, kMaxStep);
  if (t_temp < 1 || t_temp > T) fail("canonical_code: T_temp = {} outside [1, T = {}]", t_temp, T);
  if (n_layers < 1 || n_layers > kMaxLayers) fail("canonical_code: {} layers outside [1, {}]", n_layers, kMaxLayers);
  const bool win = sched.window > 0;
  if (win && (sched.window > kMaxStep || sched.batch < 1 || sched.batch > kMaxStep))
    fail("canonical_code: window {} x batch {} outside [1, {}]", sched.window, sched.batch, kMaxStep);
  if (!sched.order.empty() && sched.order.size() != n_layers)
    fail("canonical_code: {} loop orders for {} layers", sched.order.size(), n_layers);
  std::vector<Instr> c;
  auto phase = [&](uint32_t t0, uint32_t t1) {
    c.push_back({Op::SETT, t0, t1});
    const uint32_t top = static_cast<uint32_t>(c.size());
    if (win) c.push_back({Op::WIN, sched.window, sched.batch});
    c.push_back({Op::ENC, 0, 0});
    for (uint32_t l = 0; l < n_layers; ++l) {
      const LoopOrder o = !win ? LoopOrder::EVENT : sched.order.empty() ? LoopOrder::TIME_BATCHED : sched.order[l];
      c.push_back({Op::LAYER, l, static_cast<uint32_t>(o)});
    }
    c.push_back({Op::LOOP, top, 0});
  };
  c.push_back({Op::CLR, 0, 0});
  phase(1, t_temp);
  if (t_temp < T) {
    c.push_back({Op::ETS, ets_layer, ets_neuron});
    phase(t_temp + 1, T);
  }
  c.push_back({Op::HALT, 0, 0});
  return c;
}

static const nlohmann::json& meta_net(const Program& p, size_t net) {
  if (!p.meta.is_object() || !p.meta.contains("nets") || !p.meta["nets"].is_array() || net >= p.meta["nets"].size())
    fail("program META: field nets[{}] missing", net);
  return p.meta["nets"][net];
}

OutputRef output_ref(const Program& p, size_t net) {
  const auto& n = meta_net(p, net);
  OutputRef r;
  try {
    r.sigma_layer = n.at("outputs").at("sigma").at(0).get<uint32_t>();
    r.sigma_neuron = n.at("outputs").at("sigma").at(1).get<uint32_t>();
    r.rgb_layer = n.at("outputs").at("rgb").at(0).get<uint32_t>();
    r.rgb_neuron = n.at("outputs").at("rgb").at(1).get<uint32_t>();
  } catch (const nlohmann::json::exception& e) {
    fail("program META: field nets[{}].outputs: expected {{\"sigma\": [layer, neuron], \"rgb\": [layer, neuron0]}}: {}",
         net, e.what());
  }
  return r;
}

std::vector<double> input_lambdas(const Program& p, size_t net) {
  if (net >= p.nets.size()) fail("program: no network {}", net);
  std::vector<double> lam(p.nets[net].consts.n_inputs, 1.0);
  const auto& n = meta_net(p, net);
  if (!n.contains("groups")) return lam;
  for (const auto& g : n["groups"]) {
    const int64_t b = g.at("begin").get<int64_t>(), k = g.at("n").get<int64_t>();
    const double l = g.at("lambda").get<double>();
    for (int64_t i = b; i < b + k && i < static_cast<int64_t>(lam.size()); ++i)
      if (i >= 0) lam[static_cast<size_t>(i)] = l;
  }
  return lam;
}

uint32_t DirectLayer::fan_in() const {
  uint32_t f = 0;
  for (const auto& r : src) f += r.second;
  return f;
}

DirectLayer direct_layer(const Program& p, size_t net) {
  if (net >= p.nets.size()) fail("program: no network {}", net);
  DirectLayer d;
  const auto& n = meta_net(p, net);
  if (!n.contains("direct")) return d;
  const std::string at = fmt::format("program META: field nets[{}].direct", net);
  try {
    const auto& j = n.at("direct");
    d.n_out = j.at("n_out").get<uint32_t>();
    d.F = j.at("F").get<uint32_t>();
    for (const auto& r : j.at("src")) d.src.emplace_back(r.at(0).get<uint32_t>(), r.at(1).get<uint32_t>());
    d.W = j.at("W").get<std::vector<int16_t>>();
    d.b = j.at("b").get<std::vector<int32_t>>();
  } catch (const nlohmann::json::exception& e) {
    fail("{}: expected {{n_out, F, src: [[begin, n], ...], W: [int16], b: [int32]}}: {}", at, e.what());
  }
  const uint32_t n_in = p.nets[net].consts.n_inputs;
  if (d.n_out == 0 || d.n_out >= n_in) fail("{}: n_out {} (expected 1..{} below CONSTS n_inputs)", at, d.n_out, n_in - 1);
  if (d.F > 62) fail("{}: F {} (expected <= 62)", at, d.F);
  for (const auto& [b0, k] : d.src)
    if (k == 0 || uint64_t{b0} + k > n_in - d.n_out)
      fail("{}: src [{}, {}) outside the raw inputs [0, {})", at, b0, uint64_t{b0} + k, n_in - d.n_out);
  if (d.fan_in() > (1u << 15)) fail("{}: fan-in {} (expected <= 32768, so the int64 sum cannot overflow)", at, d.fan_in());
  for (size_t o = 0; o < d.b.size(); ++o)
    if (d.b[o] > (1 << 30) || d.b[o] < -(1 << 30)) fail("{}: b[{}] = {} (expected |b| <= 2^30)", at, o, d.b[o]);
  if (d.W.size() != uint64_t{d.fan_in()} * d.n_out || d.b.size() != d.n_out)
    fail("{}: W has {} and b {} entries (expected fan_in x n_out = {} and {})", at, d.W.size(), d.b.size(),
         uint64_t{d.fan_in()} * d.n_out, d.n_out);
  return d;
}

uint32_t raw_inputs(const Program& p, size_t net) {
  if (net >= p.nets.size()) fail("program: no network {}", net);
  const auto& n = meta_net(p, net);
  if (!n.contains("direct")) return p.nets[net].consts.n_inputs;
  return p.nets[net].consts.n_inputs - direct_layer(p, net).n_out;
}

}  // namespace spikenerf::isa
