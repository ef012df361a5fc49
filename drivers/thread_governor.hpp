#pragma once
// How many threads a run uses from step to step (issue 18, docs/performance.md "Adaptive thread count").
//
// The solver's results do not depend on the thread count (each particle is summed by one thread in a
// fixed order; block sums are added in block order), so a run may change the count between any two
// steps and still write the same bits. The governor uses that: it keeps the count that gives the
// shortest measured step. On an idle machine that is all the cores; on a machine where another process
// holds a core, threads that wait for a preempted partner make two threads slower than one, and the
// governor falls back to fewer. It finds out by trying: every so often it runs one short window of steps
// with the neighbouring count (half or double the current one, within 1 .. max) and switches when that
// window's mean step is shorter by more than `margin` twice in a row (one lucky window on a noisy machine
// does not switch). A trial that keeps the current count doubles the time to the next one (up to
// max_interval_s), a switch brings it back to first_interval_s. With spinning waits, a trial with more
// threads is skipped while the cores this process may use had less idle time than the added threads need
// (set_idle_cores(): another process holds them, and spinning threads would only wait for it).
//
// Wall times and idle-core counts are its only inputs, so the class is tested with made-up ones
// (tests/drivers/test_thread_governor.cpp); IdleCores measures the real ones.
#include <cstdint>
#include <vector>

namespace cc::drivers {

// --thread-policy: adaptive (ThreadGovernor) or fixed (always --threads; waits sleep, wait_policy.hpp).
enum class ThreadPolicy { Adaptive, Fixed };

class ThreadGovernor {
 public:
  struct Settings {
    double window_s = 0.01;          // a measuring window lasts at least this much wall time [s] ...
    int window_steps = 4;            // ... and at least this many steps
    double first_interval_s = 0.05;  // wall time [s] from a switch to the next trial (the first trial
                                     // follows the first window)
    double max_interval_s = 2.0;     // the longest wall time [s] between two trials
    double margin = 0.03;            // a trial count must be this much faster (relative) to be taken
    double give_up = 1.5;            // a trial ends early once its mean step is this many times the reference
    bool need_idle_cores = true;     // skip trials of more threads while no core is idle (spinning waits:
                                     // threads beyond the idle cores collapse; sleeping ones may still gain)
  };

  // max_threads >= 1 (--threads); a governor with max_threads 1 always answers 1.
  explicit ThreadGovernor(int max_threads);
  ThreadGovernor(int max_threads, const Settings& s);

  // The thread count for the next step.
  int threads() const { return trial_ > 0 ? trial_ : current_; }
  // The wall time [s] of the step just run with threads().
  void record(double step_s);
  // The idle cores (0 .. cores this process may use) measured over the last while, or < 0 if unknown.
  void set_idle_cores(double idle) { idle_ = idle; }
  // Before the first step, the idle cores measured while the run was set up (< 0: unknown). With
  // spinning waits (need_idle_cores), a machine without the idle time that max_threads - 1 added threads
  // need (half a core each, the rule of the trials) starts at one thread instead of max_threads: its
  // first window at all threads would run while the spinning threads wait for the other process (under
  // one competing process, res 10 SPH.NO.F: ~3 % of the run). The trials then add threads when cores
  // become idle. Unknown or enough idle time: max_threads, as before; after the first record(): no change.
  void start(double idle_cores);

  int max_threads() const { return max_; }
  long switches() const { return switches_; }  // changes of the chosen count
  long trials() const { return trials_; }      // windows run with a trial count
  // steps run with n threads, n = 1 .. max_threads (index n - 1)
  const std::vector<std::int64_t>& steps_by_threads() const { return steps_by_; }
  double mean_threads() const;  // step-weighted mean of the count used (0 before the first step)

 private:
  struct Window {
    double s = 0;
    int steps = 0;
    double mean() const { return steps > 0 ? s / steps : 0.0; }
  };
  int next_trial() const;

  Settings set_;
  int max_ = 1;
  int current_ = 1;   // the chosen count
  int trial_ = 0;     // the count of the running trial window, 0 when none runs
  bool try_down_ = true;  // the next trial halves the count (else doubles it), when both are possible
  bool confirming_ = false;  // the running trial repeats one that was faster
  double idle_ = -1.0;       // idle cores, < 0: unknown
  Window win_;        // the window being measured (at threads())
  double ref_ = 0;    // mean step [s] of the last complete window at current_ (0: none yet)
  double since_ = 0;  // wall time [s] run since the last decision
  double interval_ = 0;
  long switches_ = 0, trials_ = 0;
  std::vector<std::int64_t> steps_by_;
};

// Idle time of the CPUs this process may run on (sched_getaffinity), from the kernel's per-CPU counters
// (/proc/stat, 10 ms ticks): sample() returns the idle cores (idle + iowait share, summed over those
// CPUs) since the previous call, or -1 if the counters cannot be read or less than min_s passed.
class IdleCores {
 public:
  IdleCores();
  double sample(double min_s = 0.1);

 private:
  bool read(double& idle, double& total) const;
  std::vector<int> cpus_;
  double idle0_ = 0, total0_ = 0, t0_ = 0;
  bool ok_ = false;
};

}  // namespace cc::drivers
