#include "rtl/tb/rtl_backend.hpp"

#include "rtl/tb/verilated_model.hpp"

#include "compiler/isa/program_io.hpp"
#include "sim/common/decode_output.hpp"
#include "sim/common/packets.hpp"
#include "workloads/io/error.hpp"

#include "Vsnpu_event.h"
#include "Vsnpu_top.h"
#include "snpu_params.h"
#include "verilated_cov.h"
#if VM_TRACE_FST
#include "verilated_fst_c.h"
#endif

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>

namespace spikenerf::rtl {

namespace {

// Host port address spaces and register indices: the localparams of rtl/src/snpu_pkg.sv.
enum : uint8_t { SpCode = 0, SpLayer = 1, SpCfg = 2, SpRate = 3, SpSample = 4, SpWeight = 5, SpBias = 6 };
enum : uint8_t { RdStatus = 0, RdCounter = 1, RdTact = 2, RdState = 3, RdActive = 4, RdLayerCnt = 5, RdCoreBusy = 6 };
enum : uint32_t {
  LdKind = 0, LdNout = 1, LdThr = 2, LdNc = 3, LdChunks = 4, LdWBase = 5, LdBBase = 6, LdVBase = 7,
  LdNsrc = 8, LdSeg = 9, LdFields = 32
};
enum : uint32_t {
  CfgSeed = 0, CfgCoding = 1, CfgTau = 2, CfgNin = 3, CfgVbits = 4, CfgRays = 5, CfgSpr = 6, CfgCores = 7,
  CfgLanes = 8, CfgEncLanes = 9, CfgWBits = 10, CfgVPorts = 11, CfgDepth = 12, CfgTopo = 13, CfgEtsLanes = 14,
  CfgWWidth = 15, CfgWBanks = 16, CfgHopRegs = 17, CfgPar = 18, CfgUpd = 19
};
enum : uint32_t {
  CntCycles = 0, CntSteps, CntInSpikes, CntSpikes, CntAc, CntBias, CntSat, CntEtsStop, CntEtsCont, CntWReads,
  CntVReads, CntVWrites, CntRng, CntStWf, CntStBank, CntStFifo, CntStDrain, CntStEts, CntBusyCtrl, CntBusyEnc,
  CntBusyRouter, CntBusyEts, CntBiasReads, CntWregR, CntWregW, CntPsum, CntVregR, CntVregW, CntNum
};

uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }
static_assert(static_cast<uint32_t>(arch::Topology::CROSSBAR) == 0 && static_cast<uint32_t>(arch::Topology::RING) == 1 &&
                  static_cast<uint32_t>(arch::Topology::MESH) == 2,
              "CfgTopo encodes the topology as snpu_router.sv decodes it");

uint32_t pack(uint32_t core, uint32_t lane, uint32_t local) { return core << 26 | lane << 20 | local; }

// Signed IF layers (snpu_neuron.sv): the count's place in the word (the descriptor's flag is
// the file's, isa::kDescSignedBit).
constexpr unsigned kCountLo = 32;
constexpr uint32_t kCountMask = isa::kCountMask;

std::atomic<int> g_instances{0};

// The host pins and entry points of one verilated snpu_top, so one harness drives either
// model (Vsnpu_top: windowed, Vsnpu_event: event; rtl/CMakeLists.txt).
class Machine {
 public:
  virtual ~Machine() = default;
  virtual void eval() = 0;
  virtual void final() = 0;
  virtual void enter() = 0;  // VerilatedModel::enter
  virtual VerilatedContext& context() = 0;
#if VM_TRACE_FST
  virtual void trace(VerilatedFstC* f) = 0;
#endif
  CData *clk = nullptr, *rst_n = nullptr, *we = nullptr, *sel = nullptr, *rsel = nullptr, *start = nullptr,
        *done = nullptr;
  IData *addr = nullptr, *raddr = nullptr;
  QData *data = nullptr, *rdata = nullptr;
};

template <typename M>
class MachineOf final : public Machine {
 public:
  explicit MachineOf(bool trace) : vm_("snpu", trace) {
    M& m = vm_.model();
    clk = &m.clk_i;
    rst_n = &m.rst_ni;
    we = &m.host_we_i;
    sel = &m.host_sel_i;
    addr = &m.host_addr_i;
    data = &m.host_data_i;
    rsel = &m.host_rsel_i;
    raddr = &m.host_raddr_i;
    rdata = &m.host_rdata_o;
    start = &m.start_i;
    done = &m.done_o;
  }
  void eval() override { vm_.model().eval(); }
  void final() override { vm_.model().final(); }
  void enter() override { vm_.enter(); }
  VerilatedContext& context() override { return vm_.context(); }
#if VM_TRACE_FST
  void trace(VerilatedFstC* f) override { vm_.model().trace(f, 99); }
#endif

 private:
  VerilatedModel<M> vm_;
};

// Where each layer lives in the per-lane banks (the host DMA's layout, docs/verification.md).
struct LayerLayout {
  uint32_t nc = 0, chunks0 = 0, wbase = 0, bbase = 0, vbase = 0;
};

// The configuration straps of an architecture (docs/architecture.md, "Cycle model contract"):
// which units are present and how the macros and the router are built. None is a cycle count:
// the cycles follow from the structure the straps select.
struct ArchRegs {
  uint32_t cores, lanes, enc, ets, depth;
  uint32_t par, upd;  // time_batch.parallel_steps, update_units (1 unless the dataflow is time_batched)
  uint32_t wbits, wwidth, wbanks, vports, topo, hop_regs;
};

ArchRegs arch_regs(const arch::ArchSpec& a) {
  ArchRegs r{};
  r.cores = a.cores;
  r.lanes = a.lanes_per_core;
  r.enc = a.encoder.lanes;
  r.ets = a.ets.lanes;
  r.depth = a.spike_fifo.depth;
  const bool tb = a.dataflow == arch::Dataflow::TIME_BATCHED;
  r.par = tb ? a.time_batch.parallel_steps : 1;
  r.upd = tb ? a.time_batch.update_units : 1;
  r.wbits = a.weight_bits;
  r.wwidth = a.weight_sram.width_bits;
  r.wbanks = a.weight_sram.banks;
  r.vports = a.vmem_sram.ports;
  r.topo = static_cast<uint32_t>(a.router.topology);
  r.hop_regs = a.router.hop_cycles;
  return r;
}

}  // namespace

const char* to_string(RtlModel m) { return m == RtlModel::EVENT ? "event" : "windowed"; }

RtlModel rtl_model_for(const isa::Program& p) {
  for (const isa::Network& n : p.nets)
    for (const isa::Instr& in : n.code)
      if (in.op == isa::Op::WIN) return RtlModel::WINDOWED;
  return RtlModel::EVENT;
}

RtlLimits rtl_limits(RtlModel m) {
  using namespace params;
  const bool ev = m == RtlModel::EVENT;
  return {kArch,
          kNCores,
          kNLanes,
          kELanes,
          kNEts,
          ev ? kEventMaxD : kMaxD,
          kMaxLinks,
          kMaxP,
          kMaxL,
          kMaxIn,
          kMaxN,
          kMaxCode,
          kWDepth,
          kBDepth,
          kVDepth,
          kCoverage,
          ev ? kEventWMax : kWMax,
          ev ? kEventSMax : kSMax,
          ev ? kEventBMax : kBMax,
          ev ? kEventPuMax : kPuMax};
}

struct RtlBackend::Impl {
  isa::Program prog;
  arch::ArchSpec arch;
  RtlOptions opt;
  ArchRegs regs{};
  RtlModel model = RtlModel::WINDOWED;
  // The model in its own context (rtl/tb/verilated_model.hpp); fst, declared after it, closes first.
  std::unique_ptr<Machine> hw;
  VerilatedContext* ctx = nullptr;
#if VM_TRACE_FST
  std::unique_ptr<VerilatedFstC> fst;
#endif
  uint64_t ticks = 0;
  std::vector<std::vector<LayerLayout>> layout;  // per net
  int loaded_net = -1;                           // whose code and descriptors are loaded
  int last_net = 0;

  // One clock cycle: falling then rising edge (no global main_time: the context keeps time).
  void tick() {
    *hw->clk = 0;
    hw->eval();
    dump();
    ctx->timeInc(1);
    *hw->clk = 1;
    hw->eval();
    dump();
    ctx->timeInc(1);
    ++ticks;
  }
  void dump() {
#if VM_TRACE_FST
    if (fst) fst->dump(ctx->time());
#endif
  }
  void reset() {
    *hw->rst_n = 0;
    *hw->we = 0;
    *hw->start = 0;
    tick();
    tick();
    *hw->rst_n = 1;
    tick();
  }
  void write(uint8_t sel, uint32_t addr, uint64_t data) {
    *hw->we = 1;
    *hw->sel = sel;
    *hw->addr = addr;
    *hw->data = data;
    tick();
    *hw->we = 0;
  }
  uint64_t read(uint8_t sel, uint32_t addr) {
    *hw->rsel = sel;
    *hw->raddr = addr;
    hw->eval();
    return *hw->rdata;
  }

  void check_fits() {
    const RtlLimits L = rtl_limits(model);
    const auto need = [&](const char* what, uint64_t v, uint64_t max) {
      if (v > max)
        fail("rtl: arch {}: {} = {} exceeds the verilated model's {} (rebuild with SPIKENERF_RTL_ARCH=<a larger spec>, "
             "now '{}')",
             arch.name, what, v, max, L.arch);
    };
    if (arch.kind != arch::Kind::SNN) fail("rtl: arch {}: kind must be snn, not ann", arch.name);
    // docs/architecture.md, "Parallel steps": P adders per lane (any P: a group is at most a
    // window), Pu <= PuMax neuron-update units per lane (the event model has one).
    // (A program without WIN runs no time_batched step: the event model ignores both.)
    if (model == RtlModel::WINDOWED && regs.upd > static_cast<uint64_t>(L.max_update_units))
      fail("rtl: arch {}: time_batch.update_units = {} exceeds the windowed verilated model's {} update units per lane",
           arch.name, regs.upd, L.max_update_units);
    need("cores", regs.cores, static_cast<uint64_t>(L.cores));
    need("lanes_per_core", regs.lanes, static_cast<uint64_t>(L.lanes));
    need("encoder.lanes", regs.enc, static_cast<uint64_t>(L.enc_lanes));
    need("ets.lanes", regs.ets, static_cast<uint64_t>(L.ets_lanes));
    need("spike_fifo.depth", regs.depth, static_cast<uint64_t>(L.fifo_ring));
    need("packet.samples", arch.packet.samples, static_cast<uint64_t>(L.max_samples));
    uint64_t links = 0;  // the longest router path, in link registers
    for (uint32_t c = 0; c < regs.cores; ++c)
      links = std::max<uint64_t>(links, uint64_t{regs.hop_regs} * arch::broadcast_hops_from(arch.router.topology,
                                                                                                regs.cores, c));
    need("router path (hop_cycles x hops)", links, static_cast<uint64_t>(L.max_links));
    need("router.hop_cycles", regs.hop_regs, 15);
    need("weight_bits", regs.wbits, 16);
    need("weight_sram.width_bits x banks", uint64_t{regs.wwidth} * regs.wbanks, 32768);
    need("vmem_sram.ports", regs.vports, 3);
    need("cores (router straps)", regs.cores, 127);
    if (regs.depth < regs.lanes)
      fail("rtl: arch {}: spike_fifo.depth {} < lanes_per_core {}", arch.name, regs.depth, regs.lanes);
    for (size_t k = 0; k < prog.nets.size(); ++k) {
      const isa::Network& n = prog.nets[k];
      const auto nneed = [&](const char* what, uint64_t v, uint64_t max) {
        if (v > max) fail("rtl: net {}: {} = {} exceeds the verilated model's {}", k, what, v, max);
      };
      nneed("layers", n.layers.size(), static_cast<uint64_t>(L.max_layers));
      nneed("n_inputs", n.consts.n_inputs, static_cast<uint64_t>(L.max_inputs));
      nneed("code words", n.code.size(), static_cast<uint64_t>(L.max_code));
      for (size_t l = 0; l < n.layers.size(); ++l) {
        nneed("layer n_out", n.layers[l].n_out, static_cast<uint64_t>(L.max_width));
        nneed("layer thr_exp", n.layers[l].thr_exp, 63);
      }
      // Windows (docs/architecture.md, "time_batched in RTL"): W slots of the spike buffer; a
      // time_batched batch of S <= min(B, packet.samples) samples keeps S membranes (max_batch)
      // and W·S psums (max_psum) per lane.
      for (size_t i = 0; i < n.code.size(); ++i) {
        const isa::Instr& in = n.code[i];
        if (in.op != isa::Op::WIN) continue;
        if (model == RtlModel::EVENT)  // only a wrong rtl_model_for gets here
          fail("rtl: net {}: WIN (code word {}) on the event model, which has no windows", k, i);
        nneed(fmt::format("WIN window (code word {})", i).c_str(), in.a, static_cast<uint64_t>(L.max_window));
        const uint64_t S = std::min<uint64_t>(in.b, arch.packet.samples);
        nneed(fmt::format("WIN batch min(B, packet.samples) (code word {})", i).c_str(), S,
              static_cast<uint64_t>(L.max_batch));
        nneed(fmt::format("WIN window x min(B, packet.samples) (code word {})", i).c_str(), uint64_t{in.a} * S,
              static_cast<uint64_t>(L.max_psum));
      }
      if (n.consts.weight_bits > arch.weight_bits || n.consts.vmem_bits > arch.vmem_bits)
        fail("rtl: net {}: program needs weight_bits {} / vmem_bits {}, arch {} has {} / {}", k, n.consts.weight_bits,
             n.consts.vmem_bits, arch.name, arch.weight_bits, arch.vmem_bits);
    }
  }

  // Weights and biases of every network go in once, each layer at its own per-lane base:
  // neuron o of a layer is core c = o / n_c, chunk k = j / N, lane j mod N (j = o - c n_c).
  void load_parameters() {
    const RtlLimits L = rtl_limits();
    uint64_t wcur = 0, bcur = 0;
    layout.assign(prog.nets.size(), {});
    for (size_t k = 0; k < prog.nets.size(); ++k) {
      const isa::Network& n = prog.nets[k];
      for (const auto& d : n.layers) {
        LayerLayout ll;
        ll.nc = static_cast<uint32_t>(ceil_div(d.n_out, regs.cores));
        ll.chunks0 = static_cast<uint32_t>(ceil_div(ll.nc, regs.lanes));
        uint32_t rows = 0;
        for (const auto& s : d.src) rows = std::max(rows, s.row + s.n);
        ll.wbase = static_cast<uint32_t>(wcur);
        ll.bbase = static_cast<uint32_t>(bcur);
        wcur += uint64_t{rows} * ll.chunks0;
        bcur += ll.chunks0;
        if (wcur > static_cast<uint64_t>(L.weight_depth) || bcur > static_cast<uint64_t>(L.bias_depth))
          fail("rtl: net {}: weights need {} and biases {} words per lane bank, the model has {} and {}", k, wcur,
               bcur, L.weight_depth, L.bias_depth);
        for (uint32_t o = 0; o < d.n_out; ++o) {
          const uint32_t c = o / ll.nc, j = o - c * ll.nc, ch = j / regs.lanes, lane = j % regs.lanes;
          for (uint32_t r = 0; r < rows; ++r)
            write(SpWeight, pack(c, lane, ll.wbase + r * ll.chunks0 + ch),
                  static_cast<uint16_t>(n.weights[d.w_off + size_t{r} * d.n_out + o]));
          write(SpBias, pack(c, lane, ll.bbase + ch), static_cast<uint32_t>(n.biases[d.b_off + o]));
        }
        layout[k].push_back(ll);
      }
    }
  }

  void load_network(int k, uint32_t P, uint32_t rays, uint32_t spr) {
    const isa::Network& n = prog.nets[static_cast<size_t>(k)];
    if (loaded_net != k) {
      for (size_t i = 0; i < n.code.size(); ++i) write(SpCode, static_cast<uint32_t>(i), n.code[i].encode());
    }
    uint64_t vcur = 0;
    for (size_t l = 0; l < n.layers.size(); ++l) {
      LayerLayout& ll = layout[static_cast<size_t>(k)][l];
      ll.vbase = static_cast<uint32_t>(vcur);
      vcur += uint64_t{P} * ll.chunks0;
    }
    if (vcur > static_cast<uint64_t>(rtl_limits().vmem_depth))
      fail("rtl: net {}: {} samples need {} vmem words per lane bank, the model has {}", k, P, vcur,
           rtl_limits().vmem_depth);
    for (size_t l = 0; l < n.layers.size(); ++l) {
      const isa::LayerDesc& d = n.layers[l];
      const LayerLayout& ll = layout[static_cast<size_t>(k)][l];
      const uint32_t base = static_cast<uint32_t>(l) * LdFields;
      // LdKind is the file's descriptor word 0: kind, the signed flag in bit 8 (docs/isa.md).
      const uint32_t kind = static_cast<uint32_t>(d.kind) | (d.sgn ? isa::kDescSignedBit : 0u);
      const uint32_t f[] = {kind, d.n_out, d.thr_exp, ll.nc, ll.chunks0, ll.wbase, ll.bbase,
                            ll.vbase, static_cast<uint32_t>(d.src.size())};
      for (uint32_t i = 0; i < 9; ++i) write(SpLayer, base + i, f[i]);
      for (size_t s = 0; s < 4; ++s) {
        const isa::Segment g = s < d.src.size() ? d.src[s] : isa::Segment{};
        const uint32_t sf[] = {static_cast<uint32_t>(g.kind), g.layer, g.begin, g.n, g.row};
        for (uint32_t i = 0; i < 5; ++i) write(SpLayer, base + LdSeg + 5 * static_cast<uint32_t>(s) + i, sf[i]);
      }
    }
    const isa::Consts& c = n.consts;
    const std::pair<uint32_t, uint64_t> cfg[] = {
        {CfgSeed, c.seed},       {CfgCoding, static_cast<uint32_t>(c.coding)},
        {CfgTau, c.tau},         {CfgNin, c.n_inputs},
        {CfgVbits, c.vmem_bits}, {CfgRays, rays},
        {CfgSpr, spr},           {CfgCores, regs.cores},
        {CfgLanes, regs.lanes},  {CfgEncLanes, regs.enc},
        {CfgWBits, regs.wbits},  {CfgVPorts, regs.vports},
        {CfgDepth, regs.depth},  {CfgTopo, regs.topo},
        {CfgEtsLanes, regs.ets}, {CfgWWidth, regs.wwidth},
        {CfgWBanks, regs.wbanks}, {CfgHopRegs, regs.hop_regs},
        {CfgPar, regs.par},      {CfgUpd, regs.upd}};
    for (const auto& [a, v] : cfg) write(SpCfg, a, v);
    loaded_net = k;
  }

  // The vmem word of neuron o of layer l, sample p, as read (sign-extended from 48 bits).
  uint64_t word(int k, uint32_t l, uint32_t o, uint32_t p) {
    const LayerLayout& ll = layout[static_cast<size_t>(k)][l];
    const uint32_t c = o / ll.nc, j = o - c * ll.nc, ch = j / regs.lanes, lane = j % regs.lanes;
    return read(RdState, pack(c, lane, ll.vbase + p * ll.chunks0 + ch));
  }
  bool is_signed(int k, uint32_t l) const { return prog.nets[static_cast<size_t>(k)].layers.at(l).sgn; }
  // v of IF layers, acc of OUT layers, sign-extended; a signed IF layer's word is {c, v}
  // (v in bits 31:0, the count in 44:32; docs/architecture.md, "Signed IF layers").
  int64_t state(int k, uint32_t l, uint32_t o, uint32_t p) {
    const uint64_t w = word(k, l, o, p);
    if (is_signed(k, l)) return static_cast<int32_t>(static_cast<uint32_t>(w));
    return static_cast<int64_t>(w);
  }
  uint32_t count(int k, uint32_t l, uint32_t o, uint32_t p) {
    if (!is_signed(k, l)) return 0;
    return static_cast<uint32_t>(word(k, l, o, p) >> kCountLo) & kCountMask;
  }

  // One hardware packet (at most packet.samples samples): DMA in, run, DMA out.
  sim::BackendResult run_packet(const sim::FixedBatch& b) {
    sim::BackendResult r;
    r.n_outputs = 4;
    const int rays = b.n_rays;
    const isa::Network& net = prog.nets[static_cast<size_t>(b.net)];
    const uint32_t S = static_cast<uint32_t>(b.samples_per_ray);
    const uint32_t P = static_cast<uint32_t>(rays) * S;
    const uint32_t n_in = net.consts.n_inputs;
    load_network(b.net, P, static_cast<uint32_t>(rays), S);
    // busy.dma: the 32-bit words of the packet this host port actually moves, counted per
    // transfer (an input rate is one word; a sample word carries two, sample id and δ).
    uint64_t dma_words = 0;
    for (uint32_t p = 0; p < P; ++p) {
      for (uint32_t i = 0; i < n_in; ++i) {
        write(SpRate, p * static_cast<uint32_t>(params::kMaxIn) + i,
              static_cast<uint32_t>(b.in[p * n_in + i]));
        dma_words += 1;
      }
      write(SpSample, p, uint64_t{b.sample_id[p]} | uint64_t{b.delta[p]} << 32);
      dma_words += 2;
    }
    *hw->rsel = RdStatus;  // no state read while running: the vmem host port idles
    *hw->start = 1;
    tick();
    *hw->start = 0;
    // A validated program terminates; the bound turns a hardware hang into an error.
    const uint64_t limit = uint64_t{1} << 36;
    uint64_t n = 0;
    while (!*hw->done) {
      tick();
      if (++n > limit) fail("rtl: no HALT after {} cycles (net {}, {} samples)", limit, b.net, P);
    }

    sim::Counters c;
    const auto cnt = [&](uint32_t i) { return read(RdCounter, i); };
    c.samples = P;
    c.sample_steps = cnt(CntSteps);
    c.input_spikes = cnt(CntInSpikes);
    c.spikes = cnt(CntSpikes);
    c.ac = cnt(CntAc);
    c.bias_add = cnt(CntBias);
    c.saturations = cnt(CntSat);
    c.ets_stopped = cnt(CntEtsStop);
    c.ets_continued = cnt(CntEtsCont);
    c.weight_reads = cnt(CntWReads);
    c.vmem_reads = cnt(CntVReads);
    c.vmem_writes = cnt(CntVWrites);
    c.rng_calls = cnt(CntRng);
    c.cycles = cnt(CntCycles);
    const size_t L = net.layers.size();
    c.spikes_per_layer.resize(L);
    c.ac_per_layer.resize(L);
    for (size_t l = 0; l < L; ++l) {
      c.spikes_per_layer[l] = read(RdLayerCnt, static_cast<uint32_t>(2 * l));
      c.ac_per_layer[l] = read(RdLayerCnt, static_cast<uint32_t>(2 * l + 1));
    }
    c.stalls = {{"weight_fetch", cnt(CntStWf)},
                {"bank_conflict", cnt(CntStBank)},
                {"fifo_full", cnt(CntStFifo)},
                {"spike_drain", cnt(CntStDrain)},
                {"ets_wait", cnt(CntStEts)}};
    // time_batched layers fill the lane-register counters (docs/architecture.md, "Dataflows");
    // systemc reports them whenever a batch step ran, i.e. whenever a bias was read for one.
    if (const uint64_t br = cnt(CntBiasReads); br > 0) {
      c.reuse["bias_reads"] = br;
      c.reuse["weight_reg_writes"] = cnt(CntWregW);
      c.reuse["weight_reg_reads"] = cnt(CntWregR);
      c.reuse["psum_reads"] = cnt(CntPsum);
      c.reuse["psum_writes"] = cnt(CntPsum);
      c.reuse["vmem_reg_reads"] = cnt(CntVregR);
      c.reuse["vmem_reg_writes"] = cnt(CntVregW);
    }
    c.busy = {{"controller", cnt(CntBusyCtrl)},
              {"encoder", cnt(CntBusyEnc)},
              {"router", cnt(CntBusyRouter)},
              {"ets", cnt(CntBusyEts)}};
    for (uint32_t k = 0; k < regs.cores; ++k) c.busy[fmt::format("core{}", k)] = read(RdCoreBusy, k);

    const isa::OutputRef o = isa::output_ref(prog, static_cast<size_t>(b.net));
    const uint32_t lay[4] = {o.sigma_layer, o.rgb_layer, o.rgb_layer, o.rgb_layer};
    const uint32_t neu[4] = {o.sigma_neuron, o.rgb_neuron, o.rgb_neuron + 1, o.rgb_neuron + 2};
    r.values.resize(P * 4);
    r.raw.resize(P * 4);
    r.t_actual.resize(P);
    for (uint32_t p = 0; p < P; ++p) {
      const uint16_t t = static_cast<uint16_t>(read(RdTact, p));
      dma_words += 1;
      r.t_actual[p] = t;
      for (size_t q = 0; q < 4; ++q) {
        const int64_t a = state(b.net, lay[q], neu[q], p);
        dma_words += 1;
        r.raw[p * 4 + q] = a;
        r.values[p * 4 + q] = sim::decode_output(a, t, net.layers[lay[q]].thr_exp);
      }
    }
    c.busy["dma"] = dma_words;
    r.counters = std::move(c);
    last_net = b.net;
    return r;
  }
};

RtlBackend::RtlBackend(const isa::Program& p, const arch::ArchSpec& a, RtlOptions o) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.prog = p;
  m.arch = a;
  m.opt = std::move(o);
  isa::validate_program(m.prog, "rtl");
  if (m.opt.check_arch_hash && m.prog.arch_hash != arch::arch_hash(m.arch))
    fail("rtl: program was compiled for arch hash {:#018x}, but arch {} has hash {:#018x}", m.prog.arch_hash,
         m.arch.name, arch::arch_hash(m.arch));
  if (m.arch.kind != arch::Kind::SNN) fail("rtl: arch {}: kind must be snn, not ann", m.arch.name);
  m.regs = arch_regs(m.arch);
  m.model = rtl_model_for(m.prog);
  m.check_fits();
  const bool trace = !m.opt.fst_trace.empty();
  if (m.model == RtlModel::EVENT)
    m.hw = std::make_unique<MachineOf<Vsnpu_event>>(trace);
  else
    m.hw = std::make_unique<MachineOf<Vsnpu_top>>(trace);
  m.ctx = &m.hw->context();
  if (trace) {
#if VM_TRACE_FST
    m.fst = std::make_unique<VerilatedFstC>();
    m.hw->trace(m.fst.get());
    m.fst->open(m.opt.fst_trace.c_str());
    if (!m.fst->isOpen()) fail("rtl: cannot open FST trace {}", m.opt.fst_trace);
#else
    fail("rtl: FST trace {} asked for, but this build has no waveforms (configure with -DSPIKENERF_RTL_TRACE=ON)",
         m.opt.fst_trace);
#endif
  }
  m.reset();
  m.load_parameters();
}

RtlBackend::~RtlBackend() {
  Impl& m = *impl_;
  if (m.hw) m.hw->enter();
#if VM_TRACE_FST
  if (m.fst) m.fst->close();
#endif
  if (m.hw) m.hw->final();
  if (params::kCoverage && m.ctx) {
    std::string path = m.opt.coverage_file;
    if (path.empty()) {
      const char* dir = std::getenv("SPIKENERF_RTL_COVERAGE_DIR");
      if (dir && *dir) path = fmt::format("{}/rtl_{}_{}.dat", dir, static_cast<long>(::getpid()), g_instances++);
    }
    if (!path.empty()) m.ctx->coveragep()->write(path.c_str());
  }
}

sim::BackendResult RtlBackend::run(const sim::SampleBatch& batch) {
  return run_fixed(sim::quantize_inputs(batch, impl_->prog));
}

sim::BackendResult RtlBackend::run_fixed(const sim::FixedBatch& b) {
  Impl& m = *impl_;
  m.hw->enter();  // another instance may have been built or run on this thread since
  if (b.net < 0 || static_cast<size_t>(b.net) >= m.prog.nets.size())
    fail("rtl: batch net {} but the program has {} network(s)", b.net, m.prog.nets.size());
  const isa::Network& net = m.prog.nets[static_cast<size_t>(b.net)];
  const size_t P = static_cast<size_t>(b.n_samples());
  if (b.n_inputs != static_cast<int>(net.consts.n_inputs))
    fail("rtl: batch has {} inputs per sample, network expects {}", b.n_inputs, net.consts.n_inputs);
  if (b.in.size() != P * net.consts.n_inputs || b.delta.size() != P || b.sample_id.size() != P)
    fail("rtl: fixed batch field sizes do not match {} samples", P);
  if (P == 0) return sim::BackendResult{};
  // A batch larger than the packet memory runs as several hardware packets of whole rays,
  // split exactly as systemc splits it (docs/architecture.md, "Packets").
  return sim::run_packets(b, m.arch, "rtl", [&m](const sim::FixedBatch& x) { return m.run_packet(x); });
}

int64_t RtlBackend::state(uint32_t l, uint32_t o, uint32_t p) {
  impl_->hw->enter();
  return impl_->state(impl_->last_net, l, o, p);
}
uint32_t RtlBackend::count(uint32_t l, uint32_t o, uint32_t p) {
  impl_->hw->enter();
  return impl_->count(impl_->last_net, l, o, p);
}
bool RtlBackend::active(uint32_t p) {
  impl_->hw->enter();
  return impl_->read(RdActive, p) != 0;
}
uint64_t RtlBackend::total_ticks() const { return impl_->ticks; }
RtlModel RtlBackend::model() const { return impl_->model; }

}  // namespace spikenerf::rtl
