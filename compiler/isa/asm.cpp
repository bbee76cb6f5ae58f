// Assembly grammar (one statement per line; `;` starts a comment; blank lines are ignored):
//
//   .arch 0x<16 hex digits>                  architecture hash of the file header
//   .meta <JSON on one line>                 the META section (compact dump)
//   .net <n>                                 starts network n (0 coarse, 1 fine), in order
//   .consts seed=<u32> coding=poisson|deterministic tau=<u64> n_inputs=<n> weight_bits=<b> vmem_bits=<b>
//   .layer <l> IF|SIF|OUT n_out=<n> thr_exp=<F> w_off=<o> b_off=<o>
//   .src input|layer <src_layer> begin=<b> n=<n> row=<r>     (1..4 after each .layer)
//   .weights <count>                         followed by <count> integers (any line breaks)
//   .biases <count>                          likewise
//   .code <count>                            followed by <count> instructions:
//       NOP | HALT | CLR | ENC | SETT <a>, <b> | LAYER <l>[, tb] | LOOP <target> | ETS <l>, <n>
//       | WIN <W>, <B>
//
// `SIF` is an IF layer with signed spikes (LayerDesc::sgn, version 3). `.layer` indices must be
// consecutive from 0. Every network needs .consts, its layers,
// .weights, .biases and .code; the result is validated like a loaded file.
#include "compiler/isa/asm.hpp"

#include "compiler/isa/program_io.hpp"
#include "workloads/io/error.hpp"

#include <fmt/format.h>

#include <cctype>
#include <map>
#include <sstream>

namespace spikenerf::isa {

namespace {

constexpr int kPerLine = 16;

std::string instr_text(const Instr& in) {
  switch (in.op) {
    case Op::SETT: return fmt::format("SETT {}, {}", in.a, in.b);
    case Op::LAYER: return in.b ? fmt::format("LAYER {}, tb", in.a) : fmt::format("LAYER {}", in.a);
    case Op::WIN: return fmt::format("WIN {}, {}", in.a, in.b);
    case Op::LOOP: return fmt::format("LOOP {}", in.a);
    case Op::ETS: return fmt::format("ETS {}, {}", in.a, in.b);
    default: return to_string(in.op);
  }
}

template <typename T>
void numbers(std::string& s, const std::vector<T>& v) {
  for (size_t i = 0; i < v.size(); ++i) {
    s += (i % kPerLine == 0) ? "  " : " ";
    s += std::to_string(v[i]);
    if (i % kPerLine == kPerLine - 1 || i + 1 == v.size()) s += '\n';
  }
}

}  // namespace

std::string disassemble(const Program& p) {
  bool windows = false;
  for (const auto& n : p.nets) windows |= uses_windows(n.code);
  std::string s = fmt::format("; spikenerf SNPU program, ISA version {} (docs/isa.md)\n", windows ? 2 : 1);
  s += fmt::format(".arch 0x{:016x}\n", p.arch_hash);
  s += ".meta " + p.meta.dump() + "\n";
  for (size_t ni = 0; ni < p.nets.size(); ++ni) {
    const Network& n = p.nets[ni];
    const nlohmann::json* ml = nullptr;
    if (p.meta.is_object() && p.meta.contains("nets") && p.meta["nets"].is_array() && ni < p.meta["nets"].size() &&
        p.meta["nets"][ni].is_object() && p.meta["nets"][ni].contains("layers") && p.meta["nets"][ni]["layers"].is_array())
      ml = &p.meta["nets"][ni]["layers"];
    s += fmt::format("\n.net {}\n", ni);
    s += fmt::format(".consts seed={} coding={} tau={} n_inputs={} weight_bits={} vmem_bits={}\n", n.consts.seed,
                     n.consts.coding == Coding::POISSON ? "poisson" : "deterministic", n.consts.tau, n.consts.n_inputs,
                     n.consts.weight_bits, n.consts.vmem_bits);
    for (size_t l = 0; l < n.layers.size(); ++l) {
      const LayerDesc& d = n.layers[l];
      s += fmt::format(".layer {} {} n_out={} thr_exp={} w_off={} b_off={}", l,
                       kind_name(d.kind, d.sgn),
                       d.n_out, d.thr_exp, d.w_off, d.b_off);
      if (ml && l < ml->size() && (*ml)[l].is_object() && (*ml)[l].contains("name") && (*ml)[l]["name"].is_string())
        s += "  ; " + (*ml)[l]["name"].get<std::string>();
      s += '\n';
      for (const auto& g : d.src)
        s += fmt::format(".src {} {} begin={} n={} row={}\n", g.kind == SrcKind::INPUT ? "input" : "layer", g.layer,
                         g.begin, g.n, g.row);
    }
    s += fmt::format(".weights {}\n", n.weights.size());
    numbers(s, n.weights);
    s += fmt::format(".biases {}\n", n.biases.size());
    numbers(s, n.biases);
    s += fmt::format(".code {}\n", n.code.size());
    for (size_t i = 0; i < n.code.size(); ++i) s += fmt::format("  {:<24}; {}\n", instr_text(n.code[i]), i);
  }
  return s;
}

namespace {

struct Parser {
  const std::string& name;
  std::vector<std::string> lines;
  size_t li = 0;  // next line
  std::vector<std::string> toks;  // pending tokens of numeric blocks
  size_t tok_line = 0;

  [[noreturn]] void error(size_t line, const std::string& what) const { fail("{}:line {}: {}", name, line, what); }

  static std::string strip(const std::string& l) {
    std::string s = l.substr(0, l.find(';'));
    const size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return "";
    const size_t b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
  }
  static std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> v;
    std::istringstream is(s);
    std::string t;
    while (is >> t) v.push_back(t);
    return v;
  }
  static bool parse_u64(const std::string& t, uint64_t& out) {
    if (t.empty()) return false;
    size_t i = 0;
    int base = 10;
    if (t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) {
      base = 16;
      i = 2;
    }
    uint64_t v = 0;
    for (; i < t.size(); ++i) {
      const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(t[i])));
      int d;
      if (c >= '0' && c <= '9') d = c - '0';
      else if (base == 16 && c >= 'a' && c <= 'f') d = c - 'a' + 10;
      else return false;
      if (v > (UINT64_MAX - static_cast<uint64_t>(d)) / static_cast<uint64_t>(base)) return false;
      v = v * static_cast<uint64_t>(base) + static_cast<uint64_t>(d);
    }
    out = v;
    return true;
  }
  uint64_t u64(size_t line, const std::string& t, uint64_t max, const char* what) const {
    uint64_t v = 0;
    if (!parse_u64(t, v) || v > max) error(line, fmt::format("{}: '{}' is not an integer in [0, {}]", what, t, max));
    return v;
  }
  int64_t i64(size_t line, const std::string& t, int64_t lo, int64_t hi, const char* what) const {
    const bool neg = !t.empty() && t[0] == '-';
    uint64_t m = 0;
    if (!parse_u64(neg ? t.substr(1) : t, m) || m > (uint64_t{1} << 63))
      error(line, fmt::format("{}: '{}' is not an integer", what, t));
    const int64_t v = neg ? static_cast<int64_t>(0 - m) : static_cast<int64_t>(m);
    if (v < lo || v > hi || (!neg && m > static_cast<uint64_t>(INT64_MAX)))
      error(line, fmt::format("{}: {} outside [{}, {}]", what, t, lo, hi));
    return v;
  }
  // key=value fields in any order; every key in `keys` is required, nothing else allowed.
  std::map<std::string, std::string> fields(size_t line, const std::vector<std::string>& t, size_t from,
                                            const std::vector<std::string>& keys) const {
    std::map<std::string, std::string> f;
    for (size_t i = from; i < t.size(); ++i) {
      const size_t eq = t[i].find('=');
      if (eq == std::string::npos) error(line, fmt::format("expected key=value, got '{}'", t[i]));
      const std::string k = t[i].substr(0, eq);
      bool known = false;
      for (const auto& kk : keys) known |= kk == k;
      if (!known) error(line, fmt::format("unknown field '{}'", k));
      if (f.count(k)) error(line, fmt::format("duplicate field '{}'", k));
      f[k] = t[i].substr(eq + 1);
    }
    for (const auto& k : keys)
      if (!f.count(k)) error(line, fmt::format("missing field '{}'", k));
    return f;
  }
  // Next statement line (stripped, non-empty); returns false at the end.
  bool next(std::string& s, size_t& line) {
    while (li < lines.size()) {
      s = strip(lines[li]);
      line = ++li;
      if (!s.empty()) return true;
    }
    return false;
  }
  template <typename T>
  std::vector<T> block(size_t count, size_t hdr_line, int64_t lo, int64_t hi, const char* what) {
    std::vector<T> v;
    v.reserve(count);
    size_t line = hdr_line;
    std::vector<std::string> t;
    size_t ti = 0;
    while (v.size() < count) {
      if (ti == t.size()) {
        std::string s;
        if (!next(s, line)) error(line, fmt::format("{}: end of file after {} of {} values", what, v.size(), count));
        if (s[0] == '.') error(line, fmt::format("{}: directive after {} of {} values", what, v.size(), count));
        t = split(s);
        ti = 0;
      }
      v.push_back(static_cast<T>(i64(line, t[ti++], lo, hi, what)));
    }
    if (ti != t.size()) error(line, fmt::format("{}: more than {} values", what, count));
    return v;
  }
};

Instr parse_instr(const Parser& P, size_t line, const std::string& s) {
  std::string t = s;
  for (auto& c : t)
    if (c == ',') c = ' ';
  const auto v = Parser::split(t);
  const std::string& m = v[0];
  auto nargs = [&](size_t n) {
    if (v.size() != n + 1) P.error(line, fmt::format("{} takes {} operand(s), got {}", m, n, v.size() - 1));
  };
  Instr in;
  if (m == "NOP" || m == "HALT" || m == "CLR" || m == "ENC") {
    nargs(0);
    in.op = m == "NOP" ? Op::NOP : m == "HALT" ? Op::HALT : m == "CLR" ? Op::CLR : Op::ENC;
  } else if (m == "SETT") {
    nargs(2);
    in.op = Op::SETT;
    in.a = static_cast<uint32_t>(P.u64(line, v[1], kMaxStep, "SETT a"));
    in.b = static_cast<uint32_t>(P.u64(line, v[2], kMaxStep, "SETT b"));
  } else if (m == "LAYER") {
    if (v.size() == 3 && v[2] != "tb") P.error(line, fmt::format("LAYER loop order '{}' (expected tb or nothing)", v[2]));
    if (v.size() != 3) nargs(1);
    in.op = Op::LAYER;
    in.a = static_cast<uint32_t>(P.u64(line, v[1], 255, "LAYER index"));
    in.b = v.size() == 3 ? static_cast<uint32_t>(LoopOrder::TIME_BATCHED) : 0;
  } else if (m == "WIN") {
    nargs(2);
    in.op = Op::WIN;
    in.a = static_cast<uint32_t>(P.u64(line, v[1], kMaxStep, "WIN window"));
    in.b = static_cast<uint32_t>(P.u64(line, v[2], kMaxStep, "WIN batch"));
  } else if (m == "LOOP") {
    nargs(1);
    in.op = Op::LOOP;
    in.a = static_cast<uint32_t>(P.u64(line, v[1], 0xFFFF, "LOOP target"));
  } else if (m == "ETS") {
    nargs(2);
    in.op = Op::ETS;
    in.a = static_cast<uint32_t>(P.u64(line, v[1], 255, "ETS layer"));
    in.b = static_cast<uint32_t>(P.u64(line, v[2], 255, "ETS neuron"));
  } else {
    P.error(line, fmt::format("unknown mnemonic '{}' (expected NOP, HALT, CLR, SETT, ENC, LAYER, LOOP, ETS, WIN)", m));
  }
  return in;
}

}  // namespace

Program assemble(const std::string& text, const std::string& name, std::optional<uint64_t> arch_hash) {
  Parser P{name, {}, 0, {}, 0};
  {
    std::istringstream is(text);
    std::string l;
    while (std::getline(is, l)) P.lines.push_back(l);
  }
  Program p;
  bool have_arch = false, have_meta = false;
  Network* net = nullptr;
  struct Seen {
    bool consts = false, weights = false, biases = false, code = false;
  };
  std::vector<Seen> seen;
  std::string s;
  size_t line = 0;
  while (P.next(s, line)) {
    const auto t = Parser::split(s);
    const std::string& d = t[0];
    auto need_net = [&] {
      if (!net) P.error(line, fmt::format("{} outside a .net", d));
    };
    if (d == ".arch") {
      if (t.size() != 2) P.error(line, ".arch takes one hash");
      if (have_arch) P.error(line, "duplicate .arch");
      p.arch_hash = P.u64(line, t[1], UINT64_MAX, ".arch");
      have_arch = true;
    } else if (d == ".meta") {
      if (have_meta) P.error(line, "duplicate .meta");
      const size_t at = s.find(".meta") + 5;
      try {
        p.meta = nlohmann::json::parse(s.substr(at));
      } catch (const nlohmann::json::exception& e) {
        P.error(line, fmt::format(".meta is not valid JSON: {}", e.what()));
      }
      have_meta = true;
    } else if (d == ".net") {
      if (t.size() != 2) P.error(line, ".net takes one index");
      const uint64_t n = P.u64(line, t[1], 1, ".net");
      if (n != p.nets.size()) P.error(line, fmt::format(".net {}: expected .net {} next", n, p.nets.size()));
      p.nets.emplace_back();
      seen.emplace_back();
      net = &p.nets.back();
    } else if (d == ".consts") {
      need_net();
      if (seen.back().consts) P.error(line, "duplicate .consts");
      seen.back().consts = true;
      auto f = P.fields(line, t, 1, {"seed", "coding", "tau", "n_inputs", "weight_bits", "vmem_bits"});
      net->consts.seed = static_cast<uint32_t>(P.u64(line, f["seed"], UINT32_MAX, "seed"));
      if (f["coding"] == "poisson") net->consts.coding = Coding::POISSON;
      else if (f["coding"] == "deterministic") net->consts.coding = Coding::DETERMINISTIC;
      else P.error(line, fmt::format("coding '{}' (expected poisson or deterministic)", f["coding"]));
      net->consts.tau = P.u64(line, f["tau"], UINT64_MAX, "tau");
      net->consts.n_inputs = static_cast<uint32_t>(P.u64(line, f["n_inputs"], UINT32_MAX, "n_inputs"));
      net->consts.weight_bits = static_cast<uint32_t>(P.u64(line, f["weight_bits"], UINT32_MAX, "weight_bits"));
      net->consts.vmem_bits = static_cast<uint32_t>(P.u64(line, f["vmem_bits"], UINT32_MAX, "vmem_bits"));
    } else if (d == ".layer") {
      need_net();
      if (t.size() < 3) P.error(line, ".layer needs an index and IF|SIF|OUT");
      const uint64_t l = P.u64(line, t[1], 255, ".layer index");
      if (l != net->layers.size()) P.error(line, fmt::format(".layer {}: expected .layer {} next", l, net->layers.size()));
      LayerDesc ld;
      if (t[2] == "IF" || t[2] == "SIF") ld.kind = LayerKind::IF;
      else if (t[2] == "OUT") ld.kind = LayerKind::OUT;
      else P.error(line, fmt::format("layer kind '{}' (expected IF, SIF or OUT)", t[2]));
      ld.sgn = t[2] == "SIF";
      auto f = P.fields(line, t, 3, {"n_out", "thr_exp", "w_off", "b_off"});
      ld.n_out = static_cast<uint32_t>(P.u64(line, f["n_out"], UINT32_MAX, "n_out"));
      ld.thr_exp = static_cast<uint32_t>(P.u64(line, f["thr_exp"], UINT32_MAX, "thr_exp"));
      ld.w_off = static_cast<uint32_t>(P.u64(line, f["w_off"], UINT32_MAX, "w_off"));
      ld.b_off = static_cast<uint32_t>(P.u64(line, f["b_off"], UINT32_MAX, "b_off"));
      net->layers.push_back(ld);
    } else if (d == ".src") {
      need_net();
      if (net->layers.empty()) P.error(line, ".src before any .layer");
      if (t.size() < 3) P.error(line, ".src needs input|layer and a source layer");
      Segment g;
      if (t[1] == "input") g.kind = SrcKind::INPUT;
      else if (t[1] == "layer") g.kind = SrcKind::LAYER;
      else P.error(line, fmt::format("source kind '{}' (expected input or layer)", t[1]));
      g.layer = static_cast<uint32_t>(P.u64(line, t[2], kMaxField16, "source layer"));
      auto f = P.fields(line, t, 3, {"begin", "n", "row"});
      g.begin = static_cast<uint32_t>(P.u64(line, f["begin"], kMaxField16, "begin"));
      g.n = static_cast<uint32_t>(P.u64(line, f["n"], kMaxField16, "n"));
      g.row = static_cast<uint32_t>(P.u64(line, f["row"], kMaxField16, "row"));
      auto& src = net->layers.back().src;
      if (src.size() == kMaxSegments) P.error(line, "more than 4 .src for one layer");
      src.push_back(g);
    } else if (d == ".weights" || d == ".biases" || d == ".code") {
      need_net();
      if (t.size() != 2) P.error(line, fmt::format("{} takes a count", d));
      const size_t count = P.u64(line, t[1], 1u << 30, "count");
      const size_t hdr = line;
      if (d == ".weights") {
        if (seen.back().weights) P.error(line, "duplicate .weights");
        seen.back().weights = true;
        net->weights = P.block<int16_t>(count, hdr, INT16_MIN, INT16_MAX, "weight");
      } else if (d == ".biases") {
        if (seen.back().biases) P.error(line, "duplicate .biases");
        seen.back().biases = true;
        net->biases = P.block<int32_t>(count, hdr, INT32_MIN, INT32_MAX, "bias");
      } else {
        if (seen.back().code) P.error(line, "duplicate .code");
        seen.back().code = true;
        for (size_t i = 0; i < count; ++i) {
          std::string is;
          if (!P.next(is, line)) P.error(line, fmt::format(".code: end of file after {} of {} instructions", i, count));
          if (is[0] == '.') P.error(line, fmt::format(".code: directive after {} of {} instructions", i, count));
          net->code.push_back(parse_instr(P, line, is));
        }
      }
    } else {
      P.error(line, fmt::format("unknown directive '{}'", d));
    }
  }
  if (!have_meta) P.error(line, "missing .meta");
  if (p.nets.empty()) P.error(line, "no .net");
  for (size_t i = 0; i < seen.size(); ++i)
    if (!seen[i].consts || !seen[i].weights || !seen[i].biases || !seen[i].code)
      P.error(line, fmt::format(".net {} needs .consts, .weights, .biases and .code", i));
  if (arch_hash) {
    if (have_arch && p.arch_hash != *arch_hash)
      fail("{}: .arch 0x{:016x} does not match the architecture 0x{:016x}", name, p.arch_hash, *arch_hash);
    p.arch_hash = *arch_hash;
  } else if (!have_arch) {
    P.error(line, "missing .arch (or pass an architecture)");
  }
  validate_program(p, name);
  return p;
}

}  // namespace spikenerf::isa
