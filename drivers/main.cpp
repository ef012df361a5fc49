// cutcompare: runs the orthogonal or rotational cut with the SPH tool (SPH.NO.F), the FE tool, or
// all of them, and prints a side-by-side comparison. Options: docs/cli.md; file format: docs/output.md.
#include <fcntl.h>
#include <omp.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "drivers/checkpoint.hpp"
#include "drivers/cli_help.hpp"
#include "drivers/comparison.hpp"
#include "drivers/options.hpp"
#include "drivers/output_h5.hpp"
#include "drivers/run.hpp"
#include "drivers/run_directory.hpp"
#include "drivers/text.hpp"
#include "drivers/wait_policy.hpp"

namespace {
extern "C" void on_signal(int sig) { cc::drivers::interrupt_signal().store(sig); }

// Refuses output names that exist but are not regular files (a device such as /dev/full, a FIFO):
// --overwrite would replace them by a rename. Then creates and removes a probe file, because for
// root access(2) says "writable" where creating a file fails (/proc).
void check_output_targets(const std::string& h5) {
  namespace fs = std::filesystem;
  const auto paths = cc::drivers::RunWriter::final_paths(h5);
  for (const std::string& p : {paths.h5, paths.xmf, paths.csv, cc::drivers::checkpoint_path(h5)}) {
    std::error_code ec;
    const fs::file_status st = fs::status(p, ec);
    if (fs::exists(st) && !fs::is_regular_file(st))
      throw std::runtime_error("output '" + p + "': exists and is not a regular file; choose another --out");
  }
  fs::path dir = fs::path(h5).parent_path();
  if (dir.empty()) dir = ".";
  const std::string probe = (dir / (".cutcompare-probe-" + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw std::runtime_error("output '" + h5 + "': cannot create a file in '" + dir.string() +
                             "': " + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

std::string table_stem(const cc::drivers::Options& o) {
  const auto runs = cc::drivers::planned_runs(o);
  const std::filesystem::path dir = std::filesystem::path(runs.front().out_path).parent_path();
  return (dir / (o.scene + "_comparison")).string();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace cc::drivers;
  const ParseResult pr = parse_options(argc, argv);
  if (pr.action == ParseResult::Action::Exit) {
    (pr.exit_code == 0 ? std::cout : std::cerr) << pr.message << (pr.message.empty() || pr.message.back() == '\n' ? "" : "\n");
    return pr.exit_code;
  }
  const Options& opt = pr.options;
  // several threads, a fixed count: a barrier wait that yields the core under load (re-executes once, see
  // wait_policy.hpp). The adaptive policy keeps the library's spinning waits and drops threads under load.
  if (opt.threads > 1 && opt.thread_policy == ThreadPolicy::Fixed) apply_wait_policy(argv);
  if (!opt.quiet)
    for (const auto& w : pr.warnings) std::cerr << wrap("warning: " + w, terminal_width(), 2) << "\n";
  omp_set_num_threads(opt.threads);
  // SIGINT/SIGTERM: the run finishes its step, writes a restart file, flushes, sets status
  // "interrupted" and exits 130/143. SA_RESETHAND: a second signal ends the process at once (the
  // output is then as after kill -9: readable up to the last flush, status "running").
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const std::vector<PlannedRun> runs = planned_runs(opt);
  // Every output location is checked before the first simulation starts.
  try {
    if (!opt.run_dir.empty()) claim_run_directory(opt.run_dir);
    for (const auto& r : runs) {
      std::filesystem::path dir = std::filesystem::path(r.out_path).parent_path();
      if (!dir.empty() && !std::filesystem::exists(dir)) std::filesystem::create_directories(dir);
      RunWriter::check_writable(r.out_path, opt.overwrite);
      check_output_targets(r.out_path);
    }
    if (runs.size() > 1 && !opt.overwrite)
      for (const char* ext : {".csv", ".md"})
        if (std::filesystem::exists(table_stem(opt) + ext))
          throw std::runtime_error("output '" + table_stem(opt) + ext +
                                   "': exists; use --overwrite to replace it or choose another --out");
  } catch (const std::exception& e) {
    std::cerr << "cutcompare: " << e.what() << "\n";
    if (!opt.run_dir.empty()) {
      std::error_code ec;
      std::filesystem::remove(opt.run_dir, ec);  // only if still empty: never a file of this or another run
    }
    return kExitBadInput;
  }
  if (!opt.run_dir.empty()) {
    if (const std::string w = point_latest(opt.run_dir); !w.empty() && !opt.quiet) std::cerr << "warning: " << w << "\n";
    if (!opt.quiet) std::cout << "output directory " << opt.run_dir << "/ (" << kRunsRoot << "/latest points to it)\n";
  }

  std::vector<ComparisonRow> rows;
  int worst = 0;
  for (const auto& r : runs) {
    if (const int sig = interrupt_signal().load()) {  // signal between two runs: start no other
      worst = 128 + sig;
      break;
    }
    RunResult res;
    try {
      res = run_simulation(opt, r);
    } catch (const std::invalid_argument& e) {
      std::cerr << "cutcompare: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "cutcompare: " << e.what() << "\n";
      return kExitOutputError;
    }
    rows.push_back(res.row);
    // two lines, so that each fits a terminal: the run, then its forces and its file
    std::printf("%s %s: %s, %ld steps of %.3g s, %.3g particle-steps/s, wall %.1f s\n  %s -> %s\n",
                opt.scene.c_str(), res.row.model.c_str(), res.status.c_str(), res.n_steps, res.dt_s,
                res.particle_steps_per_s, res.row.wall_s, mean_forces_text(res.row).c_str(), res.h5_path.c_str());
    std::fflush(stdout);
    if (res.exit_code != 0) {
      worst = res.exit_code;
      if (res.exit_code >= 128) break;  // interrupted: do not start the next run
    }
  }
  if (rows.size() > 1) {
    std::cout << "\n" << comparison_text(rows);
    const std::string stem = table_stem(opt);
    try {
      write_comparison_csv(stem + ".csv", rows);
      write_comparison_markdown(stem + ".md", rows);
      std::cout << "comparison (every column) written to " << stem << ".csv and .md\n";
    } catch (const std::exception& e) {
      std::cerr << "cutcompare: " << e.what() << "\n";
      if (worst == 0) worst = kExitOutputError;
    }
  }
  return worst;
}
