// Several RtlBackend instances alive at once (issue 7). Verilator 5.006 erases a model's scopes
// in the thread's current context, not the model's own (rtl/tb/verilated_model.hpp): before the
// fix, with two instances alive, destroying one hung in ~Vsnpu_top -> ~VerilatedScope ->
// VerilatedContextImp::scopeErase on a mutex of the other, deleted, context. Each scenario runs
// in a forked child under a 60 s alarm, so a hang fails the test in a minute (SIGALRM) instead of
// waiting for ctest's timeout; a wrong result exits with a nonzero code naming what differed.
#include "compiler/isa/random_program.hpp"
#include "rtl/tb/rtl_backend.hpp"
#include "sim/golden/golden_backend.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <unistd.h>

namespace spikenerf::test {
namespace {

constexpr unsigned kWatchdogSeconds = 60;

struct Case {
  isa::Program prog;
  arch::ArchSpec arch;
  sim::FixedBatch batch;
  sim::BackendResult golden;
};

// signed_if > 0: the program draws signed IF layers (isa::RandomProgramOptions::signed_if).
Case make_case(uint64_t seed, double signed_if = 0) {
  Case c;
  isa::RandomProgramOptions po;
  po.max_width = 12;
  po.max_T = 4;
  po.signed_if = signed_if;
  c.prog = isa::random_program(seed, po);
  c.arch = arch::load_arch_named(rtl::rtl_limits().arch);
  c.batch = sim::quantize_inputs(sim::random_batch(seed, c.prog, 0, 2, 3), c.prog);
  c.golden = sim::GoldenBackend(c.prog).run_fixed(c.batch);
  return c;
}

std::unique_ptr<rtl::RtlBackend> make_rtl(const Case& c) {
  rtl::RtlOptions o;
  o.check_arch_hash = false;
  return std::make_unique<rtl::RtlBackend>(c.prog, c.arch, o);
}

// Exit code of the child: 0, or which run differed from golden.
int check(const Case& c, const sim::BackendResult& r, int code) {
  if (r.raw == c.golden.raw && r.t_actual == c.golden.t_actual) return 0;
  std::fprintf(stderr, "run %d differs from golden\n", code);
  return code;
}

// Two instances (different programs, so a mix-up of their state would show), both run,
// the second also from another thread (as render's worker threads do), one destroyed, the
// survivor run again, then a third built and run after both are gone.
// signed_b: the second program has signed IF layers (the same harness, another descriptor).
int two_instances(bool destroy_first_built_first, bool signed_b = false) {
  const Case ca = make_case(3), cb = make_case(4, signed_b ? 1.0 : 0.0);
  if (signed_b && !isa::uses_signed(cb.prog)) return 9;
  auto a = make_rtl(ca);
  auto b = make_rtl(cb);
  if (int e = check(ca, a->run_fixed(ca.batch), 1)) return e;
  sim::BackendResult rb;
  std::thread([&] { rb = b->run_fixed(cb.batch); }).join();
  if (int e = check(cb, rb, 2)) return e;
  if (int e = check(ca, a->run_fixed(ca.batch), 3)) return e;
  if (destroy_first_built_first) {
    a.reset();
    if (int e = check(cb, b->run_fixed(cb.batch), 4)) return e;
    b.reset();
  } else {
    b.reset();
    if (int e = check(ca, a->run_fixed(ca.batch), 4)) return e;
    a.reset();
  }
  auto c = make_rtl(ca);
  if (int e = check(ca, c->run_fixed(ca.batch), 5)) return e;
  c.reset();
  return 0;
}

// The scenario in a child process that SIGALRM ends if it hangs.
void expect_exits_cleanly(bool destroy_first_built_first, bool signed_b = false) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        alarm(kWatchdogSeconds);
        std::_Exit(two_instances(destroy_first_built_first, signed_b));
      },
      testing::ExitedWithCode(0), "")
      << "nonzero exit: a run differed from golden; signal 14 (SIGALRM): hung for " << kWatchdogSeconds << " s";
}

TEST(RtlInstances, TwoAliveDestroyedFirstBuiltFirst) { expect_exits_cleanly(true); }
TEST(RtlInstances, TwoAliveDestroyedLastBuiltFirst) { expect_exits_cleanly(false); }
// The second instance runs a program whose IF layers are all signed (exit 9: none drawn).
TEST(RtlInstances, SignedBesideUnsignedAlive) { expect_exits_cleanly(true, true); }

}  // namespace
}  // namespace spikenerf::test
