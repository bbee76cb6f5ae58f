#pragma once
// The float reference Spiking-NeRF (DESIGN.md "Numerics contract", docs/numerics.md): float64,
// exact to the paper's Eqs. 6–8 (IF neurons, bias every step, fire when z ≥ V_th = 1, reset by
// subtraction), Eq. 14 (precise decoding z^L(T)/T) and Eq. 21 (ETS). Input spikes come from the
// counter-based encoder of compiler/isa/numerics.hpp, so golden sees exactly the same spikes.
// A layer with ir::SnnLayer::signed_spikes (issue 13) also fires −1 when z < 0 while its net
// count is positive (z += 1): only this backend runs it (the ISA has no signed layer spikes).
//
// Event-driven: a step costs one weight-row add per spike (plus one bias add and one threshold
// compare per neuron), never a dense matrix-vector product. run() is const inside and keeps no
// state between calls: one backend may serve many threads.
#include "compiler/ir/snn.hpp"
#include "sim/backend.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace spikenerf::sim {

enum class Decoding {
  PRECISE,   // Eq. 14: z^L(t_act)/t_act, OUT neurons only integrate
  RATE,      // traditional: OUT neurons are IF neurons (V_th = 1), output = spike count / t_act
  MEMBRANE,  // traditional: output = z^L(t_act), not divided by the steps
};
enum class EtsForm {
  EPSILON,  // paper: stop iff w_i ≤ ε (ε = 0 with float64 underflow of the transmittance)
  TAU,      // hardware: stop iff σ_i ≤ 0 or Σ_{j<i} σ_j δ_j ≥ τ
};

Decoding parse_decoding(const std::string& s);  // precise, rate, membrane
EtsForm parse_ets_form(const std::string& s);    // epsilon, tau

struct ReferenceOptions {
  Decoding decoding = Decoding::PRECISE;
  EtsForm ets = EtsForm::EPSILON;
  double epsilon = 0;
  double tau = -1;         // < 0: the model's τ
  int T = 0;               // 0: the model's T
  int t_temp = 0;          // 0: the model's T_temp (capped at T); = T means no ETS
  std::string coding;      // empty: the model's; "poisson" or "deterministic"
};

// Extra detail beyond sim::Counters (spikes per layer and step), filled by simulate(batch, &stats).
struct ReferenceStats {
  std::vector<std::vector<uint64_t>> spikes_per_layer_step;  // [layer][t − 1]; inputs are not a layer
  std::vector<uint64_t> input_spikes_per_step;               // [t − 1]
  std::vector<uint8_t> ets_stop;                             // per sample: 1 if ETS stopped it
  void add(const ReferenceStats& o);
};

class ReferenceBackend : public Backend {
 public:
  // `caller_layout` is evaluated where the constructor is called, with that translation unit's
  // view of this header; the constructor compares it with its own and fails instead of writing
  // past the caller's allocation when a binary links objects built from two versions of this
  // header (a build racing an edit once linked a stale reference_backend.o: "free(): invalid
  // pointer" at exit). Callers never pass it.
  ReferenceBackend(const ir::SnnModel& m, ReferenceOptions opt = {},
                   size_t caller_layout = sizeof(ReferenceBackend) * 1024 + sizeof(ReferenceOptions));
  std::string name() const override { return "reference"; }
  BackendResult run(const SampleBatch& batch) override { return simulate(batch, nullptr); }
  // The same as run(); `stats` (optional) receives per-step detail.
  BackendResult simulate(const SampleBatch& batch, ReferenceStats* stats) const;

  int T() const { return T_; }
  int t_temp() const { return t_temp_; }
  bool deterministic() const { return deterministic_; }
  const ir::SnnModel& model() const { return *model_; }
  const ReferenceOptions& options() const { return opt_; }

 private:
  struct Plan;  // per net: flattened layers, segments and state offsets
  std::shared_ptr<const ir::SnnModel> model_;
  std::vector<std::shared_ptr<const Plan>> plans_;
  ReferenceOptions opt_;
  int T_ = 256, t_temp_ = 256;
  double tau_ = 0;
  bool deterministic_ = false;
};

}  // namespace spikenerf::sim
