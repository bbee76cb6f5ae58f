#pragma once
// The hand-counted machine of docs/architecture.md's cycle examples, shared by the systemc and
// rtl tests (SystemcCycles.*, RtlMachine.TimeBatchedWindowByHand): a one-core arch, a one-input
// IF → OUT program and one sample whose input spikes.
#include "arch/src/spec.hpp"
#include "compiler/isa/numerics.hpp"
#include "compiler/isa/program.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/common/quantize_inputs.hpp"

namespace spikenerf::test {

// A one-core architecture whose numbers the hand tests below are computed from:
// wf = ceil(4·16 / (64·1)) = 1, vm = 1 (2 ports), H = 1 (crossbar), E = 4.
inline arch::ArchSpec tiny_arch(uint32_t ports = 2, uint32_t fifo = 8) {
  arch::ArchSpec a = arch::load_arch_named("small");
  a.name = "tiny";
  a.cores = 1;
  a.lanes_per_core = 4;
  a.weight_sram = {4096, 64, 1, 1};
  a.vmem_sram = {4096, 64, 1, ports};
  a.spike_fifo.depth = fifo;
  a.router = {arch::Topology::CROSSBAR, 1};
  a.encoder.lanes = 4;
  a.ets.lanes = 1;
  return a;
}

// One input → IF layer 0 (n_if neurons, neuron o gets weight 2^F iff o < n_fire, so it fires
// exactly when the input spikes) → OUT layer 1 (4 neurons: σ, r, g, b). T = T_temp = 1.
inline isa::Program hand_program(uint32_t n_if, uint32_t n_fire) {
  isa::Program p;
  isa::Network n;
  n.consts.seed = 1;
  n.consts.coding = isa::Coding::POISSON;
  n.consts.n_inputs = 1;
  const uint32_t F = 8;
  isa::LayerDesc l0;
  l0.kind = isa::LayerKind::IF;
  l0.n_out = n_if;
  l0.thr_exp = F;
  l0.w_off = 0;
  l0.b_off = 0;
  l0.src = {{isa::SrcKind::INPUT, 0, 0, 1, 0}};
  isa::LayerDesc l1;
  l1.kind = isa::LayerKind::OUT;
  l1.n_out = 4;
  l1.thr_exp = F;
  l1.w_off = n_if;
  l1.b_off = n_if;
  l1.src = {{isa::SrcKind::LAYER, 0, 0, n_if, 0}};
  n.layers = {l0, l1};
  for (uint32_t o = 0; o < n_if; ++o) n.weights.push_back(o < n_fire ? int16_t{1 << F} : int16_t{0});
  for (uint32_t k = 0; k < n_if * 4; ++k) n.weights.push_back(int16_t{3});
  n.biases.assign(n_if + 4, 0);
  n.code = isa::canonical_code(2, 1, 1, 1, 0);
  p.nets = {n};
  p.meta = {{"T", 1}, {"t_temp", 1}};
  p.meta["nets"] = nlohmann::json::array(
      {{{"n_inputs", 1}, {"outputs", {{"sigma", {1, 0}}, {"rgb", {1, 1}}}}, {"groups", nlohmann::json::array()}}});
  return p;
}

// The hand program (n_if = n_fire = 2) with T = T_temp = 2 in one window W = 2, B = 1: the
// program of the time_batched hand counts (SystemcCycles / RtlMachine.TimeBatchedWindowByHand);
// B = 2 for the update-unit hand counts (UpdateUnitsWindowByHand, with two_samples).
inline isa::Program hand_window_program(uint32_t batch = 1) {
  isa::Program p = hand_program(2, 2);
  p.meta["T"] = 2;
  p.meta["t_temp"] = 2;
  isa::LoopSchedule s;
  s.window = 2;
  s.batch = batch;
  return isa::reschedule(p, s);
}

// One sample whose single input spikes at t = 1 (rate 1 − 2^−31; checked via input_spikes).
inline sim::FixedBatch one_sample() {
  sim::FixedBatch b;
  b.n_rays = 1;
  b.samples_per_ray = 1;
  b.n_inputs = 1;
  b.in = {num::kRateMax};
  b.delta = {100};
  b.sample_id = {7};
  return b;
}

// Two such samples.
inline sim::FixedBatch two_samples() {
  sim::FixedBatch b = one_sample();
  b.samples_per_ray = 2;
  b.in = {num::kRateMax, num::kRateMax};
  b.delta = {100, 100};
  b.sample_id = {7, 8};
  return b;
}

}  // namespace spikenerf::test
