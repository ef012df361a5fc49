#pragma once
// Where a run goes when --out is not given: a directory of its own, runs/<scene>-<UTC time>/ (a second
// run of the same command never meets the files of the first, so it needs no --overwrite and destroys
// nothing), and runs/latest, a symbolic link to the newest such directory, for the steps that read "the
// last run" (validation/plot_runs.py runs/latest).
#include <ctime>
#include <string>

namespace cc::drivers {

inline constexpr const char* kRunsRoot = "runs";

// "<scene>-YYYYMMDDTHHMMSSZ" for the UTC time `t`, e.g. "orthogonal-20261224T104512Z".
std::string run_directory_name(const std::string& scene, std::time_t t);
// <root>/<run_directory_name>, or the same with "-2", "-3", ... appended where that path exists already.
std::string new_run_directory(const std::string& root, const std::string& scene, std::time_t t);
// Creates `dir`, which must not exist yet (two runs never share one), and its parents. Throws
// std::runtime_error naming the directory.
void claim_run_directory(const std::string& dir);
// Points <parent of dir>/latest at `dir` (a relative link, replaced by rename, so a reader sees the old
// link or the new one). Returns "" or, where it cannot (e.g. latest is a real directory), a warning.
std::string point_latest(const std::string& dir);

}  // namespace cc::drivers
