#pragma once
// How idle OpenMP threads wait at a barrier or between parallel regions (issue 18).
// libgomp spins for GOMP_SPINCOUNT iterations before it sleeps in the kernel; by default (no
// OMP_WAIT_POLICY) that is 300 000 iterations, a few hundred microseconds. On a machine with one
// other CPU-bound process, a thread that spins at a barrier keeps its core while the thread it waits
// for sits preempted in the run queue: measured 8 x slower with 2 threads than with 1 (docs/performance.md,
// "Wait policy"). A short spin keeps the quiet-machine speed (a barrier of a busy step is crossed
// within the spin) and yields the core quickly under load.
// libgomp reads these variables once, when it is loaded (before main), so setting them in main() has no
// effect on the running process: apply_wait_policy() sets the variable and re-executes the program
// (same pid, same arguments), once. A variable the user set is respected: no re-execution then.
#include <unistd.h>

#include <cstdlib>

namespace cc::drivers {

// Spin iterations before a waiting thread sleeps (libgomp GOMP_SPINCOUNT), see docs/performance.md.
inline constexpr const char* kSpinCount = "10000";

// Re-executes /proc/self/exe with GOMP_SPINCOUNT = kSpinCount unless the user set OMP_WAIT_POLICY or
// GOMP_SPINCOUNT (or the variable is already set by an earlier re-execution). Returns only if nothing
// was to be done or the re-execution failed (then the run goes on with the library's default policy).
inline void apply_wait_policy(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  if (::setenv("GOMP_SPINCOUNT", kSpinCount, 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  ::unsetenv("GOMP_SPINCOUNT");  // exec failed (no /proc): keep the environment as it was
}

}  // namespace cc::drivers
