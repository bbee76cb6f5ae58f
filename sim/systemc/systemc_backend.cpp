#include "sim/systemc/systemc_backend.hpp"

#include "compiler/isa/program_io.hpp"
#include "sim/common/decode_output.hpp"
#include "sim/common/packets.hpp"
#include "sim/systemc/snpu_top.hpp"
#include "workloads/io/error.hpp"

#include <fmt/format.h>

#include <mutex>

// libsystemc's own main() calls sc_main; this process has its own main and never calls it,
// but the shared library needs the symbol to link.
int sc_main(int, char*[]) { return 0; }

namespace spikenerf::sim {

SystemcBackend::SystemcBackend(const isa::Program& p, const arch::ArchSpec& a, SystemcOptions o)
    : prog_(p), arch_(a), opt_(std::move(o)) {
  isa::validate_program(prog_, "systemc");
  if (arch_.kind != arch::Kind::SNN) fail("systemc: arch {}: kind must be snn, not ann", arch_.name);
  if (arch_.cores > sc::kMaxCores)
    fail("systemc: arch {}: cores: {} exceeds the {} cores the model elaborates", arch_.name, arch_.cores,
         sc::kMaxCores);
  if (opt_.check_arch_hash && prog_.arch_hash != arch::arch_hash(arch_))
    fail("systemc: program was compiled for arch hash {:#018x}, but arch {} has hash {:#018x}", prog_.arch_hash,
         arch_.name, arch::arch_hash(arch_));
  for (size_t k = 0; k < prog_.nets.size(); ++k) {
    const auto& c = prog_.nets[k].consts;
    if (c.weight_bits > arch_.weight_bits || c.vmem_bits > arch_.vmem_bits)
      fail("systemc: net {}: program needs weight_bits {} / vmem_bits {}, arch {} has {} / {}", k, c.weight_bits,
           c.vmem_bits, arch_.name, arch_.weight_bits, arch_.vmem_bits);
  }
  sc::snpu_top(opt_.vcd);
}

BackendResult SystemcBackend::run(const SampleBatch& batch) { return run_fixed(quantize_inputs(batch, prog_)); }

BackendResult SystemcBackend::run_fixed(const FixedBatch& b) {
  if (b.net < 0 || static_cast<size_t>(b.net) >= prog_.nets.size())
    fail("systemc: batch net {} but the program has {} network(s)", b.net, prog_.nets.size());
  const isa::Network& net = prog_.nets[static_cast<size_t>(b.net)];
  const size_t P = static_cast<size_t>(b.n_samples());
  if (b.n_inputs != static_cast<int>(net.consts.n_inputs))
    fail("systemc: batch has {} inputs per sample, network expects {}", b.n_inputs, net.consts.n_inputs);
  if (b.in.size() != P * net.consts.n_inputs || b.delta.size() != P || b.sample_id.size() != P)
    fail("systemc: fixed batch field sizes do not match {} samples", P);
  if (P == 0) return BackendResult{};
  return run_packets(b, arch_, "systemc", [this](const FixedBatch& x) { return run_packet(x); });
}

BackendResult SystemcBackend::run_packet(const FixedBatch& b) {
  const isa::Network& net = prog_.nets[static_cast<size_t>(b.net)];
  const size_t P = static_cast<size_t>(b.n_samples());
  BackendResult r;
  r.n_outputs = 4;

  // One elaborated SNPU per process: runs from several threads (the renderer's) take turns.
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  sc::SnpuTop& top = sc::snpu_top();
  sc::Snpu& m = top.m;
  m.cfg.net = &net;
  m.cfg.arch = &arch_;
  m.cfg.batch = &b;
  m.cfg.tm = sc::make_timing(arch_);
  m.cfg.skip_idle = opt_.skip_idle;
  m.cfg.run_id = top.run_seq.read() + 1;
  const isa::OutputRef o = isa::output_ref(prog_, static_cast<size_t>(b.net));
  const uint32_t lay[4] = {o.sigma_layer, o.rgb_layer, o.rgb_layer, o.rgb_layer};
  const uint32_t neu[4] = {o.sigma_neuron, o.rgb_neuron, o.rgb_neuron + 1, o.rgb_neuron + 2};
  for (int k = 0; k < 4; ++k) m.out_layer[k] = lay[k], m.out_neuron[k] = neu[k];
  m.st.clear(net, b.n_samples(), sc::window_slots(net));  // the memories come up in the CLR state
  m.ctrl_stats = m.enc_stats = m.ets_stats = m.dma_stats = Counters{};
  for (auto& c : m.core_stats) c = Counters{};
  m.units = sc::UnitStats{};
  m.cycles = 0;
  m.halted = false;
  m.error.clear();

  top.run_seq.write(m.cfg.run_id);
  // Watchdog: a run that makes no progress for 2^24 cycles is a model bug, not a long run.
  while (!m.halted) {
    const uint64_t before = m.progress;
    sc_core::sc_start(sc_core::sc_time(double(1 << 24), sc_core::SC_NS));
    if (!m.halted && m.progress == before) fail("systemc: no progress for 2^24 cycles at pc {} (t {})", m.where_pc, m.where_t);
  }
  if (!m.error.empty()) fail("{}", m.error);

  Counters& c = r.counters;
  c.samples = P;
  c.spikes_per_layer.assign(net.layers.size(), 0);
  c.ac_per_layer.assign(net.layers.size(), 0);
  c.add(m.enc_stats);
  c.add(m.ets_stats);
  for (uint32_t k = 0; k < arch_.cores; ++k) c.add(m.core_stats[k]);
  c.cycles = m.cycles;
  const sc::UnitStats& u = m.units;
  c.stalls = {{"weight_fetch", u.weight_fetch}, {"bank_conflict", u.bank_conflict}, {"fifo_full", u.fifo_full},
              {"spike_drain", u.spike_drain}, {"ets_wait", u.ets_wait}};
  c.busy = {{"controller", u.controller}, {"encoder", u.encoder}, {"router", u.router},
            {"ets", u.ets}, {"dma", u.dma}};
  for (uint32_t k = 0; k < arch_.cores; ++k) c.busy[fmt::format("core{}", k)] = u.core[k];

  r.values.resize(P * 4);
  r.raw.resize(P * 4);
  r.t_actual = m.out_t;
  for (size_t p = 0; p < P; ++p)
    for (int k = 0; k < 4; ++k) {
      const num::Acc a = m.out_acc[p * 4 + static_cast<size_t>(k)];
      r.raw[p * 4 + static_cast<size_t>(k)] = a;
      r.values[p * 4 + static_cast<size_t>(k)] = decode_output(a, m.out_t[p], net.layers[lay[k]].thr_exp);
    }
  return r;
}

}  // namespace spikenerf::sim
