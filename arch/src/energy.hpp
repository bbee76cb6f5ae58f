#pragma once
// Energy and area table of one technology node (arch/energy/<node>.yaml). Every number in the
// YAML carries its source; a derived node (`derived_from`) states its scaling assumption and
// the loader applies it to every number of the base node.
#include <cstdint>
#include <string>
#include <vector>

namespace spikenerf::arch {

struct WidthPoint {
  uint32_t bits = 0;
  double energy_j = 0;
  double area_m2 = 0;
  std::string source;
};

struct SramPoint {
  uint64_t size_bytes = 0;
  uint32_t width_bits = 0;
  double read_j = 0;   // one access of width_bits
  double write_j = 0;
  std::string source;
};

struct UnitCost {
  double energy_j = 0;
  double area_m2 = 0;
  std::string source;
};

struct EnergyTable {
  std::string node;
  std::string source;          // the node's main reference / scaling statement
  std::vector<WidthPoint> int_add, int_mult, fp_add, fp_mult, comparator;
  WidthPoint rf_read, rf_write;  // one access of `bits` to a register file of rf_size_bytes
  uint64_t rf_size_bytes = 0;
  SramPoint rf_large;            // a larger register file (per-access energy at its width)
  std::vector<SramPoint> sram;
  double sram_bit_area_m2 = 0;   // per bit, array efficiency included
  std::string sram_area_source;
  UnitCost rng_hash;             // one counter-based hash (docs/numerics.md)
  UnitCost lut;                  // one exp/sigmoid LUT lookup
  UnitCost router_hop;           // one spike over one link (energy), one router port (area)
  double leakage_w_per_m2 = 0;   // static power density
  std::string leakage_source;

  // Adders scale linearly with width, multipliers with width² (interpolated between the
  // table's points, extrapolated from the nearest one).
  double add_j(uint32_t bits) const;
  double mult_j(uint32_t bits) const;
  double fp_add_j(uint32_t bits) const;
  double fp_mult_j(uint32_t bits) const;
  double cmp_j(uint32_t bits) const;
  double add_area(uint32_t bits) const;
  double mult_area(uint32_t bits) const;
  double cmp_area(uint32_t bits) const;
  double rf_read_j(uint32_t bits) const;   // linear in bits from rf_read (a rf_size_bytes file)
  double rf_write_j(uint32_t bits) const;
  // One access of `bits` to a register file of `file_bytes`: per bit log-log in size between
  // rf_size_bytes and rf_large, sqrt(size) outside them.
  double rf_read_j(uint32_t bits, uint64_t file_bytes) const;
  double rf_write_j(uint32_t bits, uint64_t file_bytes) const;
  // One SRAM access of `width_bits` to a bank of `bank_bytes`: log-log interpolation over size
  // at the table width, then linear in width.
  double sram_read_j(uint64_t bank_bytes, uint32_t width_bits) const;
  double sram_write_j(uint64_t bank_bytes, uint32_t width_bits) const;
  double sram_area(uint64_t bytes) const { return sram_bit_area_m2 * static_cast<double>(bytes) * 8; }
};

EnergyTable parse_energy(const std::string& text, const std::string& name);
EnergyTable load_energy(const std::string& path);
// Resolves arch/energy/<node>.yaml in the source tree (or a path).
EnergyTable load_energy_named(const std::string& node_or_path);

}  // namespace spikenerf::arch
