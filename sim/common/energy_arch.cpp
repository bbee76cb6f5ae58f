#include "sim/common/energy_arch.hpp"

#include "sim/common/ann_tiled.hpp"
#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace spikenerf::sim {

using nlohmann::json;

namespace {
constexpr uint32_t kPsumBits = 32;     // psum register of an AC lane (docs/numerics.md)
constexpr uint32_t kSpikeAddrBits = 16;  // one spike FIFO entry: the neuron address
constexpr uint32_t kEtsMulBits = 28;   // σq (48 b) × δ (16 b): cost of a ~sqrt(48·16)-bit multiplier
constexpr uint32_t kEtsAddBits = 64;   // L is u63
constexpr double kLutPerSample = 4;    // output unit: 3 sigmoids (rgb) + 1 exp (α) per sample
constexpr uint64_t kInstrMemBytes = 4096;

double mm2(double m2) { return m2 * 1e6; }

void sum_up(ArchEnergy& e, double leakage_w, double clock_hz) {
  e.dynamic_j = 0;
  for (const auto& kv : e.per_component) e.dynamic_j += kv.second;
  e.leakage_j = e.cycles == 0 || clock_hz <= 0 ? 0 : leakage_w * static_cast<double>(e.cycles) / clock_hz;
  e.per_component["leakage"] = e.leakage_j;
  e.total_j = e.dynamic_j + e.leakage_j;
}

double bits_read(const arch::EnergyTable& t, const arch::SramSpec& s) {
  return t.sram_read_j(s.bank_bytes(), s.width_bits) / s.width_bits;
}
double bits_write(const arch::EnergyTable& t, const arch::SramSpec& s) {
  return t.sram_write_j(s.bank_bytes(), s.width_bits) / s.width_bits;
}
}  // namespace

json ArchEnergy::to_json() const {
  return {{"total", total_j}, {"dynamic", dynamic_j}, {"leakage", leakage_j}, {"leakage_ungated", leakage_ungated_j},
          {"per_component", per_component}, {"per_layer", per_layer}, {"cycles", cycles}};
}

json ArchArea::to_json() const { return {{"total", total_mm2}, {"per_component", per_component}}; }

namespace {
// Neurons of layer `n_out` on core `c` (docs/architecture.md, "Mapping").
uint64_t neurons_on(uint64_t n_out, uint32_t cores, uint32_t c) {
  const uint64_t n_c = (n_out + cores - 1) / cores;
  const uint64_t lo = n_c * c;
  return lo >= n_out ? 0 : std::min<uint64_t>(n_c, n_out - lo);
}
// Bits a layer step reads from the spike buffer (signed inputs and signed IF layers are 2 bits:
// fire and sign).
uint64_t src_bits(const isa::Network& n, const isa::LayerDesc& d) {
  uint64_t b = 0;
  for (const auto& s : d.src) b += uint64_t{s.n} * (s.kind == isa::SrcKind::INPUT || n.layers[s.layer].sgn ? 2 : 1);
  return b;
}
uint64_t spike_vector_bits(const isa::Network& n) {
  uint64_t b = 2 * uint64_t{n.consts.n_inputs};
  for (const auto& d : n.layers)
    if (d.kind == isa::LayerKind::IF) b += (d.sgn ? 2u : 1u) * d.n_out;
  return b;
}
// The share of neuron updates (and vmem words) that belong to signed IF layers: every layer
// updates n_out neurons per (step, sample), so the share is Σ_signed n_out / Σ n_out. Their
// vmem word holds the kCountBits net count beside the membrane, and their update adds a
// second compare (z < 0) and a count increment or decrement (docs/isa.md, LAYER).
double signed_share(const isa::Program& p) {
  double all = 0, sg = 0;
  for (const auto& net : p.nets)
    for (const auto& d : net.layers) all += d.n_out, sg += d.sgn ? d.n_out : 0;
  return all > 0 ? sg / all : 0.0;
}
uint64_t input_bits_per_sample(const isa::Network& n) {
  return uint64_t{n.consts.n_inputs} * (n.consts.coding == isa::Coding::DETERMINISTIC ? 64 : 32);
}
double per_bit_rd(const arch::EnergyTable& t, uint64_t bytes) { return t.sram_read_j(std::max<uint64_t>(bytes, 1), 64) / 64; }
double per_bit_wr(const arch::EnergyTable& t, uint64_t bytes) { return t.sram_write_j(std::max<uint64_t>(bytes, 1), 64) / 64; }
}  // namespace

SnnBuffers snn_buffers(const isa::Program& p, const arch::ArchSpec& a) {
  SnnBuffers b;
  uint64_t bias_core = 0;
  for (uint32_t c = 0; c < a.cores; ++c) {
    uint64_t n = 0;
    for (const auto& net : p.nets)
      for (const auto& d : net.layers) n += neurons_on(d.n_out, a.cores, c);
    bias_core = std::max(bias_core, n * 4);
  }
  b.bias_bytes = bias_core;
  for (const auto& net : p.nets) {
    b.spike_bytes = std::max<uint64_t>(b.spike_bytes, (uint64_t{a.packet.samples} * spike_vector_bits(net) + 7) / 8);
    b.input_bytes = std::max<uint64_t>(b.input_bytes, uint64_t{a.packet.samples} * input_bits_per_sample(net) / 8);
  }
  return b;
}

// The event dataflow (docs/isa.md, LAYER): per layer step of a sample, each non-zero source
// spike reads one weight word per neuron; every neuron reads its bias and vmem, adds, compares
// and writes vmem back; the step reads the source spike vectors and writes its own. The
// per-layer step count is Counters::sample_steps when every layer runs once per ENC.
SnnAccesses snn_event_accesses(const Counters& c, const isa::Program& p, const arch::ArchSpec& a) {
  SnnAccesses x;
  const double steps = static_cast<double>(c.sample_steps);
  // Per step of one sample, averaged over the program's networks (they share one shape in
  // every shipped model; the counters are summed over networks).
  double words = 0, srd = 0, swr = 0, inrd = 0, inwr = 0;
  for (const auto& net : p.nets) {
    for (const auto& d : net.layers) words += d.n_out, srd += static_cast<double>(src_bits(net, d));
    swr += static_cast<double>(spike_vector_bits(net));
    inrd += 32.0 * net.consts.n_inputs;
    if (net.consts.coding == isa::Coding::DETERMINISTIC) inrd += 32.0 * net.consts.n_inputs, inwr += 32.0 * net.consts.n_inputs;
  }
  const double nn = std::max<size_t>(p.nets.size(), 1);
  words /= nn, srd /= nn, swr /= nn, inrd /= nn, inwr /= nn;
  // Layer steps: exact when bias_add = sample_steps × Σ n_out, else scaled to bias_add.
  const double layer_scale = words > 0 && steps > 0 ? static_cast<double>(c.bias_add) / (words * steps) : 1.0;
  x.weight_rd = static_cast<double>(c.weight_reads) * a.weight_bits;
  x.bias_rd = static_cast<double>(c.bias_add) * 32;
  const double share = signed_share(p);
  const double vword = a.vmem_bits + isa::kCountBits * share;  // mean vmem word bits
  x.vmem_rd = static_cast<double>(c.vmem_reads) * vword;
  x.vmem_wr = static_cast<double>(c.vmem_writes) * vword;
  x.spike_rd = steps * srd * layer_scale;
  x.spike_wr = steps * swr;
  x.input_rd = steps * inrd;
  x.input_wr = steps * inwr;
  // The lane's psum is one 32-bit register: read and written by every add.
  x.psum.reads = x.psum.writes = static_cast<double>(c.ac);
  x.psum.bits = 32, x.psum.bytes = 4;
  x.adds = static_cast<double>(c.ac);
  x.neuron_updates = static_cast<double>(c.bias_add);
  x.signed_updates = x.neuron_updates * share;
  x.direct_macs = static_cast<double>(c.mac);
  x.rng_calls = static_cast<double>(c.rng_calls);
  for (const auto& net : p.nets)
    if (c.rng_calls == 0 && net.consts.coding == isa::Coding::DETERMINISTIC)
      x.det_encodes = std::max(x.det_encodes, steps * net.consts.n_inputs);
  x.spikes = static_cast<double>(c.spikes);
  x.input_spikes = static_cast<double>(c.input_spikes);
  x.ets = static_cast<double>(c.ets_stopped + c.ets_continued);
  x.samples = static_cast<double>(c.samples);
  const auto it = c.busy.find("controller");
  x.instructions = it == c.busy.end() ? 0.0 : static_cast<double>(it->second);
  x.cycles = c.cycles;
  x.busy = c.busy;
  uint32_t W = 1, B = 1;
  for (const auto& net : p.nets)
    for (const auto& in : net.code)
      if (in.op == isa::Op::WIN) W = std::max(W, in.a), B = std::max(B, in.b);
  // A program with windows keeps W steps of every sample's vectors in the spike buffer
  // (docs/architecture.md, "Dataflows"), as the dataflow model charges it.
  x.spike_buffer_steps = W;
  if (!c.reuse.empty()) {  // time_batched layers (docs/architecture.md, "Dataflows")
    const auto r = [&](const char* k) {
      const auto i = c.reuse.find(k);
      return i == c.reuse.end() ? 0.0 : static_cast<double>(i->second);
    };
    // The event layers' neuron updates read their bias and use the one psum register as above.
    x.bias_rd = (static_cast<double>(c.bias_add) - r("vmem_reg_writes") + r("bias_reads")) * 32;
    x.psum.reads = static_cast<double>(c.ac) - r("weight_reg_reads") + r("psum_reads");
    x.psum.writes = static_cast<double>(c.ac) - r("weight_reg_reads") + r("psum_writes");
    x.psum.bytes = uint64_t{W} * B * 4;
    x.weight = {r("weight_reg_reads"), r("weight_reg_writes"), a.weight_bits, (a.weight_bits + 7) / 8};
    x.vmem = {r("vmem_reg_reads"), r("vmem_reg_writes"), a.vmem_bits, uint64_t{B} * 4 + 4};
  }
  return x;
}

// Leakage (docs/architecture.md, "Leakage and power gating"): every block leaks area ×
// density while powered. A core's logic (lanes, FIFO, router port) is power-gated outside its
// busy cycles, the encoder and ETS unit outside theirs; SRAM banks that hold data retain it
// (leak every cycle), banks that hold nothing are off; controller and output unit never gate.
static double gated_leakage_j(const SnnAccesses& x, const isa::Program& p, const arch::ArchSpec& a, const arch::EnergyTable& t) {
  if (x.cycles == 0 || a.clock_hz == 0) return 0.0;
  const ArchArea ar = snn_run_area(x, p, a, t);
  const double w = t.leakage_w_per_m2 * 1e-6 / static_cast<double>(a.clock_hz);  // J per mm² per cycle
  const double cyc = static_cast<double>(x.cycles);
  auto busy = [&](const std::string& k) {
    const auto it = x.busy.find(k);
    return it == x.busy.end() ? 0.0 : std::min(cyc, static_cast<double>(it->second));
  };
  // The program's buffers hold the packet (biases, spike vectors, input rates) for the whole
  // run: they leak every cycle, as the controller and output unit do.
  double j = (ar.per_component.at("controller") + ar.per_component.at("output") + ar.per_component.at("bias_buffer") +
              ar.per_component.at("spike_buffer") + ar.per_component.at("input_buffer")) *
             cyc * w;
  j += ar.per_component.at("encoder") * busy("encoder") * w + ar.per_component.at("ets") * busy("ets") * w;
  const double core_logic = (ar.per_component.at("ac_lanes") + ar.per_component.at("lane_rf") +
                             ar.per_component.at("spike_fifo") + ar.per_component.at("router")) /
                            a.cores;
  const double wbank = ar.per_component.at("weight_sram") / (double(a.cores) * a.weight_sram.banks);
  const double vbank = ar.per_component.at("vmem_sram") / (double(a.cores) * a.vmem_sram.banks);
  for (uint32_t c = 0; c < a.cores; ++c) {
    j += core_logic * busy(fmt::format("core{}", c)) * w;
    uint64_t wbytes = 0, vbytes = 0;
    for (const auto& net : p.nets) {
      uint64_t v = 0;
      for (const auto& d : net.layers) {
        const uint64_t m = neurons_on(d.n_out, a.cores, c);
        wbytes += m * d.fan_in() * a.weight_bits / 8;
        v += m * a.packet.samples * (a.vmem_bits + (d.sgn ? isa::kCountBits : 0)) / 8;
      }
      vbytes = std::max(vbytes, v);
    }
    auto banks = [](uint64_t used, const arch::SramSpec& s) {
      return static_cast<double>(std::min<uint64_t>(s.banks, (used + s.bank_bytes() - 1) / s.bank_bytes()));
    };
    j += (banks(wbytes, a.weight_sram) * wbank + banks(vbytes, a.vmem_sram) * vbank) * cyc * w;
  }
  return j;
}

ArchEnergy snn_price(const SnnAccesses& x, const isa::Program& p, const arch::ArchSpec& a, const arch::EnergyTable& t,
                     double k) {
  if (a.kind != arch::Kind::SNN) fail("energy_arch: arch {} is not an SNN spec", a.name);
  ArchEnergy e;
  auto& pc = e.per_component;
  const SnnBuffers b = snn_buffers(p, a);
  const double links = arch::broadcast_links(a.router.topology, a.cores);
  pc["weight_sram"] = k * x.weight_rd * bits_read(t, a.weight_sram);
  pc["bias_sram"] = k * x.bias_rd * per_bit_rd(t, b.bias_bytes);
  pc["vmem_sram"] = k * (x.vmem_rd * bits_read(t, a.vmem_sram) + x.vmem_wr * bits_write(t, a.vmem_sram));
  const uint64_t sb = b.spike_bytes * std::max<uint32_t>(1, x.spike_buffer_steps);
  pc["spike_buffer"] = k * (x.spike_rd * per_bit_rd(t, sb) + x.spike_wr * per_bit_wr(t, sb));
  pc["input_buffer"] = k * (x.input_rd * per_bit_rd(t, b.input_bytes) + x.input_wr * per_bit_wr(t, b.input_bytes));
  double rf = 0;
  for (const auto* r : {&x.psum, &x.weight, &x.vmem})
    rf += r->reads * t.rf_read_j(r->bits, r->bytes) + r->writes * t.rf_write_j(r->bits, r->bytes);
  pc["registers"] = rf;
  // AC lanes: one int32 add per AC; per neuron update one bias add and one threshold compare
  // (the reset subtract is the compare's result).
  pc["ac_lanes"] = x.adds * t.add_j(kPsumBits) + x.neuron_updates * (t.add_j(a.vmem_bits) + t.cmp_j(a.vmem_bits)) +
                  x.signed_updates * (t.cmp_j(a.vmem_bits) + t.add_j(isa::kCountBits));
  pc["encoder"] = x.rng_calls * (t.rng_hash.energy_j + t.cmp_j(32)) + x.det_encodes * t.add_j(32);
  // Direct input layer (issue 13): one weight_bits multiply, a 64-bit accumulate and one weight
  // read per MAC of the host-side first layer (Counters::mac; 0 without one).
  pc["direct_macs"] = x.direct_macs * (t.mult_j(a.weight_bits) + t.add_j(64) + k * a.weight_bits * bits_read(t, a.weight_sram));
  // Spikes: FIFO write + read of the address, then `links` router hops to reach every core.
  const uint64_t fifo_bytes = uint64_t{a.spike_fifo.depth} * kSpikeAddrBits / 8;
  pc["spike_fifo"] = x.spikes * (t.rf_write_j(kSpikeAddrBits, fifo_bytes) + t.rf_read_j(kSpikeAddrBits, fifo_bytes));
  pc["router"] = (x.spikes + x.input_spikes) * links * t.router_hop.energy_j;
  pc["ets"] = x.ets * (t.mult_j(kEtsMulBits) + t.add_j(kEtsAddBits) + t.cmp_j(kEtsAddBits));
  pc["output"] = x.samples * kLutPerSample * t.lut.energy_j;
  pc["controller"] = x.instructions * t.rf_read_j(32);
  e.cycles = x.cycles;
  e.dynamic_j = 0;
  for (const auto& kv : pc) e.dynamic_j += kv.second;
  e.leakage_j = gated_leakage_j(x, p, a, t);
  e.leakage_ungated_j = x.cycles == 0 || a.clock_hz == 0
                            ? 0.0
                            : snn_run_area(x, p, a, t).total_mm2 * 1e-6 * t.leakage_w_per_m2 * static_cast<double>(x.cycles) /
                                  static_cast<double>(a.clock_hz);
  pc["leakage"] = e.leakage_j;
  e.total_j = e.dynamic_j + e.leakage_j;
  return e;
}

ArchEnergy snn_arch_energy(const Counters& c, const isa::Program& p, const arch::ArchSpec& a,
                           const arch::EnergyTable& t) {
  ArchEnergy e = snn_price(snn_event_accesses(c, p, a), p, a, t);
  // Synaptic energy per layer: its ACs (weight read, add, psum register) and the spikes it emits
  // (FIFO, router), priced by the same rows as the totals: one AC's and one spike's accesses.
  const size_t L = std::max(c.ac_per_layer.size(), c.spikes_per_layer.size());
  e.per_layer.assign(L, 0.0);
  SnnAccesses one_ac, one_spike;
  one_ac.weight_rd = a.weight_bits;
  one_ac.psum.reads = one_ac.psum.writes = 1;
  one_ac.adds = 1;
  one_spike.spikes = 1;
  const double per_ac = snn_price(one_ac, p, a, t).dynamic_j;
  const double per_spike = snn_price(one_spike, p, a, t).dynamic_j;
  for (size_t l = 0; l < L; ++l) {
    if (l < c.ac_per_layer.size()) e.per_layer[l] += static_cast<double>(c.ac_per_layer[l]) * per_ac;
    if (l < c.spikes_per_layer.size()) e.per_layer[l] += static_cast<double>(c.spikes_per_layer[l]) * per_spike;
  }
  return e;
}

ArchArea snn_arch_area(const arch::ArchSpec& a, const arch::EnergyTable& t) {
  ArchArea r;
  auto& pc = r.per_component;
  const double C = a.cores;
  pc["weight_sram"] = mm2(C * t.sram_area(a.weight_sram.size_bytes));
  pc["vmem_sram"] = mm2(C * t.sram_area(a.vmem_sram.size_bytes));
  // Per lane P adders (time_batch.parallel_steps), one psum register and Pu neuron-update units
  // (time_batch.update_units; both 1 without them).
  const double P = a.time_batch.parallel_steps, Pu = a.time_batch.update_units;
  pc["ac_lanes"] = mm2(C * a.lanes_per_core *
                       (P * t.add_area(kPsumBits) + t.rf_write.area_m2 + Pu * (t.add_area(a.vmem_bits) + t.cmp_area(a.vmem_bits))));
  pc["encoder"] = mm2(a.encoder.lanes * (t.rng_hash.area_m2 + t.cmp_area(32)));
  pc["spike_fifo"] = mm2(C * a.spike_fifo.depth * t.rf_write.area_m2 * kSpikeAddrBits / t.rf_write.bits);
  pc["router"] = mm2(C * t.router_hop.area_m2);
  pc["ets"] = mm2(a.ets.lanes * (t.mult_area(kEtsMulBits) + t.add_area(kEtsAddBits) + t.cmp_area(kEtsAddBits)));
  pc["output"] = mm2(t.lut.area_m2);
  pc["controller"] = mm2(t.sram_area(kInstrMemBytes) + 2 * t.add_area(32));
  for (const auto& kv : pc) r.total_mm2 += kv.second;
  return r;
}

bool iso_area(double snn_mm2, double ann_mm2) {
  return snn_mm2 > 0 && std::abs(snn_mm2 - ann_mm2) / snn_mm2 < kIsoAreaTolerance;
}

uint64_t lane_rf_bytes(const SnnAccesses& x) {
  uint64_t b = x.psum.bytes;
  for (const auto* r : {&x.weight, &x.vmem})
    if (r->reads + r->writes > 0) b += r->bytes;
  return b;
}

ArchArea snn_run_area(const SnnAccesses& x, const isa::Program& p, const arch::ArchSpec& a, const arch::EnergyTable& t) {
  ArchArea r = snn_arch_area(a, t);
  auto& pc = r.per_component;
  const SnnBuffers b = snn_buffers(p, a);
  pc["bias_buffer"] = mm2(a.cores * t.sram_area(b.bias_bytes));
  pc["spike_buffer"] = mm2(t.sram_area(b.spike_bytes * std::max<uint32_t>(1, x.spike_buffer_steps)));
  pc["input_buffer"] = mm2(t.sram_area(b.input_bytes));
  // The AC lane's area (snn_arch_area) holds one 4-byte psum register; larger files add latches.
  const uint64_t rf = lane_rf_bytes(x);
  pc["lane_rf"] = mm2(double(a.cores) * a.lanes_per_core * static_cast<double>(rf > 4 ? rf - 4 : 0) * 8 *
                      t.rf_write.area_m2 / t.rf_write.bits);
  r.total_mm2 = 0;
  for (const auto& kv : pc) r.total_mm2 += kv.second;
  return r;
}

uint64_t ann_arch_cycles(const isa::Program& p, const std::vector<uint64_t>& spn, const arch::ArchSpec& ann) {
  return ann_tiled(p, spn, ann).cycles;
}

// The ANN on the tiled MAC array (sim/common/ann_tiled): per MAC a weight_bits multiply and an
// int32 add, two operand pipeline registers latched and the PE's 32-bit accumulator read and
// written; the SRAM traffic of the tiling; ReLU a compare. The whole array leaks every cycle
// (it is busy for all of them, at the utilisation the tiling gives).
ArchEnergy ann_arch_energy(const isa::Program& p, const std::vector<uint64_t>& spn, const arch::ArchSpec& a,
                           const arch::EnergyTable& t, double k) {
  const AnnTiled x = ann_tiled(p, spn, a);
  ArchEnergy e;
  auto& pc = e.per_component;
  const uint32_t wb = a.weight_bits;
  pc["mac_array"] = static_cast<double>(x.macs) * (t.mult_j(wb) + t.add_j(kPsumBits));
  pc["registers"] = x.pipe_reg_writes * t.rf_write_j(wb, wb / 8) + x.acc_reads * t.rf_read_j(kPsumBits, 4) +
                    x.acc_writes * t.rf_write_j(kPsumBits, 4);
  pc["weight_sram"] = k * x.weight_rd * bits_read(t, a.weight_sram);
  pc["act_sram"] = k * (x.act_rd * bits_read(t, a.vmem_sram) + x.act_wr * bits_write(t, a.vmem_sram));
  pc["activation"] = x.relus * t.cmp_j(wb);
  pc["output"] = x.samples * kLutPerSample * t.lut.energy_j;
  pc["controller"] = static_cast<double>(x.tiles) * t.rf_read_j(32);  // one instruction per (sample batch, column tile)
  e.cycles = x.cycles;
  e.per_layer.clear();
  sum_up(e, ann_arch_area(a, t).total_mm2 * 1e-6 * t.leakage_w_per_m2, static_cast<double>(a.clock_hz));
  e.leakage_ungated_j = e.leakage_j;
  return e;
}

ArchArea ann_arch_area(const arch::ArchSpec& a, const arch::EnergyTable& t) {
  ArchArea r;
  auto& pc = r.per_component;
  pc["weight_sram"] = mm2(t.sram_area(a.weight_sram.size_bytes));
  pc["act_sram"] = mm2(t.sram_area(a.vmem_sram.size_bytes));
  pc["mac_array"] = mm2(double(a.mac_array->rows) * a.mac_array->cols *
                        (t.mult_area(a.weight_bits) + t.add_area(32) + t.rf_write.area_m2));
  pc["activation"] = mm2(a.mac_array->cols * t.cmp_area(a.weight_bits));
  pc["output"] = mm2(t.lut.area_m2);
  pc["controller"] = mm2(t.sram_area(kInstrMemBytes) + 2 * t.add_area(32));
  for (const auto& kv : pc) r.total_mm2 += kv.second;
  return r;
}

// Per layer of network 0, the break-even spike count: a layer's energy per sample on the SNPU
// (event dataflow) is rT · fan_in · A + T · Bt, with rT the spikes per source neuron per sample
// (spike rate × T), A per source spike (n_out weight words read, added into psum registers, and
// the leakage of the chunk cycles it takes) and Bt per step (n_out bias reads, vmem read-modify-
// writes, adds and compares, the source and output spike vectors, and the leakage of the
// chunk's 1 + vm cycles); on the ANN array it is E_ann (its MACs, registers, SRAM traffic of the
// tiling and the leakage of its cycles, per sample). SNN = ANN at rT* = (E_ann − T·Bt) /
// (fan_in · A); the measured point is (T_eff, rT) of the run. Leakage here is ungated.
json break_even_json(const Counters& c, const isa::Program& p, const arch::ArchSpec& a, const arch::EnergyTable& st,
                     const arch::ArchSpec& ann, const arch::EnergyTable& at, const std::vector<uint64_t>& spn) {
  json out = json::array();
  if (p.nets.empty() || c.samples == 0 || spn.empty() || spn[0] == 0) return out;
  const auto& net = p.nets[0];
  const SnnBuffers b = snn_buffers(p, a);
  const double samples = static_cast<double>(c.samples);
  const double T_eff = static_cast<double>(c.sample_steps) / samples;
  const uint64_t wf = std::max<uint64_t>(1, (uint64_t{a.lanes_per_core} * a.weight_bits + a.weight_sram.row_bits() - 1) /
                                                a.weight_sram.row_bits());
  const uint64_t vm = a.vmem_sram.ports >= 2 ? 1 : 2;
  const double p_snn = snn_run_area(SnnAccesses{}, p, a, st).total_mm2 * 1e-6 * st.leakage_w_per_m2 / static_cast<double>(a.clock_hz);
  const double p_ann = ann_arch_area(ann, at).total_mm2 * 1e-6 * at.leakage_w_per_m2 / static_cast<double>(ann.clock_hz);
  const double e_ac = a.weight_bits * bits_read(st, a.weight_sram) + st.add_j(kPsumBits) + st.rf_read_j(kPsumBits, 4) +
                      st.rf_write_j(kPsumBits, 4);
  const double e_upd = 32 * per_bit_rd(st, b.bias_bytes) +
                       a.vmem_bits * (bits_read(st, a.vmem_sram) + bits_write(st, a.vmem_sram)) + st.add_j(a.vmem_bits) +
                       st.cmp_j(a.vmem_bits);
  const AnnTiled tiles = ann_tiled(p, {spn[0]}, ann);
  const uint32_t awb = ann.weight_bits;
  const double e_mac = at.mult_j(awb) + at.add_j(kPsumBits) + 2 * at.rf_write_j(awb, awb / 8) +
                       at.rf_read_j(kPsumBits, 4) + at.rf_write_j(kPsumBits, 4);
  for (size_t l = 0; l < net.layers.size() && l < tiles.layers.size(); ++l) {
    const auto& d = net.layers[l];
    const auto& tl = tiles.layers[l];
    const double fi = d.fan_in(), no = d.n_out, S = static_cast<double>(tl.samples);
    const double n_c = static_cast<double>((d.n_out + a.cores - 1) / a.cores);
    const double ch = std::ceil(n_c / a.lanes_per_core);
    const double A = no * e_ac + p_snn * ch * static_cast<double>(wf);
    double Bt = no * e_upd + static_cast<double>(src_bits(net, d)) * per_bit_rd(st, b.spike_bytes) + p_snn * ch * (1.0 + vm);
    if (d.kind == isa::LayerKind::IF) Bt += (d.sgn ? 2 : 1) * no * per_bit_wr(st, b.spike_bytes);
    if (d.sgn)
      Bt += no * (isa::kCountBits * (bits_read(st, a.vmem_sram) + bits_write(st, a.vmem_sram)) + st.cmp_j(a.vmem_bits) +
                  st.add_j(isa::kCountBits));
    const double e_ann = (static_cast<double>(tl.macs) * e_mac +
                          static_cast<double>(tl.batches * tl.fan_in * d.n_out) * awb * bits_read(at, ann.weight_sram) +
                          static_cast<double>(tl.samples * tl.fan_in * tl.tiles) * awb * bits_read(at, ann.vmem_sram) +
                          static_cast<double>(tl.samples * d.n_out) * awb * bits_write(at, ann.vmem_sram) +
                          p_ann * static_cast<double>(tl.cycles)) /
                         S;
    const double events = l < c.ac_per_layer.size() && no > 0 ? static_cast<double>(c.ac_per_layer[l]) / no : 0.0;
    const double rT = events / (fi * samples);
    out.push_back({{"layer", l}, {"kind", d.kind == isa::LayerKind::IF ? "if" : "out"}, {"fan_in", d.fan_in()},
                   {"n_out", d.n_out}, {"rate_T_measured", rT}, {"T_eff_measured", T_eff},
                   {"per_source_spike_j", fi * A}, {"per_step_j", Bt}, {"ann_j_per_sample", e_ann},
                   {"snn_j_per_sample", rT * fi * A + T_eff * Bt},
                   {"rate_T_break_even", std::max(0.0, (e_ann - T_eff * Bt) / (fi * A))},
                   {"T_break_even_at_zero_spikes", Bt > 0 ? e_ann / Bt : 0.0}});
  }
  return out;
}

json arch_report(const Counters& c, const isa::Program& p, const arch::ArchSpec& snn, const arch::ArchSpec& ann,
                 const ArchRunShape& shape) {
  return arch_report(c, p, snn, arch::load_energy_named(snn.tech_node), ann, arch::load_energy_named(ann.tech_node),
                     shape);
}

json arch_report(const Counters& c, const isa::Program& p, const arch::ArchSpec& snn, const arch::EnergyTable& st,
                 const arch::ArchSpec& ann, const arch::EnergyTable& at, const ArchRunShape& shape) {
  json j;
  const double clk = static_cast<double>(snn.clock_hz);
  const double cyc = static_cast<double>(c.cycles);
  const double secs = cyc / clk;
  const double samples = static_cast<double>(c.samples);
  j["cycles"] = c.cycles;
  json lat;
  lat["total"] = secs;
  lat["per_sample"] = samples > 0 ? secs / samples : 0.0;
  const double per_ray = shape.rays > 0 ? secs / static_cast<double>(shape.rays) : 0.0;
  lat["per_ray"] = per_ray;
  lat["per_frame"] = per_ray * static_cast<double>(shape.frame_rays);
  j["latency_s"] = lat;
  j["fps"] = per_ray > 0 && shape.frame_rays > 0 ? 1.0 / (per_ray * static_cast<double>(shape.frame_rays)) : 0.0;
  json util = json::object();
  double core_sum = 0;
  for (const auto& [k, v] : c.busy) {
    util[k] = cyc > 0 ? static_cast<double>(v) / cyc : 0.0;
    if (k.rfind("core", 0) == 0) core_sum += static_cast<double>(v);
  }
  util["cores_mean"] = cyc > 0 && snn.cores > 0 ? core_sum / (cyc * snn.cores) : 0.0;
  j["utilization"] = util;
  j["stalls"] = c.stalls;
  const ArchEnergy se = snn_arch_energy(c, p, snn, st);
  std::vector<uint64_t> spn = shape.samples_per_net;
  if (spn.empty()) spn = {c.samples};
  const ArchEnergy ae = ann_arch_energy(p, spn, ann, at);
  json sj = se.to_json();
  sj["arch"] = snn.name;
  sj["node"] = st.node;
  json aj = ae.to_json();
  aj["arch"] = ann.name;
  aj["node"] = at.node;
  aj["latency_s"] = static_cast<double>(ae.cycles) / static_cast<double>(ann.clock_hz);
  aj["tiling"] = ann_tiled(p, spn, ann).to_json();
  const SnnBuffers bufs = snn_buffers(p, snn);
  sj["buffers_bytes"] = {{"bias_per_core", bufs.bias_bytes}, {"spike_buffer", bufs.spike_bytes},
                         {"input_buffer", bufs.input_bytes}};
  // Sensitivity of ANN/SNN to the SRAM energy per bit (every SRAM of both machines scaled).
  json sens = json::object();
  const SnnAccesses sx = snn_event_accesses(c, p, snn);
  for (const auto& [k, name] : {std::pair{0.5, "sram_half"}, std::pair{2.0, "sram_double"}}) {
    const double s_j = snn_price(sx, p, snn, st, k).total_j, a_j = ann_arch_energy(p, spn, ann, at, k).total_j;
    sens[name] = {{"snn", s_j}, {"ann", a_j}, {"ratio_ann_over_snn", s_j > 0 ? a_j / s_j : 0.0}};
  }
  j["energy_j"] = {{"snn_arch", sj}, {"ann_arch", aj},
                   {"ratio_ann_over_snn", se.total_j > 0 ? ae.total_j / se.total_j : 0.0}, {"sensitivity", sens},
                   {"break_even", break_even_json(c, p, snn, st, ann, at, spn)}};
  // The SNN's area with the program's buffers (snn_run_area, what leaks) against its partner's.
  const ArchArea s_area = snn_run_area(sx, p, snn, st), a_area = ann_arch_area(ann, at);
  j["area_mm2"] = {{"snn", s_area.to_json()}, {"snn_spec", snn_arch_area(snn, st).total_mm2}, {"ann", a_area.to_json()},
                   {"snn_over_ann", a_area.total_mm2 > 0 ? s_area.total_mm2 / a_area.total_mm2 : 0.0},
                   {"iso_area", iso_area(s_area.total_mm2, a_area.total_mm2)}};
  return j;
}

}  // namespace spikenerf::sim
