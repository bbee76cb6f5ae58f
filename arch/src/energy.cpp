#include "arch/src/energy.hpp"

#include "arch/src/schema.hpp"
#include "arch/src/spec.hpp"
#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace spikenerf::arch {

// Interpolates energy (or area) over width with cost ∝ bits^p between the table points.
static double by_width(const std::vector<WidthPoint>& pts, uint32_t bits, double p, bool area) {
  if (pts.empty()) fail("energy table: no points for this action");
  auto val = [&](const WidthPoint& w) { return area ? w.area_m2 : w.energy_j; };
  const double x = std::pow(static_cast<double>(bits), p);
  if (bits <= pts.front().bits) return val(pts.front()) * x / std::pow(pts.front().bits, p);
  if (bits >= pts.back().bits) return val(pts.back()) * x / std::pow(pts.back().bits, p);
  for (size_t i = 1; i < pts.size(); ++i)
    if (bits <= pts[i].bits) {
      const double x0 = std::pow(pts[i - 1].bits, p), x1 = std::pow(pts[i].bits, p);
      return val(pts[i - 1]) + (val(pts[i]) - val(pts[i - 1])) * (x - x0) / (x1 - x0);
    }
  return val(pts.back());
}

double EnergyTable::add_j(uint32_t b) const { return by_width(int_add, b, 1, false); }
double EnergyTable::mult_j(uint32_t b) const { return by_width(int_mult, b, 2, false); }
double EnergyTable::fp_add_j(uint32_t b) const { return by_width(fp_add, b, 1, false); }
double EnergyTable::fp_mult_j(uint32_t b) const { return by_width(fp_mult, b, 2, false); }
double EnergyTable::cmp_j(uint32_t b) const { return by_width(comparator, b, 1, false); }
double EnergyTable::add_area(uint32_t b) const { return by_width(int_add, b, 1, true); }
double EnergyTable::mult_area(uint32_t b) const { return by_width(int_mult, b, 2, true); }
double EnergyTable::cmp_area(uint32_t b) const { return by_width(comparator, b, 1, true); }
double EnergyTable::rf_read_j(uint32_t b) const { return rf_read.energy_j * b / rf_read.bits; }
double EnergyTable::rf_write_j(uint32_t b) const { return rf_write.energy_j * b / rf_write.bits; }

// Per bit of a register file of `bytes`: log-log between the two table points, sqrt outside.
static double rf_at(const EnergyTable& t, uint64_t bytes, bool write) {
  const double e0 = (write ? t.rf_write.energy_j : t.rf_read.energy_j) / (write ? t.rf_write.bits : t.rf_read.bits);
  const double e1 = (write ? t.rf_large.write_j : t.rf_large.read_j) / t.rf_large.width_bits;
  const double s0 = static_cast<double>(t.rf_size_bytes), s1 = static_cast<double>(t.rf_large.size_bytes);
  const double s = static_cast<double>(std::max<uint64_t>(bytes, 1));
  if (s <= s0) return e0 * std::sqrt(s / s0);
  if (s >= s1) return e1 * std::sqrt(s / s1);
  return std::exp(std::log(e0) + (std::log(e1) - std::log(e0)) * (std::log(s) - std::log(s0)) / (std::log(s1) - std::log(s0)));
}
double EnergyTable::rf_read_j(uint32_t b, uint64_t bytes) const { return rf_at(*this, bytes, false) * b; }
double EnergyTable::rf_write_j(uint32_t b, uint64_t bytes) const { return rf_at(*this, bytes, true) * b; }

static double sram_at(const std::vector<SramPoint>& pts, uint64_t bytes, uint32_t width, bool write) {
  if (pts.empty()) fail("energy table: no SRAM points");
  auto e = [&](const SramPoint& s) { return (write ? s.write_j : s.read_j) / s.width_bits; };  // per bit
  const double lx = std::log(static_cast<double>(std::max<uint64_t>(bytes, 1)));
  double per_bit;
  if (bytes <= pts.front().size_bytes) {
    // Below the smallest point: scale as sqrt(size) (bitline length), a stated assumption.
    per_bit = e(pts.front()) * std::sqrt(static_cast<double>(bytes) / pts.front().size_bytes);
  } else if (bytes >= pts.back().size_bytes) {
    per_bit = e(pts.back()) * std::sqrt(static_cast<double>(bytes) / pts.back().size_bytes);
  } else {
    per_bit = e(pts.back());
    for (size_t i = 1; i < pts.size(); ++i)
      if (bytes <= pts[i].size_bytes) {
        const double l0 = std::log(static_cast<double>(pts[i - 1].size_bytes));
        const double l1 = std::log(static_cast<double>(pts[i].size_bytes));
        const double y0 = std::log(e(pts[i - 1])), y1 = std::log(e(pts[i]));
        per_bit = std::exp(y0 + (y1 - y0) * (lx - l0) / (l1 - l0));
        break;
      }
  }
  return per_bit * width;
}

double EnergyTable::sram_read_j(uint64_t b, uint32_t w) const { return sram_at(sram, b, w, false); }
double EnergyTable::sram_write_j(uint64_t b, uint32_t w) const { return sram_at(sram, b, w, true); }

static std::vector<WidthPoint> widths(schema::Map& m, const std::string& key) {
  std::vector<WidthPoint> out;
  for (auto& p : m.list_of_maps(key)) {
    WidthPoint w;
    w.bits = static_cast<uint32_t>(p.count("bits", 1, 128));
    w.energy_j = p.energy_j("energy");
    w.area_m2 = p.area_m2("area");
    w.source = p.str("source");
    p.done();
    if (!out.empty() && w.bits <= out.back().bits)
      fail("{}: {}: points must be in increasing bits", m.file(), m.path(key));
    out.push_back(w);
  }
  return out;
}

static WidthPoint width_one(schema::Map m) {
  WidthPoint w;
  w.bits = static_cast<uint32_t>(m.count("bits", 1, 1024));
  w.energy_j = m.energy_j("energy");
  w.area_m2 = m.area_m2("area");
  w.source = m.str("source");
  m.done();
  return w;
}

static UnitCost unit(schema::Map m) {
  UnitCost u;
  u.energy_j = m.energy_j("energy");
  u.area_m2 = m.area_m2("area");
  u.source = m.str("source");
  m.done();
  return u;
}

static void scale(EnergyTable& t, double e, double a, double wire, double leak) {
  for (auto* v : {&t.int_add, &t.int_mult, &t.fp_add, &t.fp_mult, &t.comparator})
    for (auto& w : *v) w.energy_j *= e, w.area_m2 *= a;
  for (auto* w : {&t.rf_read, &t.rf_write}) w->energy_j *= e, w->area_m2 *= a;
  t.rf_large.read_j *= e, t.rf_large.write_j *= e;
  for (auto& s : t.sram) s.read_j *= e, s.write_j *= e;
  t.sram_bit_area_m2 *= a;
  t.rng_hash.energy_j *= e, t.rng_hash.area_m2 *= a;
  t.lut.energy_j *= e, t.lut.area_m2 *= a;
  t.router_hop.energy_j *= wire, t.router_hop.area_m2 *= a;
  t.leakage_w_per_m2 *= leak;
}

EnergyTable parse_energy(const std::string& text, const std::string& name) {
  YAML::Node holder;
  schema::Map r = schema::root(text, name, holder);
  EnergyTable t;
  t.node = r.str("node");
  if (r.has("derived_from")) {
    schema::Map d = r.map("derived_from");
    const std::string base = d.str("node");
    const double e = d.number("energy_scale"), a = d.number("area_scale");
    const double w = d.number("wire_energy_scale"), l = d.number("leakage_scale");
    const std::string why = d.str("assumption");
    d.done();
    for (double v : {e, a, w, l})
      if (!(v > 0)) fail("{}: derived_from: scales must be > 0", name);
    r.done();
    if (base == t.node) fail("{}: derived_from.node: a node cannot derive from itself", name);
    const std::string node = t.node;
    t = load_energy_named(base);
    scale(t, e, a, w, l);
    t.node = node;
    t.source = fmt::format("{} scaled from {}: energy ×{}, area ×{}, wire ×{}, leakage ×{} ({})", node, base, e, a,
                           w, l, why);
    return t;
  }
  t.source = r.str("source");
  t.int_add = widths(r, "int_add");
  t.int_mult = widths(r, "int_mult");
  t.fp_add = widths(r, "fp_add");
  t.fp_mult = widths(r, "fp_mult");
  t.comparator = widths(r, "comparator");
  {
    schema::Map rf = r.map("register_file");
    t.rf_size_bytes = rf.size_bytes("size");
    t.rf_read = width_one(rf.map("read"));
    t.rf_write = width_one(rf.map("write"));
    schema::Map lg = rf.map("large");
    t.rf_large.size_bytes = lg.size_bytes("size");
    t.rf_large.width_bits = static_cast<uint32_t>(lg.count("width_bits", 1, 4096));
    t.rf_large.read_j = lg.energy_j("read");
    t.rf_large.write_j = lg.energy_j("write");
    t.rf_large.source = lg.str("source");
    lg.done();
    rf.done();
    if (!(t.rf_large.size_bytes > t.rf_size_bytes))
      fail("{}: register_file.large.size must exceed register_file.size", name);
    if (!(t.rf_read.energy_j > 0) || !(t.rf_write.energy_j > 0) || !(t.rf_large.read_j > 0) || !(t.rf_large.write_j > 0))
      fail("{}: register_file: energies must be > 0", name);
  }
  for (auto& p : r.list_of_maps("sram")) {
    SramPoint s;
    s.size_bytes = p.size_bytes("size");
    s.width_bits = static_cast<uint32_t>(p.count("width_bits", 1, 4096));
    s.read_j = p.energy_j("read");
    s.write_j = p.energy_j("write");
    s.source = p.str("source");
    p.done();
    if (!t.sram.empty() && s.size_bytes <= t.sram.back().size_bytes)
      fail("{}: sram: points must be in increasing size", name);
    if (!(s.read_j > 0) || !(s.write_j > 0)) fail("{}: sram: energies must be > 0", name);
    t.sram.push_back(s);
  }
  {
    schema::Map a = r.map("sram_area");
    t.sram_bit_area_m2 = a.area_m2("per_bit");
    t.sram_area_source = a.str("source");
    a.done();
  }
  t.rng_hash = unit(r.map("rng_hash"));
  t.lut = unit(r.map("lut"));
  t.router_hop = unit(r.map("router_hop"));
  {
    schema::Map l = r.map("leakage");
    t.leakage_w_per_m2 = l.power_density("power_density");
    t.leakage_source = l.str("source");
    l.done();
  }
  r.done();
  return t;
}

EnergyTable load_energy(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail("{}: cannot open energy table", path);
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_energy(ss.str(), path);
}

EnergyTable load_energy_named(const std::string& n) {
  if (n.find('/') != std::string::npos || n.find(".yaml") != std::string::npos) return load_energy(n);
  return load_energy(source_dir() + "/arch/energy/" + n + ".yaml");
}

}  // namespace spikenerf::arch
