#include "compiler/isa/program_io.hpp"

#include "compiler/isa/numerics.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <map>

namespace spikenerf::isa {

namespace {

constexpr size_t kConstsBytes = 32;

// ---- little-endian helpers -------------------------------------------------------------
void put_u16(std::string& s, uint16_t v) {
  s.push_back(static_cast<char>(v & 0xFF));
  s.push_back(static_cast<char>(v >> 8));
}
void put_u32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_u64(std::string& s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
uint64_t get_le(std::string_view b, size_t off, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(b[off + i])) << (8 * i);
  return v;
}
uint32_t get_u32(std::string_view b, size_t off) { return static_cast<uint32_t>(get_le(b, off, 4)); }

// ---- encoding of one layer descriptor (docs/isa.md, LAYERS) ------------------------------
std::array<uint32_t, kDescWords> pack_desc(const LayerDesc& d) {
  std::array<uint32_t, kDescWords> w{};
  w[0] = static_cast<uint32_t>(d.kind) | (d.sgn ? kDescSignedBit : 0u);
  w[1] = d.n_out;
  w[2] = d.thr_exp;
  w[3] = d.w_off;
  w[4] = d.b_off;
  w[5] = static_cast<uint32_t>(d.src.size());
  std::array<uint16_t, 20> h{};
  for (size_t k = 0; k < d.src.size() && k < kMaxSegments; ++k) {
    const auto& s = d.src[k];
    const uint32_t f[5] = {static_cast<uint32_t>(s.kind), s.layer, s.begin, s.n, s.row};
    for (int i = 0; i < 5; ++i) {
      if (f[i] > kMaxField16) fail("layer descriptor: segment {} field {} = {} exceeds 65535", k, i, f[i]);
      h[5 * k + i] = static_cast<uint16_t>(f[i]);
    }
  }
  for (size_t i = 0; i < 10; ++i) w[6 + i] = uint32_t{h[2 * i]} | (uint32_t{h[2 * i + 1]} << 16);
  return w;
}

std::string default_locate(const std::string& where, Section s, size_t net, size_t e) {
  return fmt::format("{}: net {} {}[{}]", where, net, to_string(s), e);
}

}  // namespace

std::string to_string(Section s) {
  switch (s) {
    case Section::CODE: return "CODE";
    case Section::LAYERS: return "LAYERS";
    case Section::WEIGHTS: return "WEIGHTS";
    case Section::BIASES: return "BIASES";
    case Section::CONSTS: return "CONSTS";
    case Section::META: return "META";
  }
  return "?";
}

uint32_t crc32(std::string_view bytes) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (char ch : bytes) c = table[(c ^ static_cast<uint8_t>(ch)) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// ---- validation ---------------------------------------------------------------------------
void validate_program(const Program& p, const std::string& where, const Locator& locate_in) {
  const Locator locate = locate_in ? locate_in : [&](Section s, size_t net, size_t e) {
    return default_locate(where, s, net, e);
  };
  if (p.nets.empty() || p.nets.size() > 2)
    fail("{}: {} networks (expected 1 or 2: coarse, fine)", where, p.nets.size());
  for (size_t ni = 0; ni < p.nets.size(); ++ni) {
    const Network& n = p.nets[ni];
    const Consts& c = n.consts;
    // CONSTS
    if (c.coding != Coding::POISSON && c.coding != Coding::DETERMINISTIC)
      fail("{}: coding {} (expected 0 Poisson or 1 deterministic)", locate(Section::CONSTS, ni, 1),
           static_cast<uint32_t>(c.coding));
    if (c.tau > num::kLogTMax) fail("{}: tau {} exceeds 2^63-1", locate(Section::CONSTS, ni, 2), c.tau);
    if (c.n_inputs < 1 || c.n_inputs > kMaxField16)
      fail("{}: n_inputs {} outside [1, 65535]", locate(Section::CONSTS, ni, 4), c.n_inputs);
    if (c.weight_bits < 2 || c.weight_bits > 16)
      fail("{}: weight_bits {} outside [2, 16]", locate(Section::CONSTS, ni, 5), c.weight_bits);
    if (c.vmem_bits < 8 || c.vmem_bits > 32)
      fail("{}: vmem_bits {} outside [8, 32]", locate(Section::CONSTS, ni, 6), c.vmem_bits);
    // WEIGHTS hold weight_bits
    const int64_t wlo = num::weight_min(static_cast<int>(c.weight_bits));
    const int64_t whi = num::weight_max(static_cast<int>(c.weight_bits));
    for (size_t i = 0; i < n.weights.size(); ++i)
      if (n.weights[i] < wlo || n.weights[i] > whi)
        fail("{}: weight {} outside the {}-bit range [{}, {}]", locate(Section::WEIGHTS, ni, i), n.weights[i],
             c.weight_bits, wlo, whi);
    // LAYERS
    if (n.layers.empty() || n.layers.size() > kMaxLayers)
      fail("{}: {} layer descriptors (expected 1..{})", locate(Section::LAYERS, ni, 0), n.layers.size(), kMaxLayers);
    for (size_t l = 0; l < n.layers.size(); ++l) {
      const LayerDesc& d = n.layers[l];
      const std::string at = locate(Section::LAYERS, ni, l);
      if (d.kind != LayerKind::IF && d.kind != LayerKind::OUT)
        fail("{}: kind {} (expected 0 IF or 1 OUT)", at, static_cast<uint32_t>(d.kind));
      if (d.sgn && d.kind != LayerKind::IF) fail("{}: signed spikes on an OUT layer (IF layers only)", at);
      if (d.n_out < 1 || d.n_out > kMaxField16) fail("{}: n_out {} outside [1, 65535]", at, d.n_out);
      const uint32_t fmax = d.kind == LayerKind::IF ? c.vmem_bits - 2 : num::kAccBits - 2;
      if (d.thr_exp > fmax)
        fail("{}: thr_exp {} exceeds {} ({} layer, vmem_bits {})", at, d.thr_exp, fmax,
             d.kind == LayerKind::IF ? "IF" : "OUT", c.vmem_bits);
      if (d.src.empty() || d.src.size() > kMaxSegments)
        fail("{}: {} source segments (expected 1..4)", at, d.src.size());
      uint64_t fan = 0;
      for (size_t k = 0; k < d.src.size(); ++k) {
        const Segment& s = d.src[k];
        if (s.n < 1) fail("{}: segment {} is empty", at, k);
        if (s.kind == SrcKind::INPUT) {
          if (s.layer != 0) fail("{}: segment {}: input segment with src_layer {} (must be 0)", at, k, s.layer);
          if (uint64_t{s.begin} + s.n > c.n_inputs)
            fail("{}: segment {}: inputs {}..{} out of range (n_inputs {})", at, k, s.begin, s.begin + s.n - 1,
                 c.n_inputs);
        } else if (s.kind == SrcKind::LAYER) {
          if (s.layer >= l) fail("{}: segment {}: source layer {} is not an earlier layer", at, k, s.layer);
          const LayerDesc& sd = n.layers[s.layer];
          if (sd.kind != LayerKind::IF) fail("{}: segment {}: source layer {} is not an IF layer", at, k, s.layer);
          if (uint64_t{s.begin} + s.n > sd.n_out)
            fail("{}: segment {}: neurons {}..{} out of range (layer {} has {})", at, k, s.begin, s.begin + s.n - 1,
                 s.layer, sd.n_out);
        } else {
          fail("{}: segment {}: src_kind {} (expected 0 input or 1 layer)", at, k, static_cast<uint32_t>(s.kind));
        }
        if (uint64_t{s.row} + s.n > kMaxField16)
          fail("{}: segment {}: rows {}..{} exceed 65535", at, k, s.row, uint64_t{s.row} + s.n - 1);
        const uint64_t end = uint64_t{d.w_off} + (uint64_t{s.row} + s.n) * d.n_out;
        if (end > n.weights.size())
          fail("{}: segment {}: weight address {} out of range (WEIGHTS has {})", at, k, end - 1, n.weights.size());
        fan += s.n;
      }
      if (fan > static_cast<uint64_t>(num::kMaxFanIn))
        fail("{}: fan-in {} exceeds {}", at, fan, num::kMaxFanIn);
      if (uint64_t{d.b_off} + d.n_out > n.biases.size())
        fail("{}: bias address {} out of range (BIASES has {})", at, uint64_t{d.b_off} + d.n_out - 1, n.biases.size());
    }
    // CODE
    if (n.code.empty() || n.code.size() > 65536)
      fail("{}: {} instructions (expected 1..65536)", locate(Section::CODE, ni, 0), n.code.size());
    for (size_t i = 0; i < n.code.size(); ++i) {
      const Instr& in = n.code[i];
      const std::string at = locate(Section::CODE, ni, i);
      switch (in.op) {
        case Op::SETT:
          if (in.a < 1 || in.a > in.b + 1) fail("{}: SETT {}, {}: needs 1 <= a <= b+1", at, in.a, in.b);
          break;
        case Op::LOOP:
          if (in.a >= n.code.size()) fail("{}: LOOP target {} out of range (code has {} words)", at, in.a, n.code.size());
          break;
        case Op::LAYER:
          if (in.a >= n.layers.size()) fail("{}: LAYER {} out of range ({} descriptors)", at, in.a, n.layers.size());
          if (in.b > 1) fail("{}: LAYER {} loop order {} (expected 0 event or 1 time_batched)", at, in.a, in.b);
          break;
        case Op::WIN: {
          // docs/isa.md, "Windows": W, B ≥ 1; the body up to the next LOOP holds only ENC, LAYER, NOP.
          if (in.a < 1 || in.b < 1) fail("{}: WIN {}, {}: window and batch must be >= 1", at, in.a, in.b);
          size_t j = i + 1;
          while (j < n.code.size() &&
                 (n.code[j].op == Op::ENC || n.code[j].op == Op::LAYER || n.code[j].op == Op::NOP))
            ++j;
          if (j >= n.code.size() || n.code[j].op != Op::LOOP)
            fail("{}: WIN body ends with {} at CODE[{}] (expected only ENC, LAYER, NOP up to a LOOP)", at,
                 j < n.code.size() ? to_string(n.code[j].op) : std::string("the end"), j);
          break;
        }
        case Op::ETS:
          if (in.a >= n.layers.size()) fail("{}: ETS layer {} out of range ({} descriptors)", at, in.a, n.layers.size());
          if (n.layers[in.a].kind != LayerKind::OUT) fail("{}: ETS layer {} is not an OUT layer", at, in.a);
          if (in.b >= n.layers[in.a].n_out)
            fail("{}: ETS neuron {} out of range (layer {} has {})", at, in.b, in.a, n.layers[in.a].n_out);
          break;
        default: break;
      }
    }
    if (n.code.back().op != Op::HALT)
      fail("{}: the last instruction is {} (expected HALT)", locate(Section::CODE, ni, n.code.size() - 1),
           to_string(n.code.back().op));
  }
  // META
  const std::string mat = locate(Section::META, 0, 0);
  const auto& m = p.meta;
  if (!m.is_object()) fail("{}: META is not a JSON object", mat);
  auto int_field = [&](const char* k, int64_t lo, int64_t hi) -> int64_t {
    if (!m.contains(k) || !m[k].is_number_integer()) fail("{}: field {} missing or not an integer", mat, k);
    const int64_t v = m[k].get<int64_t>();
    if (v < lo || v > hi) fail("{}: field {} = {} outside [{}, {}]", mat, k, v, lo, hi);
    return v;
  };
  const int64_t T = int_field("T", 1, kMaxStep);
  int_field("t_temp", 1, T);
  if (!m.contains("nets") || !m["nets"].is_array() || m["nets"].size() != p.nets.size())
    fail("{}: field nets must be an array of {} entries", mat, p.nets.size());
  for (size_t ni = 0; ni < p.nets.size(); ++ni) {
    const auto& mn = m["nets"][ni];
    const Network& n = p.nets[ni];
    if (!mn.is_object()) fail("{}: field nets[{}] is not an object", mat, ni);
    if (!mn.contains("n_inputs") || !mn["n_inputs"].is_number_integer() ||
        mn["n_inputs"].get<int64_t>() != n.consts.n_inputs)
      fail("{}: field nets[{}].n_inputs must equal CONSTS n_inputs {}", mat, ni, n.consts.n_inputs);
    OutputRef o;
    try {
      o = output_ref(p, ni);
    } catch (const Error& e) {
      fail("{}: {}", mat, e.what());
    }
    auto check_out = [&](const char* what, uint32_t layer, uint32_t neuron, uint32_t width) {
      if (layer >= n.layers.size() || n.layers[layer].kind != LayerKind::OUT)
        fail("{}: field nets[{}].outputs.{}: layer {} is not an OUT layer", mat, ni, what, layer);
      if (uint64_t{neuron} + width > n.layers[layer].n_out)
        fail("{}: field nets[{}].outputs.{}: neurons {}..{} out of range (layer {} has {})", mat, ni, what, neuron,
             neuron + width - 1, layer, n.layers[layer].n_out);
    };
    check_out("sigma", o.sigma_layer, o.sigma_neuron, 1);
    check_out("rgb", o.rgb_layer, o.rgb_neuron, 3);
    if (mn.contains("groups")) {
      if (!mn["groups"].is_array()) fail("{}: field nets[{}].groups is not an array", mat, ni);
      for (size_t g = 0; g < mn["groups"].size(); ++g) {
        const auto& gj = mn["groups"][g];
        if (!gj.is_object() || !gj.contains("begin") || !gj.contains("n") || !gj.contains("lambda") ||
            !gj["begin"].is_number_integer() || !gj["n"].is_number_integer() || !gj["lambda"].is_number())
          fail("{}: field nets[{}].groups[{}]: expected {{name, begin, n, lambda}}", mat, ni, g);
        const int64_t b = gj["begin"].get<int64_t>(), k = gj["n"].get<int64_t>();
        const double lam = gj["lambda"].get<double>();
        if (b < 0 || k < 0 || b + k > n.consts.n_inputs)
          fail("{}: field nets[{}].groups[{}]: inputs {}..{} out of range (n_inputs {})", mat, ni, g, b, b + k - 1,
               n.consts.n_inputs);
        if (!std::isfinite(lam) || !(lam > 0))
          fail("{}: field nets[{}].groups[{}].lambda = {} (expected finite > 0)", mat, ni, g, lam);
      }
    }
  }
}

// ---- writer -----------------------------------------------------------------------------
std::string serialize_program(const Program& p, bool validate) {
  if (validate) validate_program(p, "program");
  std::string body;
  uint32_t n_sections = 0;
  auto section = [&](Section type, uint32_t net, const std::string& payload) {
    put_u32(body, static_cast<uint32_t>(type));
    put_u32(body, net);
    put_u64(body, payload.size());
    body += payload;
    ++n_sections;
  };
  for (size_t ni = 0; ni < p.nets.size(); ++ni) {
    const Network& n = p.nets[ni];
    const auto net = static_cast<uint32_t>(ni);
    std::string s;
    for (const auto& in : n.code) put_u32(s, in.encode());
    section(Section::CODE, net, s);
    s.clear();
    for (const auto& d : n.layers)
      for (uint32_t w : pack_desc(d)) put_u32(s, w);
    section(Section::LAYERS, net, s);
    s.clear();
    for (int16_t w : n.weights) put_u16(s, static_cast<uint16_t>(w));
    section(Section::WEIGHTS, net, s);
    s.clear();
    for (int32_t b : n.biases) put_u32(s, static_cast<uint32_t>(b));
    section(Section::BIASES, net, s);
    s.clear();
    put_u32(s, n.consts.seed);
    put_u32(s, static_cast<uint32_t>(n.consts.coding));
    put_u64(s, n.consts.tau);
    put_u32(s, n.consts.n_inputs);
    put_u32(s, n.consts.weight_bits);
    put_u32(s, n.consts.vmem_bits);
    put_u32(s, 0);
    section(Section::CONSTS, net, s);
  }
  section(Section::META, 0, p.meta.dump());
  bool windows = false;
  for (const auto& n : p.nets) windows |= uses_windows(n.code);
  std::string out(kMagic, 4);
  put_u32(out, uses_signed(p) ? kVersionSigned : windows ? kVersion : kVersionNoWindows);
  put_u64(out, p.arch_hash);
  put_u32(out, crc32(body));
  put_u32(out, n_sections);
  out += body;
  return out;
}

void save_program(const std::string& path, const Program& p) { write_file_atomic(path, serialize_program(p)); }

// ---- reader -----------------------------------------------------------------------------
Program parse_program(std::string_view b, const std::string& name, std::optional<uint64_t> expected_arch_hash) {
  if (b.size() < kHeaderBytes)
    fail("{}: offset 0: truncated header ({} bytes, expected at least {})", name, b.size(), kHeaderBytes);
  if (std::memcmp(b.data(), kMagic, 4) != 0) fail("{}: offset 0: bad magic (expected \"SNPU\")", name);
  const uint32_t version = get_u32(b, 4);
  if (version != kVersion && version != kVersionNoWindows && version != kVersionSigned)
    fail("{}: offset 4: unknown version {} (expected {}, {} or {})", name, version, kVersionNoWindows, kVersion,
         kVersionSigned);
  Program p;
  p.arch_hash = get_le(b, 8, 8);
  const uint32_t crc = get_u32(b, 16);
  const uint32_t n_sections = get_u32(b, 20);

  // Structure first, so that a truncated file reports truncation rather than a CRC mismatch.
  struct Sec {
    Section type;
    uint32_t net;
    size_t off;  // payload offset
    size_t size;
  };
  std::vector<Sec> secs;
  size_t off = kHeaderBytes;
  for (uint32_t i = 0; i < n_sections; ++i) {
    if (b.size() - off < kSectionHeaderBytes)
      fail("{}: offset {}: truncated section header {} of {}", name, off, i, n_sections);
    const uint32_t type = get_u32(b, off);
    const uint32_t net = get_u32(b, off + 4);
    const uint64_t size = get_le(b, off + 8, 8);
    if (size > b.size() - off - kSectionHeaderBytes)
      fail("{}: offset {}: truncated section {} ({} bytes declared, {} left)", name, off, i, size,
           b.size() - off - kSectionHeaderBytes);
    if (type < 1 || type > 6) fail("{}: offset {}: unknown section type {} (expected 1..6)", name, off, type);
    if (net > 1) fail("{}: offset {}: section net {} (expected 0 coarse or 1 fine)", name, off + 4, net);
    secs.push_back({static_cast<Section>(type), net, off + kSectionHeaderBytes, static_cast<size_t>(size)});
    off += kSectionHeaderBytes + size;
  }
  if (off != b.size()) fail("{}: offset {}: {} trailing bytes after the last section", name, off, b.size() - off);
  const uint32_t actual_crc = crc32(b.substr(kHeaderBytes));
  if (actual_crc != crc)
    fail("{}: offset 16: CRC32 mismatch (header 0x{:08x}, contents 0x{:08x})", name, crc, actual_crc);
  if (expected_arch_hash && *expected_arch_hash != p.arch_hash)
    fail("{}: offset 8: architecture mismatch (program built for 0x{:016x}, this architecture is 0x{:016x})", name,
         p.arch_hash, *expected_arch_hash);

  // Sections by (type, net).
  std::map<std::pair<uint32_t, uint32_t>, const Sec*> by;
  uint32_t max_net = 0;
  for (const auto& s : secs) {
    auto key = std::make_pair(static_cast<uint32_t>(s.type), s.net);
    if (by.count(key))
      fail("{}: offset {}: duplicate {} section for net {}", name, s.off - kSectionHeaderBytes, to_string(s.type), s.net);
    if (s.type == Section::META && s.net != 0)
      fail("{}: offset {}: META section must have net 0", name, s.off - kSectionHeaderBytes + 4);
    by[key] = &s;
    max_net = std::max(max_net, s.net);
  }
  const uint32_t n_nets = max_net + 1;
  auto need = [&](Section t, uint32_t net) -> const Sec& {
    auto it = by.find({static_cast<uint32_t>(t), net});
    if (it == by.end()) fail("{}: offset {}: missing {} section for net {}", name, off, to_string(t), net);
    return *it->second;
  };
  auto multiple = [&](const Sec& s, size_t unit) {
    if (s.size % unit != 0)
      fail("{}: offset {}: truncated {} section: {} bytes is not a multiple of {}", name, s.off, to_string(s.type),
           s.size, unit);
  };
  std::map<std::pair<uint32_t, uint32_t>, size_t> base;  // payload offsets for the locator
  p.nets.resize(n_nets);
  for (uint32_t ni = 0; ni < n_nets; ++ni) {
    Network& n = p.nets[ni];
    const Sec& code = need(Section::CODE, ni);
    const Sec& lay = need(Section::LAYERS, ni);
    const Sec& wts = need(Section::WEIGHTS, ni);
    const Sec& bis = need(Section::BIASES, ni);
    const Sec& cst = need(Section::CONSTS, ni);
    for (const Sec* s : {&code, &lay, &wts, &bis, &cst}) base[{static_cast<uint32_t>(s->type), ni}] = s->off;
    multiple(code, 4);
    multiple(lay, kDescWords * 4);
    multiple(wts, 2);
    multiple(bis, 4);
    if (cst.size != kConstsBytes)
      fail("{}: offset {}: CONSTS section has {} bytes (expected {})", name, cst.off, cst.size, kConstsBytes);
    for (size_t i = 0; i < code.size / 4; ++i) {
      const size_t o = code.off + 4 * i;
      n.code.push_back(Instr::decode(get_u32(b, o), fmt::format("{}: offset {} (net {} CODE[{}])", name, o, ni, i)));
      const Instr& in = n.code.back();
      if (version == kVersionNoWindows && uses_windows({in}))
        fail("{}: offset {} (net {} CODE[{}]): {} needs program format version {} (the header says {})", name, o, ni, i,
             in.op == Op::WIN ? "WIN" : "a LAYER loop order", kVersion, version);
    }
    for (size_t l = 0; l < lay.size / (kDescWords * 4); ++l) {
      const size_t o = lay.off + l * kDescWords * 4;
      uint32_t w[kDescWords];
      for (size_t k = 0; k < kDescWords; ++k) w[k] = get_u32(b, o + 4 * k);
      LayerDesc d;
      if ((w[0] & kDescSignedBit) && version < kVersionSigned)
        fail("{}: offset {} (net {} LAYERS[{}]): signed spikes need program format version {} (the header says {})",
             name, o, ni, l, kVersionSigned, version);
      d.sgn = (w[0] & kDescSignedBit) != 0;
      d.kind = static_cast<LayerKind>(w[0] & ~kDescSignedBit);
      d.n_out = w[1];
      d.thr_exp = w[2];
      d.w_off = w[3];
      d.b_off = w[4];
      if (w[5] < 1 || w[5] > kMaxSegments)
        fail("{}: offset {} (net {} LAYERS[{}]): n_src {} (expected 1..4)", name, o + 20, ni, l, w[5]);
      for (uint32_t k = 0; k < kMaxSegments; ++k) {
        uint16_t f[5];
        for (int i = 0; i < 5; ++i) {
          const size_t h = 5 * k + i;
          f[i] = static_cast<uint16_t>(w[6 + h / 2] >> (16 * (h % 2)));
        }
        if (k < w[5]) {
          d.src.push_back({static_cast<SrcKind>(f[0]), f[1], f[2], f[3], f[4]});
        } else if (f[0] | f[1] | f[2] | f[3] | f[4]) {
          fail("{}: offset {} (net {} LAYERS[{}]): reserved bits set in unused segment {}", name, o + 24 + 10 * k, ni,
               l, k);
        }
      }
      n.layers.push_back(std::move(d));
    }
    n.weights.resize(wts.size / 2);
    for (size_t i = 0; i < n.weights.size(); ++i)
      n.weights[i] = static_cast<int16_t>(static_cast<uint16_t>(get_le(b, wts.off + 2 * i, 2)));
    n.biases.resize(bis.size / 4);
    for (size_t i = 0; i < n.biases.size(); ++i) n.biases[i] = static_cast<int32_t>(get_u32(b, bis.off + 4 * i));
    n.consts.seed = get_u32(b, cst.off);
    n.consts.coding = static_cast<Coding>(get_u32(b, cst.off + 4));
    n.consts.tau = get_le(b, cst.off + 8, 8);
    n.consts.n_inputs = get_u32(b, cst.off + 16);
    n.consts.weight_bits = get_u32(b, cst.off + 20);
    n.consts.vmem_bits = get_u32(b, cst.off + 24);
    if (get_u32(b, cst.off + 28) != 0)
      fail("{}: offset {} (net {} CONSTS): reserved word is not 0", name, cst.off + 28, ni);
  }
  const Sec& meta = need(Section::META, 0);
  base[{static_cast<uint32_t>(Section::META), 0}] = meta.off;
  try {
    p.meta = nlohmann::json::parse(b.substr(meta.off, meta.size));
  } catch (const nlohmann::json::exception& e) {
    fail("{}: offset {}: META is not valid JSON: {}", name, meta.off, e.what());
  }
  validate_program(p, name, [&](Section s, size_t net, size_t e) {
    const size_t o = base[{static_cast<uint32_t>(s), static_cast<uint32_t>(net)}];
    size_t unit = 0;
    switch (s) {
      case Section::CODE: unit = 4; break;
      case Section::LAYERS: unit = kDescWords * 4; break;
      case Section::WEIGHTS: unit = 2; break;
      case Section::BIASES: unit = 4; break;
      case Section::CONSTS: unit = 4; break;
      case Section::META: unit = 0; break;
    }
    return fmt::format("{}: offset {} (net {} {}[{}])", name, o + unit * e, net, to_string(s), e);
  });
  return p;
}

Program load_program(const std::string& path, std::optional<uint64_t> expected_arch_hash) {
  const std::string bytes = read_file(path);
  return parse_program(bytes, path, expected_arch_hash);
}

}  // namespace spikenerf::isa
