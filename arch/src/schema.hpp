#pragma once
// A strict YAML walker shared by the arch spec and energy table parsers: every key must be
// snake_case and consumed, every error names the file and the key path in one line.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace spikenerf::arch::schema {

class Map {
 public:
  Map(const YAML::Node& node, std::string file, std::string path);
  bool has(const std::string& key) const;
  const YAML::Node& node() const { return node_; }
  std::string path(const std::string& key) const;  // "weight_sram.size"
  const std::string& file() const { return file_; }

  Map map(const std::string& key);
  std::vector<Map> list_of_maps(const std::string& key);
  std::string str(const std::string& key);
  uint64_t count(const std::string& key, uint64_t min, uint64_t max);  // plain integer
  double number(const std::string& key);                                // plain float
  uint64_t size_bytes(const std::string& key);  // "64 KiB"
  uint64_t freq_hz(const std::string& key);     // "500 MHz"
  double energy_j(const std::string& key);      // "0.1 pJ"
  double area_m2(const std::string& key);       // "137 um2"
  double power_density(const std::string& key); // "20 mW/mm2" -> W/m^2
  // Rejects the first key that was not consumed (call after reading every field).
  void done();

 private:
  [[noreturn]] void bad(const std::string& key, const std::string& what) const;
  std::string scalar(const std::string& key);
  double with_unit(const std::string& key, const std::vector<std::pair<std::string, double>>& units,
                   const char* example);
  YAML::Node node_;
  std::string file_, path_;
  std::set<std::string> used_;
};

// Parses the whole document as a map; a YAML syntax error names the line.
Map root(const std::string& text, const std::string& file, YAML::Node& holder);

}  // namespace spikenerf::arch::schema
