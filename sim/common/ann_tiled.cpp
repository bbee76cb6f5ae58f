#include "sim/common/ann_tiled.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>

namespace spikenerf::sim {

using nlohmann::json;

namespace {
uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }
}  // namespace

json AnnTiled::to_json() const {
  json l = json::array();
  for (const auto& x : layers)
    l.push_back({{"net", x.net}, {"layer", x.layer}, {"fan_in", x.fan_in}, {"n_out", x.n_out}, {"samples", x.samples},
                 {"batches", x.batches}, {"tiles", x.tiles}, {"beats", x.beats}, {"cycles", x.cycles}, {"macs", x.macs},
                 {"utilization", x.utilization}});
  return {{"cycles", cycles}, {"macs", macs}, {"tiles", tiles}, {"utilization", utilization},
          {"weight_rd_bits", weight_rd}, {"act_rd_bits", act_rd}, {"act_wr_bits", act_wr}, {"layers", l}};
}

// Per layer of fan_in F, n_out N and S samples on an R × C array: ceil(S/R) sample batches ×
// ceil(N/C) column tiles; a tile streams its F inputs at `beats` cycles each, where beats is
// the larger of the weight SRAM's and the activation SRAM's cycles to deliver one array column
// (C weights) and one array row (R activations); tiles follow each other without a bubble and
// the layer pays one fill/drain of R + C − 2 cycles (the next layer needs its outputs). Each
// weight is read once per sample batch (reuse over R samples), each activation once per column
// tile (reuse over C outputs), each output written once.
AnnTiled ann_tiled(const isa::Program& p, const std::vector<uint64_t>& spn, const arch::ArchSpec& a) {
  if (a.kind != arch::Kind::ANN || !a.mac_array) fail("ann_tiled: arch {} is not an ANN (mac_array) spec", a.name);
  const uint64_t R = a.mac_array->rows, C = a.mac_array->cols;
  const uint32_t wb = a.weight_bits;
  const uint32_t beats = static_cast<uint32_t>(std::max<uint64_t>(
      {1, ceil_div(C * wb, a.weight_sram.row_bits()), ceil_div(R * wb, a.vmem_sram.row_bits())}));
  AnnTiled r;
  for (size_t k = 0; k < p.nets.size() && k < spn.size(); ++k) {
    const uint64_t S = spn[k];
    r.samples += static_cast<double>(S);
    if (S == 0) continue;
    for (size_t l = 0; l < p.nets[k].layers.size(); ++l) {
      const auto& d = p.nets[k].layers[l];
      AnnLayerTiles t;
      t.net = static_cast<uint32_t>(k), t.layer = static_cast<uint32_t>(l);
      t.fan_in = d.fan_in(), t.n_out = d.n_out, t.samples = S;
      t.batches = ceil_div(S, R), t.tiles = ceil_div(d.n_out, C), t.beats = beats;
      t.cycles = t.batches * t.tiles * t.fan_in * beats + (R + C - 2);
      t.macs = S * t.fan_in * d.n_out;
      t.utilization = static_cast<double>(t.macs) / (static_cast<double>(t.cycles) * static_cast<double>(R * C));
      r.cycles += t.cycles, r.macs += t.macs, r.tiles += t.batches * t.tiles;
      r.weight_rd += static_cast<double>(t.batches * t.fan_in * d.n_out) * wb;
      r.act_rd += static_cast<double>(S * t.fan_in * t.tiles) * wb;
      r.act_wr += static_cast<double>(S * d.n_out) * wb;
      if (d.kind == isa::LayerKind::IF) r.relus += static_cast<double>(S * d.n_out);
      r.layers.push_back(t);
    }
  }
  r.pipe_reg_writes = 2.0 * static_cast<double>(r.macs);
  r.acc_reads = r.acc_writes = static_cast<double>(r.macs);
  r.utilization = r.cycles ? static_cast<double>(r.macs) / (static_cast<double>(r.cycles) * static_cast<double>(R * C)) : 0;
  return r;
}

}  // namespace spikenerf::sim
