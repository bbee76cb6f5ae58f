#include "sim/systemc/snpu_top.hpp"

#include <cstdlib>
#include <string>

namespace spikenerf::sim::sc {

SnpuTop::SnpuTop(sc_core::sc_module_name n, const std::string& vcd_path) : sc_core::sc_module(n) {
  clock.run_seq(run_seq);
  clock.clk(clk);
  ctrl.clk(clk);
  ctrl.run_seq(run_seq);
  ctrl.dma_done(dma_done);
  ctrl.enc_done(enc_done);
  ctrl.ets_done(ets_done);
  ctrl.enc_go(enc_go);
  ctrl.layer_go(layer_go);
  ctrl.ets_go(ets_go);
  ctrl.halt(halt);
  ctrl.cmd_a(cmd_a);
  ctrl.cmd_b(cmd_b);
  ctrl.cmd_t(cmd_t);
  ctrl.cmd_n(cmd_n);
  ctrl.cmd_batch(cmd_batch);
  ctrl.pc_o(pc);
  for (uint32_t c = 0; c < kMaxCores; ++c) ctrl.core_fin[c](fin[c]);

  dma.clk(clk);
  dma.run_seq(run_seq);
  dma.done(dma_done);

  enc.clk(clk);
  enc.go(enc_go);
  enc.cmd_t(cmd_t);
  enc.cmd_n(cmd_n);
  enc.done(enc_done);

  for (uint32_t c = 0; c < kMaxCores; ++c) {
    cores.push_back(std::make_unique<NeuronCore>(("core" + std::to_string(c)).c_str(), c, m, fifos[c], links[c]));
    NeuronCore& k = *cores.back();
    k.clk(clk);
    k.run_seq(run_seq);
    k.go(layer_go);
    k.cmd_a(cmd_a);
    k.cmd_b(cmd_b);
    k.cmd_n(cmd_n);
    k.cmd_batch(cmd_batch);
    for (uint32_t d = 0; d < kMaxCores; ++d) k.fin_in[d](fin[d]);
    k.fin(fin[c]);
  }

  router.clk(clk);
  router.run_seq(run_seq);

  ets.clk(clk);
  ets.go(ets_go);
  ets.cmd_a(cmd_a);
  ets.cmd_b(cmd_b);
  ets.done(ets_done);

  out.clk(clk);
  out.halt(halt);

  if (!vcd_path.empty()) {
    std::string base = vcd_path;
    if (base.size() > 4 && base.substr(base.size() - 4) == ".vcd") base.resize(base.size() - 4);
    vcd_ = sc_core::sc_create_vcd_trace_file(base.c_str());
    sc_core::sc_trace(vcd_, clk, "clk");
    sc_core::sc_trace(vcd_, pc, "pc");
    sc_core::sc_trace(vcd_, run_seq, "run_seq");
    sc_core::sc_trace(vcd_, enc_go, "enc_go");
    sc_core::sc_trace(vcd_, enc_done, "enc_done");
    sc_core::sc_trace(vcd_, layer_go, "layer_go");
    sc_core::sc_trace(vcd_, ets_go, "ets_go");
    sc_core::sc_trace(vcd_, ets_done, "ets_done");
    sc_core::sc_trace(vcd_, halt, "halt");
    for (uint32_t c = 0; c < 4; ++c) sc_core::sc_trace(vcd_, fin[c], "fin" + std::to_string(c));
  }
}

SnpuTop::~SnpuTop() {
  if (vcd_) sc_core::sc_close_vcd_trace_file(vcd_);
}

SnpuTop& snpu_top(const std::string& vcd_path) {
  static std::unique_ptr<SnpuTop> top = [&] {
    setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 1);
    // Warnings and infos would go to stdout, which carries JSON reports.
    sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
    sc_core::sc_report_handler::set_actions(sc_core::SC_WARNING, sc_core::SC_DO_NOTHING);
    return std::make_unique<SnpuTop>("snpu", vcd_path);
  }();
  return *top;
}

}  // namespace spikenerf::sim::sc
