#include "sim/common/dataflow_model.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>

namespace spikenerf::sim {

using nlohmann::json;

void SpikeTrace::reset(const isa::Network& net, int n_samples, uint32_t t_max) {
  n_samples_ = n_samples;
  t_max_ = t_max;
  words_ = t_max / 64 + 1;
  const size_t L = net.layers.size(), P = static_cast<size_t>(n_samples);
  rows_.assign(L, 0);
  bits_.resize(L);
  ran_.resize(L);
  for (size_t l = 0; l < L; ++l) {
    for (const auto& s : net.layers[l].src) rows_[l] += s.n;
    bits_[l].assign(P * rows_[l] * words_, 0);
    ran_[l].assign(P * words_, 0);
  }
  boundaries_.clear();
}

DataflowTally::DataflowTally(const isa::Program& p, DataflowGrid g) : prog_(&p), grid_(std::move(g)) {
  for (uint32_t w : grid_.windows)
    if (w == 0) fail("dataflow model: a time window must be ≥ 1");
  for (uint32_t b : grid_.batches)
    if (b == 0) fail("dataflow model: a sample batch must be ≥ 1");
  if (grid_.parallel_steps == 0) fail("dataflow model: parallel steps must be ≥ 1");
  if (grid_.update_units == 0) fail("dataflow model: update units must be ≥ 1");
  nets_.resize(p.nets.size());
  for (size_t k = 0; k < p.nets.size(); ++k) {
    nets_[k].resize(p.nets[k].layers.size());
    for (auto& l : nets_[k])
      l.unique_rows = l.batch_windows = l.sample_windows = l.row_groups = l.sample_groups = l.update_groups =
          std::vector<uint64_t>(grid_.size(), 0);
  }
}

namespace {
// Window id of every step 0..t_max for window W: windows start at t = 1 and after every ETS.
// With P < W: the id of the step's group of P slots within its window (the last one shorter).
std::vector<uint32_t> window_ids(const SpikeTrace& tr, uint32_t W, uint32_t P) {
  std::vector<uint32_t> id(tr.t_max() + 1, 0);
  uint32_t cur = 0, start = 1;
  for (uint32_t t = 1; t <= tr.t_max(); ++t) {
    const bool after_ets = std::find(tr.boundaries().begin(), tr.boundaries().end(), t - 1) != tr.boundaries().end();
    if (after_ets) start = t;
    if (t == 1 || after_ets || (t - start) % W % P == 0) ++cur;
    id[t] = cur;
  }
  return id;
}
// Distinct windows among the set bits.
uint64_t windows_hit(const uint64_t* bits, uint32_t words, const std::vector<uint32_t>& id) {
  uint64_t n = 0;
  uint32_t last = 0;
  for (uint32_t w = 0; w < words; ++w)
    for (uint64_t b = bits[w]; b; b &= b - 1) {
      const uint32_t t = w * 64 + static_cast<uint32_t>(__builtin_ctzll(b));
      const uint32_t i = t < id.size() ? id[t] : id.back();
      if (i != last) ++n, last = i;
    }
  return n;
}
uint64_t popcount(const uint64_t* bits, uint32_t words) {
  uint64_t n = 0;
  for (uint32_t w = 0; w < words; ++w) n += static_cast<uint64_t>(__builtin_popcountll(bits[w]));
  return n;
}
}  // namespace

void DataflowTally::add_packet(size_t net, const SpikeTrace& tr) {
  if (net >= nets_.size()) fail("dataflow model: network {} not in the program", net);
  const size_t L = nets_[net].size();
  const uint32_t words = tr.words();
  const int P = tr.n_samples();
  std::vector<LayerTally> add(L);
  std::vector<uint64_t> acc(words);
  for (size_t l = 0; l < L; ++l) {
    auto& a = add[l];
    a.unique_rows = a.batch_windows = a.sample_windows = a.row_groups = a.sample_groups = a.update_groups =
        std::vector<uint64_t>(grid_.size(), 0);
    const uint32_t rows = tr.rows(static_cast<uint32_t>(l));
    for (int p = 0; p < P; ++p) {
      a.layer_steps += popcount(tr.ran_bits(static_cast<uint32_t>(l), p), words);
      for (uint32_t r = 0; r < rows; ++r) a.spike_events += popcount(tr.row_bits(static_cast<uint32_t>(l), p, r), words);
    }
    // The OR over a batch is shared by every window length.
    std::vector<std::vector<uint32_t>> ids, gids;
    for (uint32_t W : grid_.windows) {
      ids.push_back(window_ids(tr, W, W));
      gids.push_back(window_ids(tr, W, std::min(W, grid_.parallel_steps)));
    }
    const size_t nb = grid_.batches.size();
    for (size_t wi = 0; wi < ids.size(); ++wi) {
      uint64_t sw = 0, sg = 0, rg = 0;
      for (int p = 0; p < P; ++p) {
        sw += windows_hit(tr.ran_bits(static_cast<uint32_t>(l), p), words, ids[wi]);
        sg += windows_hit(tr.ran_bits(static_cast<uint32_t>(l), p), words, gids[wi]);
        for (uint32_t r = 0; r < rows; ++r) rg += windows_hit(tr.row_bits(static_cast<uint32_t>(l), p, r), words, gids[wi]);
      }
      for (size_t bi = 0; bi < nb; ++bi) {
        a.sample_windows[wi * nb + bi] = sw;
        a.sample_groups[wi * nb + bi] = sg;
        a.row_groups[wi * nb + bi] = rg;
      }
    }
    for (size_t bi = 0; bi < nb; ++bi) {
      const int B = static_cast<int>(grid_.batches[bi]);
      for (int b0 = 0; b0 < P; b0 += B) {
        const int b1 = std::min(P, b0 + B);
        for (uint32_t r = 0; r <= rows; ++r) {  // r == rows: the layer's run steps
          std::fill(acc.begin(), acc.end(), 0);
          for (int p = b0; p < b1; ++p) {
            const uint64_t* x = r < rows ? tr.row_bits(static_cast<uint32_t>(l), p, r) : tr.ran_bits(static_cast<uint32_t>(l), p);
            for (uint32_t w = 0; w < words; ++w) acc[w] |= x[w];
          }
          for (size_t wi = 0; wi < ids.size(); ++wi) {
            const uint64_t n = windows_hit(acc.data(), words, ids[wi]);
            (r < rows ? a.unique_rows : a.batch_windows)[wi * nb + bi] += n;
            if (r == rows)
              a.update_groups[wi * nb + bi] += popcount(acc.data(), words) *
                                               ((static_cast<uint64_t>(b1 - b0) + grid_.update_units - 1) / grid_.update_units);
          }
        }
      }
    }
  }
  std::lock_guard<std::mutex> lk(mu_);
  ++packets_;
  t_max_ = std::max(t_max_, tr.t_max());
  for (size_t l = 0; l < L; ++l) {
    auto& d = nets_[net][l];
    d.layer_steps += add[l].layer_steps;
    d.spike_events += add[l].spike_events;
    for (size_t g = 0; g < grid_.size(); ++g) {
      d.unique_rows[g] += add[l].unique_rows[g];
      d.batch_windows[g] += add[l].batch_windows[g];
      d.sample_windows[g] += add[l].sample_windows[g];
      d.row_groups[g] += add[l].row_groups[g];
      d.sample_groups[g] += add[l].sample_groups[g];
      d.update_groups[g] += add[l].update_groups[g];
    }
  }
}

void DataflowTally::merge(const DataflowTally& o) {
  std::lock_guard<std::mutex> lk(mu_);
  packets_ += o.packets_;
  t_max_ = std::max(t_max_, o.t_max_);
  for (size_t k = 0; k < nets_.size() && k < o.nets_.size(); ++k)
    for (size_t l = 0; l < nets_[k].size() && l < o.nets_[k].size(); ++l) {
      auto& d = nets_[k][l];
      const auto& s = o.nets_[k][l];
      d.layer_steps += s.layer_steps;
      d.spike_events += s.spike_events;
      for (size_t g = 0; g < grid_.size(); ++g) {
        d.unique_rows[g] += s.unique_rows[g];
        d.batch_windows[g] += s.batch_windows[g];
        d.sample_windows[g] += s.sample_windows[g];
        d.row_groups[g] += s.row_groups[g];
        d.sample_groups[g] += s.sample_groups[g];
        d.update_groups[g] += s.update_groups[g];
      }
    }
}

namespace {
struct Timing {
  uint64_t wf = 1, vm = 1;
};
Timing timing(const arch::ArchSpec& a) {
  Timing t;
  t.wf = std::max<uint64_t>(1, (uint64_t{a.lanes_per_core} * a.weight_bits + a.weight_sram.row_bits() - 1) /
                                   a.weight_sram.row_bits());
  t.vm = a.vmem_sram.ports >= 2 ? 1 : 2;
  return t;
}
uint64_t chunks0(uint64_t n_out, const arch::ArchSpec& a) {
  const uint64_t n_c = (n_out + a.cores - 1) / a.cores;
  return (n_c + a.lanes_per_core - 1) / a.lanes_per_core;
}
}  // namespace

uint64_t dataflow_cycles(const DataflowTally& t, size_t g, Dataflow df, const Counters& c, const isa::Program& p,
                         const arch::ArchSpec& a) {
  const Timing tm = timing(a);
  uint64_t cyc = 0, instr = 0;
  for (size_t k = 0; k < p.nets.size() && k < t.layers().size(); ++k) {
    const auto& net = p.nets[k];
    for (size_t l = 0; l < net.layers.size(); ++l) {
      const LayerTally& x = t.layers()[k][l];
      const uint64_t ch = chunks0(net.layers[l].n_out, a);
      if (df == Dataflow::EVENT)
        cyc += ch * (x.layer_steps * (1 + tm.vm) + x.spike_events * tm.wf);
      else
        cyc += ch * (std::max(x.unique_rows[g] * tm.wf, x.row_groups[g]) + x.sample_groups[g] + x.update_groups[g]);
    }
    instr = std::max<uint64_t>(instr, uint64_t{t.t_max()} * (net.layers.size() + 2) + 4);
    cyc += c.sample_steps / std::max<size_t>(p.nets.size(), 1) * ((net.consts.n_inputs + a.encoder.lanes - 1) / a.encoder.lanes);
  }
  cyc += t.packets() * instr;
  cyc += (c.ets_stopped + c.ets_continued + a.ets.lanes - 1) / a.ets.lanes;
  return cyc;
}

SnnAccesses dataflow_accesses(const DataflowTally& t, size_t g, Dataflow df, const Counters& c, const isa::Program& p,
                              const arch::ArchSpec& a) {
  if (g >= t.grid().size()) fail("dataflow model: grid point {} of {}", g, t.grid().size());
  SnnAccesses x = snn_event_accesses(c, p, a);
  x.spike_buffer_steps = 1;  // the event order keeps one step (the program run may have windows)
  const uint32_t W = t.grid().windows[g / t.grid().batches.size()], B = t.grid().batches[g % t.grid().batches.size()];
  double wrd = 0, steps_n = 0, ac = 0, uniq = 0, bw = 0, sw = 0;
  double steps_c = 0, sw_c = 0;  // of them, signed IF neurons: their vmem word adds the net count
  for (size_t k = 0; k < p.nets.size() && k < t.layers().size(); ++k)
    for (size_t l = 0; l < p.nets[k].layers.size(); ++l) {
      const LayerTally& y = t.layers()[k][l];
      const double n = p.nets[k].layers[l].n_out;
      wrd += n * static_cast<double>(y.spike_events);
      ac += n * static_cast<double>(y.spike_events);
      steps_n += n * static_cast<double>(y.layer_steps);
      uniq += n * static_cast<double>(y.unique_rows[g]);
      bw += n * static_cast<double>(y.batch_windows[g]);
      sw += n * static_cast<double>(y.sample_windows[g]);
      if (p.nets[k].layers[l].sgn) {
        steps_c += n * static_cast<double>(y.layer_steps);
        sw_c += n * static_cast<double>(y.sample_windows[g]);
      }
    }
  x.psum = {};
  x.weight = {};
  x.vmem = {};
  if (df == Dataflow::EVENT) {
    x.weight_rd = wrd * a.weight_bits;
    x.vmem_rd = x.vmem_wr = steps_n * a.vmem_bits + steps_c * isa::kCountBits;
    x.bias_rd = steps_n * 32;
    x.psum.reads = x.psum.writes = ac;
    x.psum.bytes = 4;
  } else {
    x.weight_rd = uniq * a.weight_bits;
    x.weight.writes = uniq;  // the chunk word latched in its lane
    x.weight.reads = ac;     // every add reads it
    x.weight.bits = a.weight_bits;
    x.weight.bytes = (a.weight_bits + 7) / 8;
    // W·B psums per lane: each add reads and writes one; each neuron step reads it into the
    // membrane update and clears it.
    x.psum.reads = x.psum.writes = ac + steps_n;
    x.psum.bytes = uint64_t{W} * B * 4;
    // B membrane potentials (and the bias) per lane, read and written per neuron step.
    x.vmem.reads = 2 * steps_n;
    x.vmem.writes = steps_n;
    x.vmem.bits = a.vmem_bits;
    x.vmem.bytes = uint64_t{B} * 4 + 4;
    x.vmem_rd = x.vmem_wr = sw * a.vmem_bits + sw_c * isa::kCountBits;  // to and from the vmem SRAM once per window
    x.bias_rd = bw * 32;
  }
  const uint64_t cyc = dataflow_cycles(t, g, df, c, p, a);
  // Busy counts follow the estimate: measured ones scaled, else every unit busy throughout
  // (golden has no cycles), which leaves all logic powered (conservative).
  std::map<std::string, uint64_t> busy;
  if (c.cycles > 0) {
    for (const auto& [k, v] : c.busy)
      busy[k] = static_cast<uint64_t>(static_cast<double>(v) * static_cast<double>(cyc) / static_cast<double>(c.cycles));
  } else {
    for (uint32_t i = 0; i < a.cores; ++i) busy["core" + std::to_string(i)] = cyc;
    busy["encoder"] = busy["ets"] = cyc;
  }
  x.cycles = cyc;
  x.busy = busy;
  return x;
}

json dataflow_report(const DataflowTally& t, const Counters& c, const isa::Program& p, const arch::ArchSpec& snn,
                     const arch::EnergyTable& st, const arch::ArchSpec& ann, const arch::EnergyTable& at,
                     const std::vector<uint64_t>& spn) {
  json j;
  const ArchEnergy ae = ann_arch_energy(p, spn, ann, at);
  j["label"] = "analytic model (sim/common/dataflow_model): counts equal to SystemC's time_batched execution for batches within one hardware packet, cycles estimated (SystemC and the RTL execute time_batched cycle-equal to each other)";
  j["arch"] = snn.name;
  j["ann_arch"] = ann.name;
  j["ann_j"] = ae.total_j;
  j["ann_cycles"] = ae.cycles;
  j["clock_hz"] = snn.clock_hz;
  j["ann_clock_hz"] = ann.clock_hz;
  j["grid"] = {{"windows", t.grid().windows}, {"batches", t.grid().batches}, {"parallel_steps", t.grid().parallel_steps},
               {"update_units", t.grid().update_units}};
  j["packets"] = t.packets();
  const double samples = static_cast<double>(c.samples);
  const SnnBuffers bufs = snn_buffers(p, snn);
  const double ann_area = ann_arch_area(ann, at).total_mm2;
  j["ann_area_mm2"] = ann_area;
  auto point = [&](Dataflow df, size_t g) {
    SnnAccesses x = dataflow_accesses(t, g, df, c, p, snn);
    if (df == Dataflow::TIME_BATCHED)  // each sample keeps W steps of every layer's vectors
      x.spike_buffer_steps = t.grid().windows[g / t.grid().batches.size()];
    const ArchEnergy e = snn_price(x, p, snn, st);
    const ArchArea area = snn_run_area(x, p, snn, st);
    json r = e.to_json();
    r["lane_rf_area_mm2"] = area.per_component.at("lane_rf");
    r["area_mm2"] = area.total_mm2;
    r["spike_buffer_area_mm2"] = area.per_component.at("spike_buffer");
    r["snn_over_ann_area"] = ann_area > 0 ? area.total_mm2 / ann_area : 0.0;
    r["iso_area"] = iso_area(area.total_mm2, ann_area);
    r["ratio_ann_over_snn"] = e.total_j > 0 ? ae.total_j / e.total_j : 0.0;
    // Sensitivity of the point's ANN/SNN to the SRAM energy per bit (every SRAM of both scaled).
    for (const auto& [k, name] : {std::pair{0.5, "sram_half"}, std::pair{2.0, "sram_double"}}) {
      const double s_j = snn_price(x, p, snn, st, k).total_j, a_j = ann_arch_energy(p, spn, ann, at, k).total_j;
      r["sensitivity"][name] = {{"snn", s_j}, {"ann", a_j}, {"ratio_ann_over_snn", s_j > 0 ? a_j / s_j : 0.0}};
    }
    r["j_per_sample"] = samples > 0 ? e.total_j / samples : 0.0;
    r["weight_rd_bits"] = x.weight_rd;
    r["vmem_rd_bits"] = x.vmem_rd;
    std::string top;
    double top_j = -1;
    for (const auto& [k, v] : e.per_component)
      if (v > top_j) top = k, top_j = v;
    r["largest_term"] = top;
    r["largest_term_fraction"] = e.total_j > 0 ? top_j / e.total_j : 0.0;
    if (df == Dataflow::TIME_BATCHED) {
      const uint32_t W = t.grid().windows[g / t.grid().batches.size()], B = t.grid().batches[g % t.grid().batches.size()];
      r["window"] = W;
      r["batch"] = B;
      r["lane_rf_bytes"] = lane_rf_bytes(x);
      // Every sample of the packet keeps W steps of spike vectors per layer.
      r["spike_buffer_bytes_needed"] = bufs.spike_bytes * W;
    }
    return r;
  };
  j["event"] = point(Dataflow::EVENT, 0);
  json pts = json::array();
  size_t best = 0;
  double best_j = 0;
  for (size_t g = 0; g < t.grid().size(); ++g) {
    pts.push_back(point(Dataflow::TIME_BATCHED, g));
    const double e = pts.back()["total"].get<double>();
    if (g == 0 || e < best_j) best = g, best_j = e;
  }
  j["time_batched"] = pts;
  j["best"] = pts.empty() ? json(nullptr) : pts[best];
  // The event model against the counters the backend measured (they must agree).
  uint64_t wr = 0, vr = 0;
  for (size_t k = 0; k < p.nets.size() && k < t.layers().size(); ++k)
    for (size_t l = 0; l < p.nets[k].layers.size(); ++l) {
      wr += uint64_t{p.nets[k].layers[l].n_out} * t.layers()[k][l].spike_events;
      vr += uint64_t{p.nets[k].layers[l].n_out} * t.layers()[k][l].layer_steps;
    }
  j["check"] = {{"model_weight_reads", wr}, {"counter_weight_reads", c.weight_reads}, {"model_vmem_reads", vr},
                {"counter_vmem_reads", c.vmem_reads}, {"equal", wr == c.weight_reads && vr == c.vmem_reads}};
  return j;
}

}  // namespace spikenerf::sim
