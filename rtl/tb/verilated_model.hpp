#pragma once
// One verilated model with its own VerilatedContext, safe to have several alive at once.
//
// Why this exists (issue 7): Verilator 5.006 registers and erases a model's scopes in
// Verilated::threadContextp(), the thread's *current* context (verilated.cpp,
// VerilatedScope::configure / ~VerilatedScope), not in the context the model was built with.
// The current context is whichever context or model was constructed (or set) last on the
// thread. With two models A then B alive, destroying B left the thread's pointer on B's
// deleted context, so destroying A then locked the name-map mutex of freed memory in
// VerilatedContextImp::scopeErase and hung; destroying A first erased A's scope names from B's
// map instead of A's. So: every entry point makes the model's own context current (enter()),
// the model is deleted under its own context, and a pointer left on the deleted context is
// cleared (threadContextp() then falls back to Verilator's default context).
#include "verilated.h"

#include <memory>

namespace spikenerf::rtl {

template <typename M>
class VerilatedModel {
 public:
  explicit VerilatedModel(const char* name, bool trace = false) : ctx_(std::make_unique<VerilatedContext>()) {
    ctx_->debug(0);
    ctx_->randReset(0);
    if (trace) ctx_->traceEverOn(true);
    m_ = std::make_unique<M>(ctx_.get(), name);
  }
  ~VerilatedModel() {
    enter();
    m_.reset();
    const VerilatedContext* dead = ctx_.get();
    ctx_.reset();
    if (Verilated::threadContextp() == dead) Verilated::threadContextp(nullptr);
  }
  VerilatedModel(const VerilatedModel&) = delete;
  VerilatedModel& operator=(const VerilatedModel&) = delete;

  // Makes this model's context the thread's current one (before eval, $error, coverage, delete).
  void enter() { Verilated::threadContextp(ctx_.get()); }
  M& model() { return *m_; }
  VerilatedContext& context() { return *ctx_; }

 private:
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<M> m_;
};

}  // namespace spikenerf::rtl
