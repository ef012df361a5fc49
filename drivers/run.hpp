#pragma once
// One simulation: scene + one tool model + solver loop + output. What the scene and the tool model
// are comes from their tables (drivers/scene.hpp, drivers/tool_model.hpp); this is the one place that
// puts them together with the solver and the file format.
//
// Force samples: every sample is the mean of the per-step force over one sample interval
// (--sample-us, default 0.5 us of simulated time; the last one may be shorter), stamped
// at the end of the interval. Fc, Ff follow docs/numerics.md §5.3 (Fc = -F.e_c, Ff = +F.e_f, F = force on
// the tool) for the full width b: per-unit-thickness forces times b.
//
// Exit codes (also the process exit codes of cutcompare): 0 completed, 2 bad input (before any
// simulation), 3 unstable (a health check stopped the run; the file holds everything up to then),
// 4 output error, 130 interrupted by SIGINT, 143 interrupted by SIGTERM.
#include <atomic>
#include <csignal>
#include <string>

#include "drivers/comparison.hpp"
#include "drivers/options.hpp"

namespace cc::drivers {

inline constexpr int kExitCompleted = 0;
inline constexpr int kExitUnstable = 3;
inline constexpr int kExitOutputError = 4;

// Set by the signal handler (SIGINT = 2, SIGTERM = 15); the loop finishes its step and stops.
std::atomic<int>& interrupt_signal();

struct RunResult {
  ComparisonRow row;          // the comparison-table row of this run
  std::string status;         // "completed", "interrupted", "unstable: ..."
  int exit_code = 0;
  std::string h5_path;        // where the data is
  long n_steps = 0;
  double dt_s = 0;
  double particle_steps_per_s = 0;
};

// Runs one planned simulation. Progress goes to stderr when it is a terminal and !opt.quiet.
// Throws std::invalid_argument for geometry that cannot be built (the caller maps it to exit 2)
// and std::runtime_error for output errors.
RunResult run_simulation(const Options& opt, const PlannedRun& plan);

}  // namespace cc::drivers
