#include "rtl/tb/unit_benches.hpp"

#include "Vsnpu_encoder.h"
#include "Vsnpu_ets.h"
#include "Vsnpu_neuron.h"
#include "Vsnpu_spike_fifo.h"
#include "rtl/tb/verilated_model.hpp"

namespace spikenerf::rtl {

namespace {
// Each bench model has its own context (rtl/tb/verilated_model.hpp); use() makes it current.
template <typename M>
struct Model {
  VerilatedModel<M> vm{"unit"};
  M* m = &vm.model();
  M& use() {
    vm.enter();
    return *m;
  }
};
constexpr uint64_t kMask48 = (uint64_t{1} << 48) - 1;
int64_t sext48(uint64_t v) { return static_cast<int64_t>(v << 16) >> 16; }
}  // namespace

void eval_neuron(NeuronIo& io) {
  static thread_local Model<Vsnpu_neuron> u;
  Vsnpu_neuron& m = u.use();
  m.en_i = 1;
  m.is_out_i = io.is_out;
  m.sgn_i = io.sgn;
  m.vmem_bits_i = static_cast<uint8_t>(io.vmem_bits);
  m.thr_exp_i = static_cast<uint8_t>(io.thr_exp);
  // A signed IF neuron's word: {3'b0, c[12:0], v[31:0]}.
  m.state_i = io.sgn ? (uint64_t{io.count & 0x1FFFu} << 32 | static_cast<uint32_t>(io.state))
                     : static_cast<uint64_t>(io.state) & kMask48;
  m.bias_i = static_cast<uint32_t>(io.bias);
  m.psum_i = static_cast<uint32_t>(io.psum);
  m.eval();
  if (io.sgn) {
    io.state_out = static_cast<int32_t>(static_cast<uint32_t>(m.state_o));
    io.count_out = static_cast<uint32_t>(m.state_o >> 32);  // bits 47:45 are 0
  } else {
    io.state_out = sext48(m.state_o);
    io.count_out = 0;
  }
  io.fire = m.fire_o;
  io.neg = m.neg_o;
  io.sat = m.sat_o;
}

void eval_encoder(EncoderIo& io) {
  static thread_local Model<Vsnpu_encoder> u;
  Vsnpu_encoder& m = u.use();
  m.coding_i = io.deterministic;
  m.seed_i = io.seed;
  m.sample_id_i = io.sample_id;
  m.t_i = static_cast<uint16_t>(io.t);
  m.i0_i = static_cast<uint16_t>(io.i0);
  for (int e = 0; e < kEncoderBenchLanes; ++e) {
    m.rate_i[e] = static_cast<uint32_t>(io.rate[e]);
    m.enc_i[e] = io.enc[e];
  }
  m.eval();
  for (int e = 0; e < kEncoderBenchLanes; ++e) {
    io.fire[e] = (m.fire_o >> e) & 1;
    io.neg[e] = (m.neg_o >> e) & 1;
    io.enc_out[e] = m.enc_o[e];
  }
}

struct EtsBench::Impl : Model<Vsnpu_ets> {
  void tick() {
    use();
    m->clk_i = 0;
    m->eval();
    m->clk_i = 1;
    m->eval();
  }
};

EtsBench::EtsBench() : impl_(std::make_unique<Impl>()) {
  Vsnpu_ets& m = impl_->use();
  m.step_i = 0;
  m.rst_ni = 0;
  impl_->tick();
  m.rst_ni = 1;
  impl_->tick();
}
EtsBench::~EtsBench() { impl_->m->final(); }

bool EtsBench::step(bool ray_start, bool active, int64_t acc, uint16_t delta, uint64_t tau) {
  Vsnpu_ets& m = impl_->use();
  m.step_i = 1;
  m.ray_start_i = ray_start;
  m.active_i = active;
  m.acc_i = static_cast<uint64_t>(acc) & kMask48;
  m.delta_i = delta;
  m.tau_i = tau;
  m.eval();
  const bool stop = m.stop_o;
  impl_->tick();
  m.step_i = 0;
  return stop;
}
uint64_t EtsBench::logt() {
  impl_->use().eval();
  return impl_->m->logt_o;
}

struct FifoBench::Impl : Model<Vsnpu_spike_fifo> {
  void tick() {
    use();
    m->clk_i = 0;
    m->eval();
    m->clk_i = 1;
    m->eval();
  }
};

FifoBench::FifoBench() : impl_(std::make_unique<Impl>()) {
  Vsnpu_spike_fifo& m = impl_->use();
  m.push_i = 0;
  m.rst_ni = 0;
  impl_->tick();
  m.rst_ni = 1;
  impl_->tick();
}
FifoBench::~FifoBench() { impl_->m->final(); }

FifoBench::Cycle FifoBench::cycle(uint16_t depth, uint8_t fire_mask, const uint16_t idx[4], bool push,
                                  uint8_t neg_mask) {
  Vsnpu_spike_fifo& m = impl_->use();
  m.depth_i = depth;
  m.push_fire_i = fire_mask;
  m.push_neg_i = neg_mask;
  uint64_t packed = 0;
  for (int n = 0; n < 4; ++n) packed |= uint64_t{idx[n]} << (16 * n);
  m.push_idx_i = packed;
  m.push_i = 0;
  m.eval();
  Cycle c;
  c.fits = m.fits_o;
  c.popped = m.pop_o;
  c.head = m.head_o;
  c.head_neg = m.head_neg_o;
  m.push_i = push && c.fits;
  impl_->tick();
  m.push_i = 0;
  return c;
}
uint16_t FifoBench::count() {
  impl_->use().eval();
  return impl_->m->count_o;
}

}  // namespace spikenerf::rtl
