#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace spikenerf;
using namespace spikenerf::arch;

static const char* kGood = R"(
name: t
kind: snn
tech_node: 45nm
clock: 500 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
cores: 2
lanes_per_core: 4
weight_sram: {size: 4 KiB, width_bits: 64, banks: 1, ports: 1}
vmem_sram: {size: 1 KiB, width_bits: 64, banks: 2, ports: 2}
spike_fifo: {depth: 8}
packet: {samples: 64}
router: {topology: ring, hop_cycles: 1}
encoder: {lanes: 4}
ets: {lanes: 1}
)";

static std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  EXPECT_NE(p, std::string::npos) << a;
  return s.replace(p, a.size(), b);
}

// The error must be one line and contain the key path.
static void expect_reject(const std::string& text, const std::string& needle) {
  try {
    parse_arch(text, "x.yaml");
    FAIL() << "accepted; expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind("x.yaml", 0), 0u) << m;
  }
}

TEST(ArchSpec, ParsesGood) {
  const ArchSpec a = parse_arch(kGood, "x.yaml");
  EXPECT_EQ(a.clock_hz, 500000000u);
  EXPECT_EQ(a.weight_sram.size_bytes, 4096u);
  EXPECT_EQ(a.vmem_sram.banks, 2u);
  EXPECT_EQ(a.cores, 2u);
  EXPECT_EQ(a.lanes_per_core, 4u);
  EXPECT_EQ(a.weight_sram.rows(), 4096u * 8 / 64);
  EXPECT_EQ(a.packet.samples, 64u);
}

TEST(ArchSpec, Rejections) {
  expect_reject(replace(kGood, "lanes_per_core: 4", "lanes_per_core: 0"), "lanes_per_core: 0 is out of range");
  expect_reject(replace(kGood, "clock: 500 MHz", "clock: 500000000"), "clock: missing unit");
  expect_reject(replace(kGood, "clock: 500 MHz", "clock: 500 mhz"), "clock: unknown unit 'mhz'");
  expect_reject(replace(kGood, "size: 4 KiB", "size: 4096"), "weight_sram.size: missing unit");
  expect_reject(replace(kGood, "size: 1 KiB", "size: 8 B"), "vmem_sram.size: 8 B is smaller than one row");
  expect_reject(replace(kGood, "ports: 2}", "ports: 2, latency: 1}"), "vmem_sram.latency: unknown key");
  expect_reject(replace(kGood, "cores: 2", "numCores: 2"), "numCores: key 'numCores' is not snake_case");
  expect_reject(replace(kGood, "ets: {lanes: 1}", "ets: {lanes: 1}\nextra: 3"), "extra: unknown key");
  expect_reject(replace(kGood, "topology: ring", "topology: torus"), "router.topology: expected crossbar");
  expect_reject(replace(kGood, "depth: 8", "depth: 2"), "spike_fifo.depth: 2 is smaller than lanes_per_core");
  expect_reject(replace(kGood, "cores: 2\n", ""), "cores: missing");
  expect_reject(replace(kGood, "samples: 64", "samples: 0"), "packet.samples: 0 is out of range");
  expect_reject(replace(kGood, "packet: {samples: 64}\n", ""), "packet: missing");
  expect_reject(replace(kGood, "weight_bits: 16", "weight_bits: 17"), "bit_widths.weight_bits: 17 is out of range");
  expect_reject(replace(kGood, "kind: snn", "kind: snn\nmac_array: {rows: 2, cols: 2}"), "mac_array: only valid for kind: ann");
  expect_reject("name: [", "YAML syntax error");
}

TEST(ArchSpec, HashIsCanonical) {
  const ArchSpec a = parse_arch(kGood, "x.yaml");
  // Formatting and key order do not change the hash; a field does.
  const ArchSpec b = parse_arch(replace(kGood, "clock: 500 MHz", "clock: 0.5 GHz"), "y.yaml");
  EXPECT_EQ(arch_hash(a), arch_hash(b));
  const ArchSpec c = parse_arch(replace(kGood, "banks: 2, ports: 2", "banks: 2, ports: 1"), "y.yaml");
  EXPECT_NE(arch_hash(a), arch_hash(c));
  EXPECT_EQ(arch_hash(a), fnv1a64(canonical_text(a)));
  // FNV-1a 64 reference values.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
}

// issue 14: the dataflow is optional (absent = event, canonical text and hash unchanged), and
// time_batched needs its time_batch block.
TEST(ArchSpec, Dataflow) {
  const std::string tb = std::string(kGood) +
                         "dataflow: time_batched\ntime_batch: {time_window: 4, sample_batch: 8, psum_entries: 32, "
                         "spike_buffer: 64 KiB}\n";
  const ArchSpec ev = parse_arch(kGood, "x.yaml");
  EXPECT_EQ(ev.dataflow, Dataflow::EVENT);
  const std::string text = canonical_text(ev);
  EXPECT_EQ(text.find("dataflow"), std::string::npos);
  EXPECT_EQ(text.substr(text.size() - 12), "ets.lanes=1\n");  // nothing after the last field of before
  EXPECT_EQ(canonical_text(parse_arch(std::string(kGood) + "dataflow: event\n", "x.yaml")), text);
  const ArchSpec a = parse_arch(tb, "x.yaml");
  EXPECT_EQ(a.dataflow, Dataflow::TIME_BATCHED);
  EXPECT_EQ(a.time_batch.time_window, 4u);
  EXPECT_EQ(a.time_batch.sample_batch, 8u);
  EXPECT_EQ(a.time_batch.psum_entries, 32u);
  EXPECT_EQ(a.time_batch.spike_buffer_bytes, 65536u);
  EXPECT_NE(arch_hash(a), arch_hash(ev));
  EXPECT_NE(arch_hash(a), arch_hash(parse_arch(replace(tb, "time_window: 4", "time_window: 2"), "x.yaml")));
  expect_reject(std::string(kGood) + "dataflow: spatial\n", "dataflow: expected event or time_batched, got 'spatial'");
  expect_reject(std::string(kGood) + "dataflow: time_batched\n", "time_batch: missing");
  expect_reject(std::string(kGood) + "time_batch: {time_window: 4}\n", "time_batch: only valid with dataflow: time_batched");
  expect_reject(replace(tb, "time_window: 4", "time_window: 0"), "time_batch.time_window: 0 is out of range");
  expect_reject(replace(tb, "sample_batch: 8", "sample_batch: -1"), "time_batch.sample_batch: expected a plain");
  expect_reject(replace(tb, "spike_buffer: 64 KiB", "spike_buffer: 64"), "time_batch.spike_buffer: missing unit");
  expect_reject(replace(tb, "psum_entries: 32", "psum_entries: 32, depth: 2"), "time_batch.depth: unknown key");
  expect_reject(replace(tb, "psum_entries: 32, ", ""), "time_batch.psum_entries: missing");
}

// issue 14, parallel steps: P adders per lane, 1..W, and Pu update units per lane, 1..B;
// absent (or 1) adds no canonical line, so today's time_batched configs keep their hash.
TEST(ArchSpec, ParallelSteps) {
  const std::string tb = std::string(kGood) +
                         "dataflow: time_batched\ntime_batch: {time_window: 4, sample_batch: 8, psum_entries: 32, "
                         "spike_buffer: 64 KiB}\n";
  const ArchSpec a = parse_arch(tb, "x.yaml");
  EXPECT_EQ(a.time_batch.parallel_steps, 1u);
  EXPECT_EQ(a.time_batch.update_units, 1u);
  const std::string one = replace(tb, "psum_entries: 32", "psum_entries: 32, parallel_steps: 1, update_units: 1");
  EXPECT_EQ(canonical_text(parse_arch(one, "x.yaml")), canonical_text(a));
  EXPECT_EQ(canonical_text(a).find("parallel_steps"), std::string::npos);
  EXPECT_EQ(canonical_text(a).find("update_units"), std::string::npos);
  const ArchSpec p2 = parse_arch(replace(tb, "psum_entries: 32", "psum_entries: 32, parallel_steps: 2"), "x.yaml");
  EXPECT_EQ(p2.time_batch.parallel_steps, 2u);
  EXPECT_NE(arch_hash(p2), arch_hash(a));
  const ArchSpec u2 = parse_arch(replace(tb, "psum_entries: 32", "psum_entries: 32, update_units: 2"), "x.yaml");
  EXPECT_EQ(u2.time_batch.update_units, 2u);
  EXPECT_NE(arch_hash(u2), arch_hash(a));
  EXPECT_NE(arch_hash(u2), arch_hash(p2));
  expect_reject(replace(tb, "psum_entries: 32", "psum_entries: 32, parallel_steps: 5"),
                "time_batch.parallel_steps: 5 is out of range [1, 4]");
  expect_reject(replace(tb, "psum_entries: 32", "psum_entries: 32, parallel_steps: 0"),
                "time_batch.parallel_steps: 0 is out of range [1, 4]");
  expect_reject(replace(tb, "psum_entries: 32", "psum_entries: 32, update_units: 9"),
                "time_batch.update_units: 9 is out of range [1, 8]");
  expect_reject(replace(tb, "psum_entries: 32", "psum_entries: 32, update_units: 0"),
                "time_batch.update_units: 0 is out of range [1, 8]");
  // kGood: 4 lanes, a FIFO of 8: Pu = 3 would write 12 spikes in one cycle; P = 4 adds no
  // spikes per cycle (its adds are psums), so it fits.
  expect_reject(replace(tb, "psum_entries: 32", "psum_entries: 32, update_units: 3"),
                "spike_fifo.depth: 8 is smaller than lanes_per_core × time_batch.update_units (12)");
  EXPECT_NO_THROW(parse_arch(replace(tb, "psum_entries: 32", "psum_entries: 32, parallel_steps: 4"), "x.yaml"));
}

TEST(ArchSpec, ShippedConfigsLoad) {
  for (const char* n : {"default", "small", "large", "default_tb", "default_ptb", "large_ptb", "ann_baseline", "ann_default", "ann_large",
                        "ann_default_ptb", "ann_large_ptb", "ann_default_ptb_runarea", "ann_large_ptb_runarea"}) {
    const ArchSpec a = load_arch_named(n);
    EXPECT_EQ(a.name, n);
    EXPECT_NO_THROW(load_energy_named(a.tech_node)) << n;
  }
  EXPECT_EQ(load_arch_named("default_tb").dataflow, Dataflow::TIME_BATCHED);
  EXPECT_EQ(load_arch_named("ann_baseline").kind, Kind::ANN);
  EXPECT_EQ(load_arch_named("ann_baseline").mac_array->rows, 16u);
  EXPECT_EQ(iso_area_ann(load_arch_named("default")), "ann_default");
  EXPECT_EQ(iso_area_ann(load_arch_named("large")), "ann_large");
  EXPECT_EQ(iso_area_ann(load_arch_named("default_ptb")), "ann_default_ptb");
  EXPECT_EQ(iso_area_ann(load_arch_named("large_ptb")), "ann_large_ptb");
  EXPECT_EQ(iso_area_ann(load_arch_named("small")), "ann_baseline");
}

TEST(EnergyTable, HorowitzNumbers) {
  const EnergyTable t = load_energy_named("45nm");
  EXPECT_NEAR(t.add_j(32), 0.1e-12, 1e-18);
  EXPECT_NEAR(t.add_j(8), 0.03e-12, 1e-18);
  EXPECT_NEAR(t.mult_j(32), 3.1e-12, 1e-18);
  EXPECT_NEAR(t.fp_add_j(32), 0.9e-12, 1e-18);
  EXPECT_NEAR(t.fp_mult_j(32), 3.7e-12, 1e-18);
  // Paper baseline: 3.2 pJ/MAC = int32 mult + add.
  EXPECT_NEAR(t.mult_j(32) + t.add_j(32), 3.2e-12, 1e-18);
  // Interpolation: 16b add lies linearly between 8 and 32 bits; 16b mult on bits².
  EXPECT_NEAR(t.add_j(16), (0.03 + 0.07 * 8.0 / 24.0) * 1e-12, 1e-18);
  EXPECT_NEAR(t.mult_j(16), (0.2 + 2.9 * (256.0 - 64.0) / (1024.0 - 64.0)) * 1e-12, 1e-18);
  // SRAM: table points exact, monotone in size, linear in width, write > read.
  EXPECT_NEAR(t.sram_read_j(8192, 64), 10e-12, 1e-17);
  EXPECT_NEAR(t.sram_read_j(1 << 20, 64), 100e-12, 1e-16);
  EXPECT_NEAR(t.sram_read_j(32768, 128), 40e-12, 1e-16);
  EXPECT_LT(t.sram_read_j(16384, 64), t.sram_read_j(32768, 64));
  EXPECT_GT(t.sram_read_j(16384, 64), t.sram_read_j(8192, 64));
  EXPECT_GT(t.sram_write_j(16384, 64), t.sram_read_j(16384, 64));
  // Register files: the 64 B point, Eyeriss's 0.5 KB point (0.83 pJ per 16 b), log-log between
  // them per bit, sqrt(size) below (a 4 B register: a quarter of the 64 B file's energy).
  EXPECT_NEAR(t.rf_read_j(32, 64), 0.12e-12, 1e-18);
  EXPECT_NEAR(t.rf_read_j(16, 512), 0.83e-12, 1e-18);
  EXPECT_NEAR(t.rf_read_j(32, 4), 0.03e-12, 1e-18);
  EXPECT_NEAR(t.rf_write_j(32, 4), 0.0375e-12, 1e-18);
  const double mid = std::sqrt((0.12e-12 / 32) * (0.83e-12 / 16));  // 181 B is the log-midpoint of 64 and 512
  EXPECT_NEAR(t.rf_read_j(1, 181), mid, mid * 1e-3);
  EXPECT_GT(t.sram_area(65536), 0.3e-6);  // 64 KiB ≈ 0.37 mm²
  EXPECT_LT(t.sram_area(65536), 0.4e-6);
}

TEST(EnergyTable, DerivedNodeScales) {
  const EnergyTable a = load_energy_named("45nm"), b = load_energy_named("22nm");
  EXPECT_NEAR(b.add_j(32) / a.add_j(32), 0.39, 1e-12);
  EXPECT_NEAR(b.sram_read_j(8192, 64) / a.sram_read_j(8192, 64), 0.39, 1e-12);
  EXPECT_NEAR(b.sram_bit_area_m2 / a.sram_bit_area_m2, 0.24, 1e-12);
  EXPECT_NEAR(b.router_hop.energy_j / a.router_hop.energy_j, 0.6, 1e-12);
  EXPECT_EQ(b.node, "22nm");
  EXPECT_NE(b.source.find("scaled from 45nm"), std::string::npos);
}

TEST(EnergyTable, Rejections) {
  const std::string bad = "node: x\nsource: s\nint_add:\n  - {bits: 8, energy: 0.03, area: 36 um2, source: s}\n";
  try {
    parse_energy(bad, "e.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("int_add[0].energy: missing unit"), std::string::npos) << e.what();
  }
}
