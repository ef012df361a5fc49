// The adaptive thread count (drivers/thread_governor.hpp), driven by made-up step times: a machine is a
// function from the thread count to the wall time of one step, with a seeded noise. The figures are of
// the kind measured on this project's 2-core host (docs/performance.md, "Adaptive thread count"): idle,
// two threads take 0.6 x the time of one; with one other CPU-bound process, 2.2 x.
#include <gtest/gtest.h>
#include <sched.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <stdexcept>

#include "drivers/thread_governor.hpp"

namespace {
using cc::drivers::ThreadGovernor;

struct Outcome {
  double wall_s = 0;  // wall time of all steps
  double mean_threads = 0;
  long switches = 0, trials = 0;
  int last = 0;  // the count chosen at the end
};

// Runs `steps` steps of the machine `step_s(n)` (wall time [s] of a step on n threads) under a governor.
Outcome drive(ThreadGovernor& g, long steps, const std::function<double(int)>& step_s, double noise = 0.0,
          double idle = -1.0) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Outcome r;
  g.set_idle_cores(idle);
  for (long k = 0; k < steps; ++k) {
    const double s = step_s(g.threads()) * (1.0 + noise * u(rng));
    r.wall_s += s;
    g.record(s);
  }
  r.mean_threads = g.mean_threads();
  r.switches = g.switches();
  r.trials = g.trials();
  r.last = g.threads();
  return r;
}

double idle_machine(int n) { return n == 1 ? 1e-3 : 0.6e-3; }
double loaded_machine(int n) { return n == 1 ? 1e-3 : 2.2e-3; }

// An idle machine: the governor keeps both threads. Its trials of one thread cost time, so the run is
// slower than a fixed 2-thread run, but by less than 1 % over 20 s of steps (trials at most every 2 s
// after the first ones; each 10 ms window of 1 thread costs 0.4 x its length).
TEST(ThreadGovernor, IdleMachineKeepsAllThreads) {
  ThreadGovernor g(2);
  const long steps = 33'000;  // 20 s at 0.6 ms
  const Outcome r = drive(g, steps, idle_machine);
  EXPECT_EQ(r.last, 2);
  EXPECT_EQ(r.switches, 0);
  EXPECT_GT(r.trials, 3) << "it must keep checking";
  EXPECT_GT(r.mean_threads, 1.98);
  EXPECT_LT(r.wall_s, 1.01 * steps * idle_machine(2));
}

// A loaded machine: one thread is faster; the governor switches after its first window and two
// confirming trials (3 windows of 4 steps / 10 ms) and stays there: the run is within 2 % of a fixed
// 1-thread run. With the idle-core count known to be 0, no trial of 2 threads runs at all after the switch.
TEST(ThreadGovernor, LoadedMachineFallsBackToOneThread) {
  for (const double idle : {-1.0, 0.0}) {
    ThreadGovernor g(2);
    const long steps = 20'000;  // 20 s at 1 ms
    const Outcome r = drive(g, steps, loaded_machine, 0.0, idle);
    EXPECT_EQ(r.last, 1) << "idle " << idle;
    EXPECT_EQ(r.switches, 1) << "idle " << idle;
    EXPECT_LT(r.mean_threads, 1.01) << "idle " << idle;
    EXPECT_LT(r.wall_s, 1.02 * steps * loaded_machine(1)) << "idle " << idle;
    if (idle == 0.0) {
      EXPECT_EQ(r.trials, 2) << "only the trial that found one thread faster, and its repeat";
    }
  }
}

// A machine where one and two threads are nearly as fast (1 thread 2 % slower: less than the 3 % margin)
// and every step's time scatters by +-30 % (a busy shared host): a window's mean then scatters by ~5 %, so
// a one-window rule would switch at a good part of its trials. Two faster windows in a row are needed:
// measured 6 switches in 48 trials over 33 s of steps (the one-window rule, tried: 32 in 83). Bound: 12,
// and the run stays within 1 % of the fixed 2-thread time.
TEST(ThreadGovernor, NoiseDoesNotMakeItFlap) {
  const auto close_call = [](int n) { return n == 1 ? 1.02e-3 : 1.0e-3; };
  ThreadGovernor g(2);
  const long steps = 33'000;
  const Outcome r = drive(g, steps, close_call, 0.3);
  std::printf("near-equal counts, +-30 %% noise: %ld switches in %ld trials, mean threads %.3f, time %.4f of fixed\n",
              r.switches, r.trials, r.mean_threads, r.wall_s / (steps * close_call(2)));
  EXPECT_LE(r.switches, 12);
  EXPECT_LT(r.wall_s, 1.01 * steps * close_call(2));
}

// The machine becomes idle again: the governor, on one thread, goes back to two within the longest
// trial interval (2 s) plus a few windows, once the idle-core count says a core is free.
// Told before the first step that no core was idle while the run was set up (start()), the governor
// begins at one thread: no window of spinning threads waiting for the other process (the fall-back above
// spends one window and a confirming trial at two threads, > 20 ms here), no trial while the load stays,
// and two threads once cores are idle again. An idle machine, or an unknown state (< 0), starts at all
// threads as before; so does a governor whose waits sleep (need_idle_cores false).
TEST(ThreadGovernor, StartsAtOneThreadWithoutIdleCores) {
  {
    ThreadGovernor g(2);
    g.start(0.05);
    EXPECT_EQ(g.threads(), 1);
    const Outcome r = drive(g, 20'000, loaded_machine, 0.0, 0.05);
    EXPECT_EQ(r.trials, 0);
    EXPECT_EQ(r.switches, 0);
    EXPECT_EQ(r.mean_threads, 1.0);
    EXPECT_NEAR(r.wall_s, 20'000 * loaded_machine(1), 1e-9);  // every step at one thread (the sum's round-off only)
    const Outcome back = drive(g, 3'500, idle_machine, 0.0, 1.0);
    EXPECT_EQ(back.last, 2);
  }
  for (const double idle : {1.0, 0.6, -1.0}) {
    ThreadGovernor g(2);
    g.start(idle);
    EXPECT_EQ(g.threads(), 2) << "idle " << idle;
  }
  ThreadGovernor::Settings sleeping;
  sleeping.need_idle_cores = false;
  ThreadGovernor g(2, sleeping);
  g.start(0.0);
  EXPECT_EQ(g.threads(), 2);
  ThreadGovernor four(4);  // half a core per added thread: 3 added need 1.5
  four.start(1.4);
  EXPECT_EQ(four.threads(), 1);
  ThreadGovernor four_b(4);
  four_b.start(1.6);
  EXPECT_EQ(four_b.threads(), 4);
}

TEST(ThreadGovernor, ReturnsToAllThreadsWhenTheLoadLeaves) {
  ThreadGovernor g(2);
  drive(g, 5'000, loaded_machine, 0.0, 0.0);
  ASSERT_EQ(g.threads(), 1);
  const Outcome r = drive(g, 3'500, idle_machine, 0.0, 1.0);  // >= 2.1 s of steps
  EXPECT_EQ(r.last, 2);
  EXPECT_EQ(r.switches, 2);
}

// Sleeping waits (need_idle_cores = false): with two other CPU-bound processes on 2 cores, two sleeping
// threads get a larger share of the machine than one and are faster although no core is idle (measured:
// 3.6 against 2.7 M particle-steps/s, docs/performance.md). After a phase where one thread was faster, the
// governor must try two again although the idle-core count is 0; with the spinning-wait gate it must not.
TEST(ThreadGovernor, SleepingWaitsTryMoreThreadsWithoutIdleCores) {
  const auto crowded = [](int n) { return n == 1 ? 1.0e-3 : 0.75e-3; };
  for (const bool gate : {false, true}) {
    ThreadGovernor::Settings s;
    s.need_idle_cores = gate;
    ThreadGovernor g(2, s);
    drive(g, 5'000, loaded_machine, 0.0, 0.0);
    ASSERT_EQ(g.threads(), 1);
    const Outcome r = drive(g, 5'000, crowded, 0.0, 0.0);
    EXPECT_EQ(r.last, gate ? 1 : 2) << "gate " << gate;
  }
}

// Four cores, two of them taken: two threads are best (one is slower, four collapse). Halving and doubling
// from 4 finds 2 and stays.
TEST(ThreadGovernor, FindsTheBestOfSeveralCounts) {
  const auto machine = [](int n) { return n == 1 ? 1e-3 : n == 2 ? 0.55e-3 : n == 4 ? 1.5e-3 : 1.0; };
  ThreadGovernor g(4);
  const Outcome r = drive(g, 40'000, machine);
  EXPECT_EQ(r.last, 2);
  EXPECT_GT(g.steps_by_threads()[1], 39'000);
  EXPECT_EQ(g.steps_by_threads()[2], 0) << "3 is not a candidate: only halves and doubles are tried";
}

TEST(ThreadGovernor, OneThreadIsOneThread) {
  ThreadGovernor g(1);
  const Outcome r = drive(g, 1'000, loaded_machine);
  EXPECT_EQ(r.last, 1);
  EXPECT_EQ(r.trials, 0);
  EXPECT_DOUBLE_EQ(r.mean_threads, 1.0);
  EXPECT_THROW(ThreadGovernor(0), std::invalid_argument);
}

// The real counters: a reading over 0.2 s lies between 0 and the number of CPUs this process may use.
TEST(IdleCores, ReadsTheKernelCounters) {
  cc::drivers::IdleCores c;
  EXPECT_LT(c.sample(10.0), 0.0) << "no reading before min_s has passed";
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(200)) {
  }
  const double idle = c.sample(0.1);
  if (idle < 0) GTEST_SKIP() << "/proc/stat not readable here";
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  EXPECT_GE(idle, 0.0);
  EXPECT_LE(idle, CPU_COUNT(&set) - 0.5) << "this thread was busy the whole time: at most the other CPUs idle";
}

}  // namespace
