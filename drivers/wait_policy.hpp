#pragma once
// How idle OpenMP threads wait at a barrier or between parallel regions (issue 18).
// libgomp spins for GOMP_SPINCOUNT iterations before it sleeps in the kernel; by default (no
// OMP_WAIT_POLICY) that is 300 000 iterations, a few hundred microseconds. On a machine with one
// other CPU-bound process, a thread that spins at a barrier keeps its core while the thread it waits
// for sits preempted in the run queue: measured 8-14 x slower with 2 threads than with 1
// (docs/performance.md, "Wait policy"). A bounded spin of 10 000 iterations still collapsed (0.77 x of
// one thread); the passive policy (sleep at once) did not.
// libgomp reads these variables once, when it is loaded (before main), so setting them in main() has no
// effect on the running process: apply_wait_policy() sets the variable and re-executes the program
// (same pid, same arguments), once. A variable the user set is respected: no re-execution then.
// Used with --thread-policy fixed only: the adaptive policy (thread_governor.hpp) keeps libgomp's spinning
// waits, 11-36 % faster on an idle machine, and drops to fewer threads while another process holds a core.
// (Choosing the passive policy at the start when the cores were busy was tried: under two competitors the
// governor could not tell one sleeping thread from two, docs/performance.md "Adaptive thread count".)
#include <strings.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace cc::drivers {

// The OpenMP wait policy the driver sets (OMP_WAIT_POLICY), see docs/performance.md.
inline constexpr const char* kWaitPolicy = "passive";

// Re-executes /proc/self/exe with OMP_WAIT_POLICY = kWaitPolicy unless the user set OMP_WAIT_POLICY or
// GOMP_SPINCOUNT (or the variable is already set by an earlier re-execution). Returns only if nothing
// was to be done or the re-execution failed (then the run goes on with the library's default policy).
inline void apply_wait_policy(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  if (::setenv("OMP_WAIT_POLICY", kWaitPolicy, 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  ::unsetenv("OMP_WAIT_POLICY");  // exec failed (no /proc): keep the environment as it was
}

// True unless waiting threads sleep at once (OMP_WAIT_POLICY=passive or GOMP_SPINCOUNT=0): what the
// adaptive thread count needs to know (spinning threads beyond the idle cores collapse, sleeping ones do not).
inline bool waits_spin() {
  const char* p = std::getenv("OMP_WAIT_POLICY");
  if (p != nullptr && ::strcasecmp(p, "passive") == 0) return false;
  const char* c = std::getenv("GOMP_SPINCOUNT");
  return !(c != nullptr && std::strcmp(c, "0") == 0);
}

}  // namespace cc::drivers
