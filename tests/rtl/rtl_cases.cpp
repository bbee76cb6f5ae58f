#include "tests/rtl/rtl_cases.hpp"

#include "compiler/isa/random_program.hpp"
#include "rtl/tb/rtl_backend.hpp"
#include "sim/golden/golden_backend.hpp"
#include "sim/systemc/systemc_backend.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <random>

namespace spikenerf::test {

arch::ArchSpec random_arch(uint64_t seed) {
  const rtl::RtlLimits L = rtl::rtl_limits();
  std::mt19937_64 g(seed * 0x9E3779B97F4A7C15ull + 17);
  const auto uni = [&](uint32_t lo, uint32_t hi) { return lo + static_cast<uint32_t>(g() % (hi - lo + 1)); };
  arch::ArchSpec a = arch::load_arch_named(L.arch);
  a.name = fmt::format("random{}", seed);
  a.cores = uni(1, static_cast<uint32_t>(L.cores));
  a.lanes_per_core = uni(1, static_cast<uint32_t>(L.lanes));
  a.encoder.lanes = uni(1, static_cast<uint32_t>(L.enc_lanes));
  a.ets.lanes = uni(1, static_cast<uint32_t>(L.ets_lanes));
  // wf = ceil(N * 16 / (width * banks)) in 1..4.
  const uint32_t wf = uni(1, 4);
  a.weight_sram.banks = uni(1, 2);
  a.weight_sram.width_bits = std::max<uint32_t>(1, (a.lanes_per_core * a.weight_bits + wf * a.weight_sram.banks - 1) /
                                                       (wf * a.weight_sram.banks));
  a.vmem_sram.ports = uni(1, 2);
  // vmem banking and width (one to four banks, one to eight potentials per row).
  a.vmem_sram.banks = uni(1, 4);
  a.vmem_sram.width_bits = a.vmem_bits * uni(1, 8);
  a.weight_sram.ports = uni(1, 2);
  // Within the FIFO ring of both models (the windowed model's is larger, rtl/CMakeLists.txt).
  a.spike_fifo.depth = uni(a.lanes_per_core, static_cast<uint32_t>(rtl::rtl_limits(rtl::RtlModel::EVENT).fifo_ring));
  const arch::Topology topo[3] = {arch::Topology::CROSSBAR, arch::Topology::RING, arch::Topology::MESH};
  a.router.topology = topo[uni(0, 2)];
  a.router.hop_cycles = uni(1, 2);
  // Half the cases have a packet memory of 6..12 samples, so batches of up to 4 rays of 6
  // samples often run as several hardware packets (docs/architecture.md, "Packets").
  a.packet.samples = g() % 2 ? uni(6, 12) : static_cast<uint32_t>(L.max_samples);
  return a;
}

namespace {

std::string summary(const arch::ArchSpec& a) {
  return fmt::format("C={} N={} E={} L={} W={}x{} wports={} V={}x{} vports={} D={} {} hop={} packet={}", a.cores,
                     a.lanes_per_core, a.encoder.lanes, a.ets.lanes, a.weight_sram.width_bits, a.weight_sram.banks,
                     a.weight_sram.ports, a.vmem_sram.width_bits, a.vmem_sram.banks, a.vmem_sram.ports,
                     a.spike_fifo.depth, arch::to_string(a.router.topology), a.router.hop_cycles, a.packet.samples);
}

void cmp(std::string& out, const char* what, uint64_t a, uint64_t b) {
  if (a != b) out += fmt::format(" {}: {} vs {};", what, a, b);
}

}  // namespace

std::string diff_functional_counters(const sim::Counters& g, const sim::Counters& o, bool per_packet) {
  std::string d;
  cmp(d, "samples", g.samples, o.samples);
  cmp(d, "sample_steps", g.sample_steps, o.sample_steps);
  cmp(d, "input_spikes", g.input_spikes, o.input_spikes);
  cmp(d, "spikes", g.spikes, o.spikes);
  cmp(d, "ac", g.ac, o.ac);
  cmp(d, "bias_add", g.bias_add, o.bias_add);
  cmp(d, "saturations", g.saturations, o.saturations);
  cmp(d, "ets_stopped", g.ets_stopped, o.ets_stopped);
  cmp(d, "ets_continued", g.ets_continued, o.ets_continued);
  if (per_packet) {
    cmp(d, "weight_reads", g.weight_reads, o.weight_reads);
    cmp(d, "vmem_reads", g.vmem_reads, o.vmem_reads);
    cmp(d, "vmem_writes", g.vmem_writes, o.vmem_writes);
    if (g.reuse != o.reuse) {
      d += " reuse:";
      for (const auto& [k, v] : g.reuse) {
        const auto it = o.reuse.find(k);
        cmp(d, k.c_str(), v, it == o.reuse.end() ? ~uint64_t{0} : it->second);
      }
      if (g.reuse.size() != o.reuse.size()) d += " reuse keys differ;";
    }
  }
  cmp(d, "rng_calls", g.rng_calls, o.rng_calls);
  if (g.spikes_per_layer != o.spikes_per_layer) d += " spikes_per_layer differ;";
  if (g.ac_per_layer != o.ac_per_layer) d += " ac_per_layer differ;";
  return d;
}

std::string diff_timing_counters(const sim::Counters& s, const sim::Counters& r) {
  std::string d;
  cmp(d, "cycles", s.cycles, r.cycles);
  for (const auto& [k, v] : s.stalls) {
    const auto it = r.stalls.find(k);
    cmp(d, ("stall " + k).c_str(), v, it == r.stalls.end() ? ~uint64_t{0} : it->second);
  }
  for (const auto& [k, v] : s.busy) {
    const auto it = r.busy.find(k);
    cmp(d, ("busy " + k).c_str(), v, it == r.busy.end() ? ~uint64_t{0} : it->second);
  }
  if (s.stalls.size() != r.stalls.size()) d += " stall keys differ;";
  if (s.busy.size() != r.busy.size()) d += " busy keys differ;";
  return d;
}

void compare_backends(const isa::Program& prog, const arch::ArchSpec& a, const sim::FixedBatch& fb, bool with_systemc,
                      CaseResult& res) {
  sim::GoldenBackend golden(prog);
  const sim::GoldenCore* core = nullptr;
  const sim::BackendResult gr = golden.run_fixed(fb, &core);
  rtl::RtlOptions ro;
  ro.check_arch_hash = false;
  rtl::RtlBackend rtl(prog, a, ro);
  const sim::BackendResult rr = rtl.run_fixed(fb);
  res.rtl_cycles = rr.counters.cycles;
  res.rtl_model = rtl.model();
  res.has_signed = isa::uses_signed(prog);
  // kSystemcRunsSigned (rtl_cases.hpp): the one switch for systemc on signed programs.
  if (res.has_signed && !kSystemcRunsSigned && with_systemc) {
    with_systemc = false;
    res.systemc_skipped = true;
  }
  // Signed IF layers: golden's -1 spikes, and (one hardware packet: rtl's state is the last
  // packet's) every neuron's v and net count against golden's.
  const isa::Network& gnet = prog.nets[static_cast<size_t>(fb.net)];
  const bool one_hw_packet = fb.n_samples() <= static_cast<int>(a.packet.samples);
  for (uint32_t l = 0; l < gnet.layers.size(); ++l) {
    if (!gnet.layers[l].sgn) continue;
    const auto& st = core->state();
    uint64_t net = 0;
    for (const uint16_t c : st.cnt[l]) net += c;
    res.neg_spikes += (gr.counters.spikes_per_layer[l] - net) / 2;
    if (!one_hw_packet) continue;
    const uint32_t n = gnet.layers[l].n_out;
    for (uint32_t q = 0; q < static_cast<uint32_t>(fb.n_samples()); ++q)
      for (uint32_t o = 0; o < n; ++o) {
        const int64_t v = rtl.state(l, o, q);
        const uint32_t c = rtl.count(l, o, q);
        if (v != st.v[l][q * n + o] || c != st.cnt[l][q * n + o]) {
          res.mismatches.push_back(fmt::format("signed layer {} neuron {} sample {}: golden v {} c {}, rtl v {} c {}", l,
                                               o, q, st.v[l][q * n + o], st.cnt[l][q * n + o], v, c));
          q = static_cast<uint32_t>(fb.n_samples());  // one line per layer
          break;
        }
      }
  }

  for (size_t i = 0; i < gr.raw.size(); ++i)
    if (i >= rr.raw.size() || gr.raw[i] != rr.raw[i]) {
      res.mismatches.push_back(fmt::format("raw[{}] (sample {}, output {}): golden {} rtl {}", i, i / 4, i % 4,
                                           gr.raw[i], i < rr.raw.size() ? rr.raw[i] : 0));
      break;
    }
  if (gr.t_actual != rr.t_actual) res.mismatches.push_back("t_act differs");
  if (gr.values != rr.values) res.mismatches.push_back("decoded values differ");
  // The reuse counts of a time_batched program are per hardware packet; golden takes the batch
  // as one packet (docs/architecture.md, "Dataflows").
  const bool tb = !gr.counters.reuse.empty() || !rr.counters.reuse.empty();
  const bool one_packet = fb.n_samples() <= static_cast<int>(a.packet.samples);
  const std::string fc = diff_functional_counters(gr.counters, rr.counters, !tb || one_packet);
  if (!fc.empty()) res.mismatches.push_back("counters (golden vs rtl):" + fc);

  if (with_systemc) {
    sim::SystemcOptions so;
    so.check_arch_hash = false;
    sim::SystemcBackend sc(prog, a, so);
    const sim::BackendResult sr = sc.run_fixed(fb);
    res.systemc_cycles = sr.counters.cycles;
    if (sr.raw != gr.raw) res.mismatches.push_back("systemc raw differs from golden");
    if (sr.t_actual != gr.t_actual) res.mismatches.push_back("systemc t_act differs from golden");
    if (sr.values != gr.values) res.mismatches.push_back("systemc decoded values differ from golden");
    const std::string sfc = diff_functional_counters(gr.counters, sr.counters, !tb || one_packet);
    if (!sfc.empty()) res.mismatches.push_back("counters (golden vs systemc):" + sfc);
    const std::string rfc = diff_functional_counters(sr.counters, rr.counters);
    if (!rfc.empty()) res.mismatches.push_back("counters (systemc vs rtl):" + rfc);
    const std::string tc = diff_timing_counters(sr.counters, rr.counters);
    if (!tc.empty()) res.mismatches.push_back("timing (systemc vs rtl):" + tc);
  }
}

namespace {

CaseResult run_scheduled(uint64_t seed, bool with_systemc, bool windowed, bool event_only, double signed_if) {
  CaseResult res;
  res.seed = seed;
  std::mt19937_64 g(seed ^ 0xA5A5A5A5u);
  isa::RandomProgramOptions po;
  po.max_width = 40;
  // Windowed cases: T up to 20, so a phase can fill a window of more than 8 steps (the slot's
  // fourth bit of a spike id, docs/architecture.md "time_batched in RTL").
  po.max_T = windowed ? 20 : 10;
  po.signed_if = signed_if;
  isa::Program prog = isa::random_program(seed, po);
  uint32_t window = 1, batch = 1;
  if (windowed) {
    // W up to the windowed model's slots, B up to its samples per batch, W · B within its
    // psum file (a larger W is cut to fit B).
    const rtl::RtlLimits WL = rtl::rtl_limits(rtl::RtlModel::WINDOWED);
    std::mt19937_64 gs(seed * 0x2545F4914F6CDD1Dull);
    isa::LoopSchedule s = isa::random_schedule(gs, prog, static_cast<uint32_t>(WL.max_window),
                                               static_cast<uint32_t>(WL.max_batch));
    s.window = std::min(s.window, static_cast<uint32_t>(WL.max_psum) / s.batch);
    const uint32_t T = prog.meta.at("T").get<uint32_t>(), t_temp = prog.meta.at("t_temp").get<uint32_t>();
    res.steps = std::min(s.window, std::max(t_temp, T - t_temp));
    const size_t L = prog.nets[0].layers.size();
    if (event_only) {
      for (const auto& n : prog.nets)
        if (n.layers.size() != L) {  // one schedule names one order per layer for every net
          res.windowed = "skipped (nets of different depths)";
          return res;
        }
      s.order.assign(L, isa::LoopOrder::EVENT);
    }
    std::string orders;
    for (size_t l = 0; l < L; ++l) {
      const bool t = s.order.empty() || s.order[l] == isa::LoopOrder::TIME_BATCHED;
      res.time_batched |= t;
      orders += t ? 't' : 'e';
    }
    window = s.window, batch = s.batch;
    res.windowed = fmt::format("W={} B={} orders={}", s.window, s.batch, orders);
    prog = isa::reschedule(prog, s);
  }
  arch::ArchSpec a = random_arch(seed);
  if (windowed && !event_only) {
    // Parallel steps (docs/architecture.md, "Parallel steps"): two thirds of the cases draw P in
    // 2..W and Pu in 1..min(B, the windowed model's units, FIFO ring / lanes), from their own
    // generator (the cases of P = 1 are those of before).
    std::mt19937_64 gp(seed);
    const rtl::RtlLimits L = rtl::rtl_limits(rtl::RtlModel::WINDOWED);
    const uint32_t pu_max = std::min({batch, static_cast<uint32_t>(L.max_update_units),
                                      static_cast<uint32_t>(L.fifo_ring) / a.lanes_per_core});
    const uint32_t par = window > 1 && gp() % 3 ? 2 + static_cast<uint32_t>(gp() % (window - 1)) : 1;
    const uint32_t upd = par > 1 && pu_max > 1 ? 1 + static_cast<uint32_t>(gp() % pu_max) : 1;
    if (par > 1) {
      a.dataflow = arch::Dataflow::TIME_BATCHED;
      a.time_batch = {window, batch, window * batch, uint64_t{1} << 20, par, upd};
      a.spike_fifo.depth = std::max(a.spike_fifo.depth, a.lanes_per_core * upd);
      res.parallel_steps = par, res.update_units = upd;
      res.windowed += fmt::format(" P={} Pu={}", par, upd);
    }
  }
  res.arch = summary(a);
  const int net = static_cast<int>(g() % prog.nets.size());
  const int rays = 1 + static_cast<int>(g() % 4);
  const int spr = 1 + static_cast<int>(g() % 6);
  const sim::FixedBatch fb = sim::quantize_inputs(sim::random_batch(seed, prog, net, rays, spr), prog);
  res.samples = static_cast<size_t>(fb.n_samples());
  if (windowed) res.batch_samples = std::min<uint32_t>({batch, a.packet.samples, static_cast<uint32_t>(fb.n_samples())});

  compare_backends(prog, a, fb, with_systemc, res);
  return res;
}

}  // namespace

CaseResult run_case(uint64_t seed, bool with_systemc, double signed_if) {
  return run_scheduled(seed, with_systemc, false, false, signed_if);
}

CaseResult run_windowed_case(uint64_t seed, bool event_only, double signed_if) {
  return run_scheduled(seed, true, true, event_only, signed_if);
}

}  // namespace spikenerf::test
