#include "arch/src/energy.hpp"
#include "arch/src/spec.hpp"
#include "sim/common/ann_tiled.hpp"
#include "sim/common/energy_arch.hpp"
#include "sim/common/energy_paper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

using namespace spikenerf;
using namespace spikenerf::sim;

namespace {
// One net: IF layer 0 (2 inputs → 3), OUT layer 1 (3 → 4).
isa::Program two_layer() {
  isa::Program p;
  isa::Network n;
  n.consts.n_inputs = 2;
  isa::LayerDesc a;
  a.kind = isa::LayerKind::IF;
  a.n_out = 3;
  a.src = {{isa::SrcKind::INPUT, 0, 0, 2, 0}};
  isa::LayerDesc b;
  b.kind = isa::LayerKind::OUT;
  b.n_out = 4;
  b.src = {{isa::SrcKind::LAYER, 0, 0, 3, 0}};
  n.layers = {a, b};
  p.nets = {n};
  return p;
}
}  // namespace

TEST(EnergyArch, SnnHandNumbers) {
  const arch::ArchSpec a = arch::load_arch_named("default");  // weight bank 32 KiB × 128 b
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  Counters c;
  c.ac = 1000;
  c.weight_reads = 1000;
  c.ac_per_layer = {1000, 0};
  const ArchEnergy e = snn_arch_energy(c, two_layer(), a, t);
  // 32 KiB, 128 b: 2 × 20 pJ per access, a 16-bit weight is 1/8 of it: 5 pJ.
  EXPECT_NEAR(e.per_component.at("weight_sram"), 1000 * 5e-12, 1e-15);
  // Per AC: int32 add 0.1 pJ; the psum is one 4-byte register, read and written: the 64 B
  // file's 0.12 / 0.15 pJ scaled by sqrt(4 / 64) = 1/4.
  EXPECT_NEAR(e.per_component.at("ac_lanes"), 1000 * 0.1e-12, 1e-16);
  EXPECT_NEAR(e.per_component.at("registers"), 1000 * (0.03e-12 + 0.0375e-12), 1e-16);
  EXPECT_NEAR(e.per_layer[0], 1000 * 5.1675e-12, 1e-15);
  EXPECT_EQ(e.per_component.at("router"), 0.0);
  EXPECT_EQ(e.leakage_j, 0.0);  // no cycles
  EXPECT_NEAR(e.total_j, 1000 * 5.1675e-12, 1e-15);
  // Leakage: area × 20 mW/mm² × time for what is powered. Nothing busy: controller and output
  // leak all 1 ms; every core's weights (≤ 10 B) and vmem state (2 neurons × 1024 samples ×
  // 4 B = 8 KiB ≤ one 16 KiB bank) fill one of its two banks of each SRAM, the other is off.
  c.cycles = 500000;  // 1 ms at 500 MHz
  const ArchEnergy f = snn_arch_energy(c, two_layer(), a, t);
  // The program's buffers (biases, spike vectors, input rates) hold the packet: always on.
  const auto ar = snn_run_area(SnnAccesses{}, two_layer(), a, t).per_component;
  const double on = ar.at("controller") + ar.at("output") + ar.at("bias_buffer") + ar.at("spike_buffer") +
                    ar.at("input_buffer") + 0.5 * (ar.at("weight_sram") + ar.at("vmem_sram"));
  EXPECT_NEAR(f.leakage_j, on * 20e-3 * 1e-3, 1e-12);
  EXPECT_NEAR(f.leakage_ungated_j, snn_run_area(SnnAccesses{}, two_layer(), a, t).total_mm2 * 20e-3 * 1e-3, 1e-12);
  EXPECT_GT(snn_arch_area(a, t).total_mm2, 4 * 0.36);  // four 64 KiB weight SRAMs alone are ≈ 0.37 mm² each
  // A core's logic (lanes, FIFO, router port: a quarter of each) leaks only while busy.
  c.busy = {{"core0", 250000}};
  const ArchEnergy g0 = snn_arch_energy(c, two_layer(), a, t);
  const double logic = (ar.at("ac_lanes") + ar.at("spike_fifo") + ar.at("router")) / 4;
  EXPECT_NEAR(g0.leakage_j - f.leakage_j, logic * 20e-3 * 0.5e-3, 1e-12);
  // Spikes cost FIFO + ring hops (C − 1 = 3 links).
  c = Counters{};
  c.spikes = 10;
  const ArchEnergy g = snn_arch_energy(c, two_layer(), a, t);
  EXPECT_NEAR(g.per_component.at("router"), 10 * 3 * 3.5e-12, 1e-16);
}

// The reads the SNPU does beside weights and vmem: per sample step the input rates (32 bits
// each), per layer step the source spike vectors (inputs 2 bits) and the biases.
TEST(EnergyArch, SnnBufferReads) {
  const arch::ArchSpec a = arch::load_arch_named("default");
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  Counters c;
  c.sample_steps = 10;
  c.bias_add = 10 * 7;  // n_out 3 + 4 per step
  const ArchEnergy e = snn_arch_energy(c, two_layer(), a, t);
  // Input buffer: 1024 samples × 2 inputs × 32 b = 8 KiB, the table's 10 pJ / 64 b point.
  EXPECT_NEAR(e.per_component.at("input_buffer"), 10 * 2 * 32 * (10e-12 / 64), 1e-18);
  // Spike buffer of 1024 × (2·2 + 3) bits = 896 B, below 8 KiB: sqrt(896 / 8192) of the per-bit
  // energy; 10 steps read 2·2 + 3 bits and write 2·2 + 3 bits.
  const double k = std::sqrt(896.0 / 8192.0);
  EXPECT_NEAR(e.per_component.at("spike_buffer"), 70 * k * (10e-12 / 64) + 70 * k * (12e-12 / 64), 1e-18);
  // Biases: 32 bits per neuron update from a per-core bias memory of 2 neurons × 4 B.
  EXPECT_NEAR(e.per_component.at("bias_sram"), 70 * 32 * std::sqrt(8.0 / 8192.0) * (10e-12 / 64), 1e-18);
}

// Issue 13, signed IF layers (docs/isa.md version 3): the vmem word of a signed neuron carries
// its 13-bit net count and its spikes are 2 bits in the spike buffer. two_layer with layer 0
// signed: 3 of the 7 neurons per step are signed, so a vmem access moves 32 + 13·3/7 bits on
// average instead of 32; the spike vectors are 2·2 + 2·3 = 10 bits per sample (1280 B for 1024
// samples), read and written 10 bits per step.
TEST(EnergyArch, SignedLayersChargeTheCountAndTheSignBits) {
  const arch::ArchSpec a = arch::load_arch_named("default");
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  Counters c;
  c.sample_steps = 10;
  c.bias_add = c.vmem_reads = c.vmem_writes = 10 * 7;
  isa::Program sp = two_layer();
  sp.nets[0].layers[0].sgn = true;
  const ArchEnergy u = snn_arch_energy(c, two_layer(), a, t), s = snn_arch_energy(c, sp, a, t);
  EXPECT_NEAR(s.per_component.at("vmem_sram") / u.per_component.at("vmem_sram"), (32 + 13.0 * 3 / 7) / 32, 1e-12);
  const double k = std::sqrt(1280.0 / 8192.0);
  EXPECT_NEAR(s.per_component.at("spike_buffer"), 10 * 10 * k * (10e-12 / 64 + 12e-12 / 64), 1e-18);
  EXPECT_GT(s.per_component.at("ac_lanes"), u.per_component.at("ac_lanes"));  // the second compare
}

// Issue 14: the area a run occupies charges the program's buffers as SRAM of their size and the
// lane register files a dataflow adds; leakage charges that area. two_layer on default: per core
// 2 neurons' biases (8 B), a spike buffer of 896 B (SnnBufferReads), an input buffer of 8 KiB.
TEST(EnergyArch, RunAreaChargesTheBuffers) {
  const arch::ArchSpec a = arch::load_arch_named("default");
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  const double bit = t.sram_bit_area_m2 * 1e6;  // mm² per SRAM bit
  SnnAccesses x;
  const ArchArea ev = snn_run_area(x, two_layer(), a, t);
  EXPECT_NEAR(ev.per_component.at("bias_buffer"), 4 * 8 * 8 * bit, 1e-12);
  EXPECT_NEAR(ev.per_component.at("spike_buffer"), 896 * 8 * bit, 1e-12);
  EXPECT_NEAR(ev.per_component.at("input_buffer"), 8192 * 8 * bit, 1e-12);
  EXPECT_EQ(ev.per_component.at("lane_rf"), 0.0);  // the 4-byte psum register is in the lane
  EXPECT_NEAR(ev.total_mm2 - snn_arch_area(a, t).total_mm2, (32 + 896 + 8192) * 8 * bit, 1e-12);
  // time_batched W = 16, B = 4: a 16-step spike buffer, 64 psums (256 B) and 4 + 1 vmem words
  // (20 B) per lane: 272 B beyond the psum register, 64 lanes, the table's latch area per bit.
  x.spike_buffer_steps = 16;
  x.psum.bytes = 256;
  x.vmem.reads = 1, x.vmem.bytes = 20;
  const ArchArea tb = snn_run_area(x, two_layer(), a, t);
  EXPECT_NEAR(tb.per_component.at("spike_buffer"), 16 * 896 * 8 * bit, 1e-12);
  EXPECT_NEAR(tb.per_component.at("lane_rf"), 64 * 272 * 8 * t.rf_write.area_m2 / t.rf_write.bits * 1e6, 1e-12);
  // 1 ms with every core busy: the extra area leaks 20 mW/mm² for all of it.
  x.cycles = 500000;
  for (int c = 0; c < 4; ++c) x.busy["core" + std::to_string(c)] = x.cycles;
  SnnAccesses y;
  y.cycles = x.cycles, y.busy = x.busy;
  const double d = snn_price(x, two_layer(), a, t).leakage_j - snn_price(y, two_layer(), a, t).leakage_j;
  EXPECT_NEAR(d, (tb.total_mm2 - ev.total_mm2) * 20e-3 * 1e-3, 1e-12);
  EXPECT_TRUE(iso_area(2.736, 2.735));
  EXPECT_FALSE(iso_area(ev.total_mm2 * 1.03, ev.total_mm2));
}

TEST(EnergyArch, IsoAreaPairs) {
  const arch::EnergyTable t45 = arch::load_energy_named("45nm"), t22 = arch::load_energy_named("22nm");
  for (const auto& [snn, ann, t] : {std::tuple{"default", "ann_default", &t45}, std::tuple{"large", "ann_large", &t22},
                                     std::tuple{"default_ptb", "ann_default_ptb", &t45},
                                     std::tuple{"large_ptb", "ann_large_ptb", &t22}}) {
    const double s = snn_arch_area(arch::load_arch_named(snn), *t).total_mm2;
    const double n = ann_arch_area(arch::load_arch_named(ann), *t).total_mm2;
    EXPECT_LT(std::abs(s - n) / s, 0.02) << snn << " " << s << " mm² vs " << ann << " " << n << " mm²";
  }
}

// Issue 13, --input-layer direct: the host-side first layer's MACs (Counters::mac of an SNN run)
// cost a MAC in both models. Paper: 3.2 pJ each beside 0.1 pJ per AC. Arch (45 nm, default): a
// 16-bit multiply 0.2 + 2.9·(16² − 8²)/(32² − 8²) = 0.78 pJ, a 64-bit add 0.2 pJ and the 5 pJ
// weight read of SnnHandNumbers: 5.98 pJ.
TEST(EnergyArch, DirectLayerMacsCostAMacInBothModels) {
  Counters c;
  c.ac = 1000;
  c.mac = 10;
  const PaperEnergy pe = paper_energy(100000, c);
  EXPECT_NEAR(pe.snn_j, (1000 * 0.1 + 10 * 3.2) * 1e-12, 1e-18);
  EXPECT_NEAR(pe.ratio, 100000 * 3.2 / 132.0, 1e-9);
  EXPECT_EQ(pe.snn_mac, 10u);
  const ArchEnergy e = snn_arch_energy(c, two_layer(), arch::load_arch_named("default"), arch::load_energy_named("45nm"));
  EXPECT_NEAR(e.per_component.at("direct_macs"), 10 * 5.98e-12, 1e-16);
}

TEST(EnergyArch, AnnHandNumbers) {
  const arch::ArchSpec a = arch::load_arch_named("ann_baseline");  // 16 × 16, 16-bit
  const arch::EnergyTable t = arch::load_energy_named("45nm");
  const isa::Program p = two_layer();
  const ArchEnergy e = ann_arch_energy(p, {32}, a, t);
  // By hand from arch/energy/45nm.yaml, not through the table's functions:
  // MACs = 32 × (2·3 + 3·4) = 576. A 16b mult lies between 8b 0.2 pJ and 32b 3.1 pJ with cost ∝
  // bits²: 0.2 + 2.9 · (16² − 8²) / (32² − 8²) = 0.2 + 2.9 · 0.2 = 0.78 pJ; a 32b add is 0.1 pJ.
  EXPECT_NEAR(e.per_component.at("mac_array"), 576 * 0.88e-12, 1e-18);
  // Weights fetched once per batch of 16 samples: 2 batches × 18 words × 16 bits from a 128 KiB
  // bank (256 KiB / 2). Per bit, log-log between 32 KiB (20 pJ / 64 b) and 1 MiB (100 pJ / 64 b):
  // 128 KiB is 2/5 of the way (log 4 / log 32), so 0.3125 pJ × (1.5625 / 0.3125)^0.4 = 0.3125 · 5^0.4.
  EXPECT_NEAR(e.per_component.at("weight_sram"), 2 * 18 * 16 * 0.3125e-12 * std::pow(5.0, 0.4), 1e-18);
  // ReLUs: 32 samples × 3 IF neurons, one 16b compare each: 0.03 + 0.07 · (16 − 8) / (32 − 8) pJ.
  EXPECT_NEAR(e.per_component.at("activation"), 96 * (0.03e-12 + 0.07e-12 / 3), 1e-18);
  // Cycles: per layer ceil(32/16) · ceil(n_out/16) · fan_in + one fill/drain of 16 + 16 − 2:
  // (2·1·2 + 30) + (2·1·3 + 30).
  EXPECT_EQ(ann_arch_cycles(p, {32}, a), 70u);
  // Per MAC two 16-bit operand registers (2-byte files: sqrt(2/64) of 0.15 pJ per 32 b, half
  // the bits) and the 4-byte accumulator read and written.
  EXPECT_NEAR(e.per_component.at("registers"),
              576 * (2 * 0.075e-12 * std::sqrt(2.0 / 64) + 0.12e-12 * 0.25 + 0.15e-12 * 0.25), 1e-18);
  EXPECT_GT(e.total_j, e.per_component.at("mac_array"));
}

TEST(EnergyArch, ReportHasEveryKey) {
  const arch::ArchSpec s = arch::load_arch_named("default"), a = arch::load_arch_named("ann_baseline");
  Counters c;
  c.samples = 64;
  c.cycles = 10000;
  c.ac = 5000;
  c.weight_reads = 5000;
  c.busy = {{"controller", 100}, {"core0", 9000}, {"core1", 8000}, {"core2", 7000}, {"core3", 0}};
  c.stalls = {{"ets_wait", 64}};
  ArchRunShape sh;
  sh.rays = 8;
  sh.frame_rays = 100;
  sh.samples_per_net = {64};
  const auto j = arch_report(c, two_layer(), s, a, sh);
  for (const char* k : {"cycles", "latency_s", "fps", "utilization", "stalls", "energy_j", "area_mm2"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_DOUBLE_EQ(j["latency_s"]["per_ray"].get<double>(), 10000.0 / 500e6 / 8);
  EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 1.0 / (10000.0 / 500e6 / 8 * 100));
  EXPECT_DOUBLE_EQ(j["utilization"]["core0"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(j["utilization"]["cores_mean"].get<double>(), 24000.0 / 40000.0);
  EXPECT_TRUE(j["energy_j"]["snn_arch"].contains("per_component"));
  EXPECT_TRUE(j["energy_j"]["snn_arch"].contains("per_layer"));
  EXPECT_GT(j["energy_j"]["ann_arch"]["total"].get<double>(), 0.0);
  EXPECT_GT(j["area_mm2"]["snn"]["total"].get<double>(), 0.0);
}

// The tiled model counts the real utilisation: edge tiles of the real layer shapes.
TEST(AnnTiled, EdgeTiles) {
  const arch::ArchSpec a = arch::load_arch_named("ann_default");  // 16 × 28
  isa::Program p = two_layer();
  p.nets[0].layers[0].n_out = 30;  // two column tiles, the second 2 of 28 wide
  p.nets[0].layers[1].src = {{isa::SrcKind::LAYER, 0, 0, 30, 0}};
  const AnnTiled x = ann_tiled(p, {17}, a);  // two sample batches, the second 1 of 16
  ASSERT_EQ(x.layers.size(), 2u);
  EXPECT_EQ(x.layers[0].batches, 2u);
  EXPECT_EQ(x.layers[0].tiles, 2u);
  EXPECT_EQ(x.layers[0].cycles, 2u * 2 * 2 + 42);
  EXPECT_EQ(x.layers[0].macs, 17u * 2 * 30);
  EXPECT_NEAR(x.layers[0].utilization, 1020.0 / (50.0 * 448), 1e-12);
  // Weights once per batch, activations once per column tile.
  EXPECT_EQ(x.weight_rd, 16.0 * (2 * 2 * 30 + 2 * 30 * 4));
  EXPECT_EQ(x.act_rd, 16.0 * (17 * 2 * 2 + 17 * 30 * 1));
}

// The per-layer synaptic energy adds up to the totals' synaptic rows when a run has nothing else
// that those rows charge (no input spikes): ACs' weight reads, adds and psum register, and the
// spikes' FIFO and router.
TEST(EnergyArch, PerLayerSumsToTheSynapticRows) {
  Counters c;
  c.ac_per_layer = {300, 200};
  c.spikes_per_layer = {0, 7};
  c.ac = 500, c.weight_reads = 500, c.spikes = 7;
  const ArchEnergy e = snn_arch_energy(c, two_layer(), arch::load_arch_named("default"), arch::load_energy_named("45nm"));
  const auto& pc = e.per_component;
  const double rows = pc.at("weight_sram") + pc.at("registers") + pc.at("ac_lanes") + pc.at("spike_fifo") + pc.at("router");
  ASSERT_EQ(e.per_layer.size(), 2u);
  EXPECT_GT(e.per_layer[1], 0.0);
  EXPECT_NEAR(e.per_layer[0] + e.per_layer[1], rows, rows * 1e-12);
}
