#pragma once
// Restart files ("checkpoints") of one run: the full state needed to continue it bit for bit.
//
// WHEN
//   --checkpoint-every-ms T: after the first step at or past every multiple of T of simulated time,
//   and once more when the run completes. Independently of T, an interrupted run (SIGINT/SIGTERM)
//   always writes one after its last step, so every interrupted run can be resumed.
//   Path: <stem>.restart next to the HDF5 output (<stem> = the --out path without ".h5").
//   Each write replaces the previous one atomically (<stem>.restart.tmp, fsync, rename): after a
//   crash the file is the previous complete checkpoint, never a torn one.
//
// WHAT (format 2, native byte order; a byte-order mark refuses a file from another architecture)
//   magic, format, cutcompare version, run fingerprint, then: solver time, step, dt, support
//   reactions and budgets; every array of Solver::state_arrays() (particle state and lagged rates,
//   by name); the body flags; the tool's save_state() arrays (FE tool: friction history); the run
//   loop's force accumulator, next sample and checkpoint times, max penetration, wall and loop time;
//   every force sample written so far and its depth-of-cut sample. A 64-bit FNV-1a checksum of all of it ends the file.
//
// RESTART (--restart FILE)
//   The run is rebuilt from the options, then the file is checked: magic/format/checksum (not a
//   restart file, or truncated/corrupt), version (only the version that wrote it reads it), the
//   fingerprint (every option that changes the numbers must be the same; only out, overwrite,
//   threads, quiet, frames, max-particles, checkpoint-every-ms may differ), particle count and body
//   flags (the scene). Any mismatch: std::invalid_argument with a message naming it (exit code 2,
//   before any output file is touched).
//   The continued run writes a NEW output file (--out; the usual overwrite rules apply): it starts
//   with every force sample of the checkpoint, so its /force series is the complete series of the
//   uninterrupted run, bit for bit; frames are those due after the restart time (frame numbering
//   restarts at 0000). Root attributes restarted_from, restart_step and restart_t_s say so.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "drivers/options.hpp"
#include "sph/solver.hpp"

namespace cc::drivers {

inline constexpr std::uint32_t kCheckpointFormat = 4;  // 3: + heat budget (issue 17); 4: + F_z (3D, issue 33)

// Sums of the per-step forces of the sample interval being accumulated [N, N m] and their step count.
struct ForceAccumulator {
  double fc = 0, ff = 0, fx = 0, fy = 0, mz = 0;
  double fz = 0;  // 3D runs only (0 in 2D)
  long n = 0;
  void add(double c, double f, double x, double y, double z) {
    fc += c; ff += f; fx += x; fy += y; mz += z; ++n;
  }
};

// Every force sample written so far [s, N, N m] and its depth-of-cut sample [m] (NaN where not measured).
struct ForceSeries {
  std::vector<double> t_s, Fc_N, Ff_N, Fx_N, Fy_N, torque_Nm, depth_of_cut_m;
  std::vector<double> q_tool_W, T_interface_K, T_tool_K;  // thermal runs only (format 3), else empty
  std::vector<double> Fz_N;                                // 3D runs only (format 4), else empty
};

// The run loop's own state: what a checkpoint keeps besides the solver's and the tool's.
struct LoopState {
  ForceAccumulator acc;
  double next_sample_s = 0, next_checkpoint_s = 0;  // simulated times [s]
  double max_penetration_m = 0;
  double wall_s = 0, loop_s = 0;  // wall time of the run (all its parts) and of its steps alone [s]
  ForceSeries series;             // depth_of_cut_m since format 2, the thermal series since format 3
};

struct RunCheckpoint {
  std::string version;      // cutcompare version that wrote it
  std::string fingerprint;  // run_fingerprint() of the run
  cc::sph::Solver::Scalars solver;
  std::vector<std::pair<std::string, std::vector<double>>> solver_arrays;
  std::vector<std::uint8_t> body;
  std::vector<std::pair<std::string, std::vector<double>>> tool_arrays;
  LoopState loop;
};

// <stem>.restart for the HDF5 path <stem>.h5.
std::string checkpoint_path(const std::string& h5_path);

// The options that decide the numbers of one planned run, one "key = value" per line: every option
// of options_to_toml() except those that may differ on restart, plus the run's tool and cf.
std::string run_fingerprint(const Options& o, const PlannedRun& run);

// Writes atomically (see WHEN). Throws std::runtime_error naming the path on any I/O error.
void write_checkpoint(const std::string& path, const RunCheckpoint& c);

// Reads and checks magic, format, byte order and checksum. Throws std::invalid_argument with a
// message naming the file and the problem.
RunCheckpoint read_checkpoint(const std::string& path);

// Refuses a checkpoint of another version or run: throws std::invalid_argument naming the file
// and the first difference (version, or the first option line that differs).
void check_compatible(const RunCheckpoint& c, const std::string& path, const std::string& fingerprint);

// Fills a checkpoint from / restores it into the solver and its tool. restore() checks particle
// count, body flags and array names and sizes (std::invalid_argument naming the file).
void capture_state(RunCheckpoint& c, cc::sph::Solver& solver, const cc::sph::Tool& tool);
void restore_state(const RunCheckpoint& c, const std::string& path, cc::sph::Solver& solver,
                   cc::sph::Tool& tool);

}  // namespace cc::drivers
