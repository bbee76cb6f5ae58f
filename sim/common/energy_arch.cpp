#include "sim/common/energy_arch.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>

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
  return {{"total", total_j}, {"dynamic", dynamic_j}, {"leakage", leakage_j},
          {"per_component", per_component}, {"per_layer", per_layer}, {"cycles", cycles}};
}

json ArchArea::to_json() const { return {{"total", total_mm2}, {"per_component", per_component}}; }

// Per-bit SRAM energy × bits moved: an access of w bits costs sram_*_j(bank, w), so one word of
// b bits costs b/w of an access (accesses are packed, docs/isa.md counts words).
ArchEnergy snn_arch_energy(const Counters& c, const isa::Program& p, const arch::ArchSpec& a,
                           const arch::EnergyTable& t) {
  if (a.kind != arch::Kind::SNN) fail("energy_arch: arch {} is not an SNN spec", a.name);
  ArchEnergy e;
  auto& pc = e.per_component;
  const double wb = a.weight_bits, vb = a.vmem_bits;
  const double spikes = static_cast<double>(c.spikes), in_spikes = static_cast<double>(c.input_spikes);
  const double links = arch::broadcast_links(a.router.topology, a.cores);
  pc["weight_sram"] = static_cast<double>(c.weight_reads) * wb * bits_read(t, a.weight_sram);
  pc["vmem_sram"] = static_cast<double>(c.vmem_reads) * vb * bits_read(t, a.vmem_sram) +
                    static_cast<double>(c.vmem_writes) * vb * bits_write(t, a.vmem_sram);
  // AC lanes: one psum add + psum register write per AC; per neuron update one bias add and
  // one threshold compare (the reset subtract is the compare's result).
  pc["ac_lanes"] = static_cast<double>(c.ac) * (t.add_j(kPsumBits) + t.rf_write_j(kPsumBits)) +
                   static_cast<double>(c.bias_add) * (t.add_j(a.vmem_bits) + t.cmp_j(a.vmem_bits));
  // Encoder: Poisson = one hash + one compare per input per step; deterministic = an
  // accumulator add and register read/write per input per step.
  uint64_t det_inputs = 0;
  if (c.rng_calls == 0)
    for (const auto& n : p.nets)
      if (n.consts.coding == isa::Coding::DETERMINISTIC) det_inputs = std::max<uint64_t>(det_inputs, n.consts.n_inputs);
  pc["encoder"] = static_cast<double>(c.rng_calls) * (t.rng_hash.energy_j + t.cmp_j(32)) +
                  static_cast<double>(c.sample_steps * det_inputs) *
                      (t.add_j(32) + t.rf_read_j(32) + t.rf_write_j(32));
  // Direct input layer (issue 13): one weight_bits multiply, a 64-bit accumulate and one weight
  // read per MAC of the host-side first layer (Counters::mac; 0 without one).
  pc["direct_macs"] = static_cast<double>(c.mac) * (t.mult_j(a.weight_bits) + t.add_j(64) + wb * bits_read(t, a.weight_sram));
  // Spikes: FIFO write + read of the address, then `links` router hops to reach every core.
  pc["spike_fifo"] = spikes * (t.rf_write_j(kSpikeAddrBits) + t.rf_read_j(kSpikeAddrBits));
  pc["router"] = (spikes + in_spikes) * links * t.router_hop.energy_j;
  const double ets = static_cast<double>(c.ets_stopped + c.ets_continued);
  pc["ets"] = ets * (t.mult_j(kEtsMulBits) + t.add_j(kEtsAddBits) + t.cmp_j(kEtsAddBits));
  pc["output"] = static_cast<double>(c.samples) * kLutPerSample * t.lut.energy_j;
  const auto it = c.busy.find("controller");
  const double issued = it == c.busy.end() ? 0.0 : static_cast<double>(it->second);
  pc["controller"] = issued * t.rf_read_j(32);

  // Synaptic energy per layer: its ACs (weight read, add, register) and the spikes it emits.
  const size_t L = std::max(c.ac_per_layer.size(), c.spikes_per_layer.size());
  e.per_layer.assign(L, 0.0);
  const double per_ac = wb * bits_read(t, a.weight_sram) + t.add_j(kPsumBits) + t.rf_write_j(kPsumBits);
  const double per_spike = t.rf_write_j(kSpikeAddrBits) + t.rf_read_j(kSpikeAddrBits) + links * t.router_hop.energy_j;
  for (size_t l = 0; l < L; ++l) {
    if (l < c.ac_per_layer.size()) e.per_layer[l] += static_cast<double>(c.ac_per_layer[l]) * per_ac;
    if (l < c.spikes_per_layer.size()) e.per_layer[l] += static_cast<double>(c.spikes_per_layer[l]) * per_spike;
  }
  e.cycles = c.cycles;
  sum_up(e, snn_arch_area(a, t).total_mm2 * 1e-6 * t.leakage_w_per_m2, static_cast<double>(a.clock_hz));
  return e;
}

ArchArea snn_arch_area(const arch::ArchSpec& a, const arch::EnergyTable& t) {
  ArchArea r;
  auto& pc = r.per_component;
  const double C = a.cores;
  pc["weight_sram"] = mm2(C * t.sram_area(a.weight_sram.size_bytes));
  pc["vmem_sram"] = mm2(C * t.sram_area(a.vmem_sram.size_bytes));
  pc["ac_lanes"] = mm2(C * a.lanes_per_core *
                       (t.add_area(kPsumBits) + t.rf_write.area_m2 + t.add_area(a.vmem_bits) + t.cmp_area(a.vmem_bits)));
  pc["encoder"] = mm2(a.encoder.lanes * (t.rng_hash.area_m2 + t.cmp_area(32)));
  pc["spike_fifo"] = mm2(C * a.spike_fifo.depth * t.rf_write.area_m2 * kSpikeAddrBits / t.rf_write.bits);
  pc["router"] = mm2(C * t.router_hop.area_m2);
  pc["ets"] = mm2(a.ets.lanes * (t.mult_area(kEtsMulBits) + t.add_area(kEtsAddBits) + t.cmp_area(kEtsAddBits)));
  pc["output"] = mm2(t.lut.area_m2);
  pc["controller"] = mm2(t.sram_area(kInstrMemBytes) + 2 * t.add_area(32));
  for (const auto& kv : pc) r.total_mm2 += kv.second;
  return r;
}

uint64_t ann_arch_cycles(const isa::Program& p, const std::vector<uint64_t>& spn, const arch::ArchSpec& ann) {
  if (!ann.mac_array) fail("energy_arch: arch {} has no mac_array", ann.name);
  uint64_t cyc = 0;
  for (size_t k = 0; k < p.nets.size() && k < spn.size(); ++k)
    for (const auto& d : p.nets[k].layers) {
      const uint64_t batches = (spn[k] + ann.mac_array->rows - 1) / ann.mac_array->rows;
      const uint64_t tiles = (d.n_out + ann.mac_array->cols - 1) / ann.mac_array->cols;
      cyc += batches * tiles * d.fan_in();
    }
  return cyc;
}

// The ANN on a rows × cols MAC array: weights are fetched once per batch of `rows` samples
// (reuse across the array's rows); each sample reads its fan_in activations once per column
// tile and writes n_out activations. Activations are weight_bits wide.
ArchEnergy ann_arch_energy(const isa::Program& p, const std::vector<uint64_t>& spn, const arch::ArchSpec& a,
                           const arch::EnergyTable& t) {
  if (a.kind != arch::Kind::ANN || !a.mac_array) fail("energy_arch: arch {} is not an ANN (mac_array) spec", a.name);
  ArchEnergy e;
  auto& pc = e.per_component;
  double macs = 0, wreads = 0, areads = 0, awrites = 0, relus = 0, samples = 0, tile_ops = 0;
  size_t L = 0;
  for (size_t k = 0; k < p.nets.size() && k < spn.size(); ++k) {
    const double S = static_cast<double>(spn[k]);
    samples += S;
    const double batches = std::ceil(S / a.mac_array->rows);
    L = std::max(L, p.nets[k].layers.size());
    for (const auto& d : p.nets[k].layers) {
      const double fi = d.fan_in(), no = d.n_out;
      macs += S * fi * no;
      wreads += batches * fi * no;
      areads += S * fi * std::ceil(no / a.mac_array->cols);
      awrites += S * no;
      if (d.kind == isa::LayerKind::IF) relus += S * no;
      tile_ops += batches * std::ceil(no / a.mac_array->cols);
    }
  }
  const double wb = a.weight_bits;
  pc["mac_array"] = macs * (t.mult_j(a.weight_bits) + t.add_j(32));
  pc["weight_sram"] = wreads * wb * bits_read(t, a.weight_sram);
  pc["act_sram"] = areads * wb * bits_read(t, a.vmem_sram) + awrites * wb * bits_write(t, a.vmem_sram);
  pc["activation"] = relus * t.cmp_j(a.weight_bits);
  pc["output"] = samples * kLutPerSample * t.lut.energy_j;
  e.cycles = ann_arch_cycles(p, spn, a);
  pc["controller"] = tile_ops * t.rf_read_j(32);  // one instruction per (sample batch, column tile)
  e.per_layer.clear();
  sum_up(e, ann_arch_area(a, t).total_mm2 * 1e-6 * t.leakage_w_per_m2, static_cast<double>(a.clock_hz));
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
  j["energy_j"] = {{"snn_arch", sj}, {"ann_arch", aj},
                   {"ratio_ann_over_snn", se.total_j > 0 ? ae.total_j / se.total_j : 0.0}};
  j["area_mm2"] = {{"snn", snn_arch_area(snn, st).to_json()}, {"ann", ann_arch_area(ann, at).to_json()}};
  return j;
}

}  // namespace spikenerf::sim
