#include "arch/src/schema.hpp"

#include "workloads/io/error.hpp"

#include <cmath>
#include <cstdlib>

namespace spikenerf::arch::schema {

static bool is_snake(const std::string& k) {
  if (k.empty() || !(k[0] >= 'a' && k[0] <= 'z')) return false;
  for (char c : k)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

Map::Map(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) fail("{}: {}: expected a map", file_, path_.empty() ? "<root>" : path_);
  for (const auto& kv : node_) {
    // A non-scalar key ({a: 1}: x) would make as<std::string> throw YAML::BadConversion.
    if (!kv.first.IsScalar()) fail("{}: {}: a key must be a plain string", file_, path_.empty() ? "<root>" : path_);
    const std::string k = kv.first.as<std::string>();
    if (!is_snake(k)) fail("{}: {}: key '{}' is not snake_case", file_, this->path(k), k);
  }
}

std::string Map::path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void Map::bad(const std::string& key, const std::string& what) const {
  fail("{}: {}: {}", file_, path(key), what);
}

bool Map::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

Map Map::map(const std::string& key) {
  if (!has(key)) bad(key, "missing");
  used_.insert(key);
  return Map(node_[key], file_, path(key));
}

std::vector<Map> Map::list_of_maps(const std::string& key) {
  if (!has(key)) bad(key, "missing");
  used_.insert(key);
  const YAML::Node n = node_[key];
  if (!n.IsSequence() || n.size() == 0) bad(key, "expected a non-empty list");
  std::vector<Map> out;
  for (size_t i = 0; i < n.size(); ++i) out.emplace_back(n[i], file_, path(key) + "[" + std::to_string(i) + "]");
  return out;
}

std::string Map::scalar(const std::string& key) {
  if (!has(key)) bad(key, "missing");
  used_.insert(key);
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) bad(key, "expected a scalar");
  return n.Scalar();
}

std::string Map::str(const std::string& key) { return scalar(key); }

uint64_t Map::count(const std::string& key, uint64_t min, uint64_t max) {
  const std::string s = scalar(key);
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
    bad(key, "expected a plain non-negative integer, got '" + s + "'");
  if (s.size() > 18) bad(key, "integer too large");
  const uint64_t v = std::strtoull(s.c_str(), nullptr, 10);
  if (v < min || v > max) bad(key, fmt::format("{} is out of range [{}, {}]", v, min, max));
  return v;
}

double Map::number(const std::string& key) {
  const std::string s = scalar(key);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != 0 || !std::isfinite(v)) bad(key, "expected a number, got '" + s + "'");
  return v;
}

double Map::with_unit(const std::string& key, const std::vector<std::pair<std::string, double>>& units,
                      const char* example) {
  const std::string s = scalar(key);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || !std::isfinite(v)) bad(key, fmt::format("expected '<number> <unit>' like '{}', got '{}'", example, s));
  std::string u(end);
  while (!u.empty() && u.front() == ' ') u.erase(u.begin());
  if (u.empty()) bad(key, fmt::format("missing unit in '{}' (write it like '{}')", s, example));
  for (const auto& [name, scale] : units)
    if (u == name) {
      if (v < 0) bad(key, "must not be negative");
      return v * scale;
    }
  std::string names;
  for (const auto& x : units) names += (names.empty() ? "" : "|") + x.first;
  bad(key, fmt::format("unknown unit '{}' (expected {})", u, names));
}

uint64_t Map::size_bytes(const std::string& key) {
  const double b = with_unit(key, {{"B", 1.0}, {"KiB", 1024.0}, {"MiB", 1048576.0}, {"GiB", 1073741824.0}}, "64 KiB");
  if (b != std::floor(b) || b < 1 || b > 1e15) bad(key, "size must be a whole number of bytes ≥ 1");
  return static_cast<uint64_t>(b);
}

uint64_t Map::freq_hz(const std::string& key) {
  const double f = with_unit(key, {{"Hz", 1.0}, {"kHz", 1e3}, {"MHz", 1e6}, {"GHz", 1e9}}, "500 MHz");
  const double r = std::round(f);
  if (r < 1 || std::fabs(f - r) > 1e-6 * f || r > 1e12) bad(key, "clock must be a whole number of Hz in [1 Hz, 1 THz]");
  return static_cast<uint64_t>(r);
}

double Map::energy_j(const std::string& key) {
  return with_unit(key, {{"fJ", 1e-15}, {"pJ", 1e-12}, {"nJ", 1e-9}}, "0.1 pJ");
}

double Map::area_m2(const std::string& key) {
  return with_unit(key, {{"um2", 1e-12}, {"mm2", 1e-6}}, "137 um2");
}

double Map::power_density(const std::string& key) {
  // W/m^2: 1 mW/mm2 = 1e-3 / 1e-6 = 1e3 W/m^2.
  return with_unit(key, {{"uW/mm2", 1.0}, {"mW/mm2", 1e3}, {"W/mm2", 1e6}}, "20 mW/mm2");
}

void Map::done() {
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_.count(k)) fail("{}: {}: unknown key", file_, path(k));
  }
}

Map root(const std::string& text, const std::string& file, YAML::Node& holder) {
  try {
    holder = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail("{}: line {}: YAML syntax error: {}", file, e.mark.line + 1, e.msg);
  }
  if (!holder.IsMap()) fail("{}: <root>: expected a map", file);
  return Map(holder, file, "");
}

}  // namespace spikenerf::arch::schema
