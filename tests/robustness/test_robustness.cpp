// Robustness of the cutcompare binary: SIGTERM/SIGINT, kill -9, checkpoint/restart, refused
// restart files, unwritable outputs. Every run is a child process (fork + execv) of the binary.
// Force series are compared EXACTLY (bit for bit): a restarted run must not differ from the
// uninterrupted one in any bit.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cutcompare_version.hpp"
#include "drivers/output_h5.hpp"

namespace {
namespace fs = std::filesystem;
using cc::drivers::RunReader;
using Clock = std::chrono::steady_clock;

const std::string kBinary = std::string(CC_BINARY_DIR) + "/drivers/cutcompare";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(CC_BINARY_DIR) / "test-output" / "robustness" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> v;
  for (std::string w; in >> w;) v.push_back(w);
  return v;
}

// Starts the binary with `args`; stdout and stderr go to `log`.
pid_t start(const std::string& args, const fs::path& log) {
  std::vector<std::string> a = split(args);
  a.insert(a.begin(), kBinary);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    std::FILE* f = std::fopen(log.c_str(), "w");
    if (f) {
      ::dup2(::fileno(f), 1);
      ::dup2(::fileno(f), 2);
    }
    ::execv(kBinary.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Exit code, or 1000 + signal number if the child was killed by a signal.
int wait_for(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 1000 + WTERMSIG(st) : -1;
}

bool still_running(pid_t pid) {
  int st = 0;
  return ::waitpid(pid, &st, WNOHANG) == 0;
}

int run(const std::string& args, const fs::path& log) { return wait_for(start(args, log)); }

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Starts a run, sends `sig` after `after_s` seconds of wall time; returns the exit code.
// Fails the test if the run had already ended (then it was too short to test anything).
int interrupt_after(const std::string& args, const fs::path& log, double after_s, int sig) {
  const pid_t pid = start(args, log);
  std::this_thread::sleep_for(std::chrono::duration<double>(after_s));
  EXPECT_TRUE(still_running(pid)) << "the run ended before the signal; make it longer: " << args;
  ::kill(pid, sig);
  return wait_for(pid);
}

std::vector<std::string> force_names(bool rotational, bool three_d = false) {
  std::vector<std::string> n = {"/force/t_s", "/force/Fc_N", "/force/Ff_N"};
  if (rotational)
    for (const char* s : {"/force/Fx_N", "/force/Fy_N", "/force/torque_Nm"}) n.push_back(s);
  if (three_d) n.push_back("/force/Fz_N");
  return n;
}

// Bitwise equality of two double series; the first `n` values only when n != npos.
void expect_bitwise_equal(const std::vector<double>& a, const std::vector<double>& b, const std::string& what,
                          std::size_t n = std::string::npos) {
  if (n == std::string::npos) {
    ASSERT_EQ(a.size(), b.size()) << what;
    n = a.size();
  }
  ASSERT_LE(n, a.size()) << what;
  ASSERT_LE(n, b.size()) << what;
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t x, y;
    std::memcpy(&x, &a[k], 8);
    std::memcpy(&y, &b[k], 8);
    ASSERT_EQ(x, y) << what << " differs at sample " << k << ": " << a[k] << " vs " << b[k];
  }
}

struct Case {
  std::string name, args;
  bool rotational;
  double t_signal_s;  // wall time before each signal
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Restart : public ::testing::TestWithParam<Case> {};

// SIGTERM -> 143, SIGINT -> 130, status "interrupted", restart file written; a restart of a restart
// completes with the force series of the uninterrupted run, bit for bit.
TEST_P(Restart, SignalsThenRestartOfRestartIsBitIdentical) {
  const Case c = GetParam();
  const fs::path d = fresh_dir("restart_" + c.name);
  const std::string base = c.args + " --resolution 4 --frames 2 --quiet --threads 1 --out ";
  ASSERT_EQ(run(base + (d / "ref.h5").string(), d / "ref.log"), 0) << slurp(d / "ref.log");

  // leg 1: SIGTERM
  EXPECT_EQ(interrupt_after(base + (d / "a.h5").string(), d / "a.log", c.t_signal_s, SIGTERM), 143)
      << slurp(d / "a.log");
  {
    RunReader r((d / "a.h5").string());
    EXPECT_EQ(r.attribute_string("status"), "interrupted");
    const auto t = r.read_doubles("/force/t_s");
    ASSERT_GT(t.size(), 0u) << "no force samples before the signal";
    RunReader ref((d / "ref.h5").string());
    ASSERT_LT(t.size(), ref.read_doubles("/force/t_s").size());
    // every sample up to the signal is in the file, and equal to the uninterrupted run's
    for (const auto& n : force_names(c.rotational, c.args.find("--dimension 3") != std::string::npos))
      expect_bitwise_equal(r.read_doubles(n), ref.read_doubles(n), n, t.size());
  }
  ASSERT_TRUE(fs::exists(d / "a.restart"));
  // leg 2: restart, SIGINT
  EXPECT_EQ(interrupt_after(base + (d / "b.h5").string() + " --restart " + (d / "a.restart").string(),
                            d / "b.log", c.t_signal_s, SIGINT),
            130)
      << slurp(d / "b.log");
  EXPECT_EQ(RunReader((d / "b.h5").string()).attribute_string("status"), "interrupted");
  ASSERT_TRUE(fs::exists(d / "b.restart"));
  // leg 3: restart of the restart, to the end
  ASSERT_EQ(run(base + (d / "c.h5").string() + " --restart " + (d / "b.restart").string(), d / "c.log"), 0)
      << slurp(d / "c.log");
  RunReader ref((d / "ref.h5").string()), out((d / "c.h5").string());
  EXPECT_EQ(out.attribute_string("status"), "completed");
  EXPECT_EQ(out.attribute_string("restarted_from"), (d / "b.restart").string());
  EXPECT_GT(out.attribute_long("restart_step"), 0);
  EXPECT_EQ(out.attribute_long("n_steps"), ref.attribute_long("n_steps"));
  for (const auto& n : force_names(c.rotational, c.args.find("--dimension 3") != std::string::npos)) expect_bitwise_equal(out.read_doubles(n), ref.read_doubles(n), n);
  EXPECT_DOUBLE_EQ(out.attribute_double("Fc_mean_N"), ref.attribute_double("Fc_mean_N"));
  EXPECT_DOUBLE_EQ(out.attribute_double("energy_error"), ref.attribute_double("energy_error"));
  // the last frame (final state) is the same particle state
  const auto fr = ref.frame_groups(), fo = out.frame_groups();
  ASSERT_FALSE(fr.empty());
  ASSERT_FALSE(fo.empty());
  expect_bitwise_equal(out.read_doubles("/frames/" + fo.back() + "/x_m"),
                       ref.read_doubles("/frames/" + fr.back() + "/x_m"), "final positions");
  expect_bitwise_equal(out.read_doubles("/frames/" + fo.back() + "/tool_outline_m"),
                       ref.read_doubles("/frames/" + fr.back() + "/tool_outline_m"), "final tool outline");
  // the t = 0 frame is the uninterrupted run's first; a file continued after step 0 starts later
  EXPECT_EQ(ref.object_attribute_double("/frames/" + fr.front(), "t_s"), 0.0);
  EXPECT_GT(out.object_attribute_double("/frames/" + fo.front(), "t_s"), 0.0);
  // the CSV too (it prints %.17g: equal text means equal doubles)
  EXPECT_EQ(slurp(d / "c_force.csv"), slurp(d / "ref_force.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Tools, Restart,
    // Runs last 5.7 s (SPH.NO.F) and 7.0 s (FE) on an idle machine (2026-12-22 build; longer when loaded),
    // so that both signals, 1 s after each start, arrive while the run is still going: the restarted leg
    // resumes after >= 1 s of work and still has >= 3 s left. (At 0.15 ms the SPH.NO.F run had become
    // 1.9 s long, and its restarted leg ended before the signal.)
    ::testing::Values(Case{"orthogonal_fem_cf017", "--tool fem --cf 0.17 --t-end-ms 0.3", false, 1.0},
                      Case{"orthogonal_sph", "--tool sph --t-end-ms 0.3", false, 1.0},
                      // 3D (issue 33): the slab's z state and the FE tool's z friction history restart bit for bit.
                      // 0.05 ms: 6-8 s here (2026-12-25); at 0.02 ms the FE run was 1.9 s long on the CI
                      // machine and its restarted leg ended before the signal.
                      Case{"orthogonal3d_fem_cf017", "--dimension 3 --tool fem --cf 0.17 --t-end-ms 0.05", false, 1.0},
                      Case{"orthogonal3d_sph", "--dimension 3 --tool sph --t-end-ms 0.05", false, 1.0},
                      // 3D with heat conduction and JC: temperatures, damage and the lumped FE tool's temperature
                      Case{"orthogonal3d_fem_cf017_jc_conduction",
                           "--dimension 3 --tool fem --cf 0.17 --material jc --damage jc --thermal conduction --t-end-ms 0.05",
                           false, 1.0}),
    [](const auto& info) { return info.param.name; });

// kill -9: the HDF5 file opens, status "running", the force series up to the last flush (every 2 s
// of wall time) is there, chunked and extendible; the periodic checkpoint resumes the run exactly.
TEST(CrashSafety, KillNineLeavesReadableFileAndCheckpointResumes) {
  const fs::path d = fresh_dir("kill9");
  const std::string base =
      // ~15 s on an idle machine: well past the 2.8 s wait below whatever the machine's speed
      "--tool fem --cf 0.17 --length-mm 5 --t-end-ms 0.3 --resolution 4 --frames 0 --quiet --threads 1 --out ";
  const pid_t pid = start(base + (d / "a.h5").string() + " --checkpoint-every-ms 0.01", d / "a.log");
  const auto t0 = Clock::now();
  // past the first periodic flush (2 s after the start of the loop) and the first checkpoint
  while (Clock::now() - t0 < std::chrono::milliseconds(2800) || !fs::exists(d / "a.restart")) {
    ASSERT_TRUE(still_running(pid)) << "the run ended before kill -9: " << slurp(d / "a.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_for(pid), 1000 + SIGKILL);

  std::size_t n_flushed = 0;
  {
    RunReader r((d / "a.h5").string());
    EXPECT_EQ(r.attribute_string("status"), "running");
    EXPECT_FALSE(r.has_attribute("n_steps")) << "written only at the end of a run";
    const auto t = r.read_doubles("/force/t_s");
    n_flushed = t.size();
    EXPECT_GT(n_flushed, 0u) << "nothing flushed after 2.8 s";
    for (std::size_t k = 1; k < t.size(); ++k) ASSERT_GT(t[k], t[k - 1]);
    EXPECT_TRUE(r.chunked("/force/Fc_N"));
    EXPECT_EQ(r.max_shape("/force/Fc_N").at(0), ~0ull);  // H5S_UNLIMITED
    EXPECT_EQ(r.read_doubles("/force/Fc_N").size(), n_flushed);
  }
  // the CSV holds the same samples (written by the same flush)
  std::ifstream csv(d / "a_force.csv");
  std::size_t rows = 0;
  for (std::string l; std::getline(csv, l);) ++rows;
  EXPECT_EQ(rows, n_flushed + 1);
  EXPECT_FALSE(fs::exists(d / "a.restart.tmp")) << "a torn checkpoint was left behind";

  // resume from the last periodic checkpoint; compare with the uninterrupted run
  ASSERT_EQ(run(base + (d / "ref.h5").string(), d / "ref.log"), 0) << slurp(d / "ref.log");
  ASSERT_EQ(run(base + (d / "b.h5").string() + " --restart " + (d / "a.restart").string(), d / "b.log"), 0)
      << slurp(d / "b.log");
  RunReader ref((d / "ref.h5").string()), a((d / "a.h5").string()), b((d / "b.h5").string());
  for (const auto& n : force_names(false)) {
    expect_bitwise_equal(b.read_doubles(n), ref.read_doubles(n), n);
    expect_bitwise_equal(a.read_doubles(n), ref.read_doubles(n), n + " (flushed before kill -9)", n_flushed);
  }
}

// A restart file that does not belong to the run is refused up front: exit 2, a message naming the
// problem, and no output file created.
TEST(RestartRefused, OtherRunVersionOrCorruptFile) {
  const fs::path d = fresh_dir("refused");
  const std::string base = "--tool fem --cf 0.17 --t-end-ms 0.004 --resolution 4 --frames 0 --quiet --threads 1";
  // a completed short run with a checkpoint every 0.002 ms gives a restart file
  ASSERT_EQ(run(base + " --checkpoint-every-ms 0.002 --out " + (d / "a.h5").string(), d / "a.log"), 0)
      << slurp(d / "a.log");
  const fs::path ck = d / "a.restart";
  ASSERT_TRUE(fs::exists(ck));
  const std::string bytes = slurp(ck);

  auto refused = [&](const std::string& args, const std::string& expect, const std::string& label) {
    const fs::path out = d / ("x_" + label + ".h5");
    const int rc = run(args + " --out " + out.string(), d / (label + ".log"));
    const std::string log = slurp(d / (label + ".log"));
    EXPECT_EQ(rc, 2) << label << ": " << log;
    EXPECT_NE(log.find(expect), std::string::npos) << label << ": expected '" << expect << "' in: " << log;
    EXPECT_FALSE(fs::exists(out)) << label << ": an output file was created";
  };
  // the same run restarts fine (control)
  EXPECT_EQ(run(base + " --restart " + ck.string() + " --out " + (d / "ok.h5").string(), d / "ok.log"), 0)
      << slurp(d / "ok.log");
  refused(base.substr(0, base.find("--cf")) + "--cf 0.3" + base.substr(base.find(" --t-end")) + " --restart " +
              ck.string(),
          "run cf = 0.17", "other_cf");
  refused("--tool sph --t-end-ms 0.004 --resolution 4 --quiet --restart " + ck.string(), "belongs to another run",
          "other_tool");
  refused("--tool fem --cf 0.17 --t-end-ms 0.004 --resolution 5 --quiet --restart " + ck.string(), "resolution = 4",
          "other_resolution");
  refused(base + " --xsph 0.4 --restart " + ck.string(), "xsph = 0.5", "other_xsph");
  refused("--scene rotational --tool fem --cf 0.17 --t-end-ms 0.004 --resolution 4 --quiet --restart " + ck.string(),
          "belongs to another run", "other_scene");
  refused("--tool all --t-end-ms 0.004 --resolution 4 --quiet --restart " + ck.string(), "continues one run",
          "tool_all");
  refused(base + " --restart " + (d / "missing.restart").string(), "no such file", "missing");

  auto write = [](const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; };
  write(d / "garbage.restart", "this is not a restart file, but a TOML one = 1\n");
  refused(base + " --restart " + (d / "garbage.restart").string(), "is not a cutcompare restart file", "garbage");
  write(d / "truncated.restart", bytes.substr(0, bytes.size() / 2));
  refused(base + " --restart " + (d / "truncated.restart").string(), "truncated or corrupt", "truncated");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  write(d / "flipped.restart", flipped);
  refused(base + " --restart " + (d / "flipped.restart").string(), "truncated or corrupt", "flipped");
  // another version: patch the version string and fix the checksum, so only the version differs
  std::string other = bytes;
  const std::string v = CUTCOMPARE_VERSION;
  const auto at = other.find(v);
  ASSERT_NE(at, std::string::npos);
  other.replace(at, v.size(), std::string(v.size(), '9'));
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i + 8 < other.size(); ++i) {
    h ^= static_cast<unsigned char>(other[i]);
    h *= 1099511628211ull;
  }
  std::memcpy(other.data() + other.size() - 8, &h, 8);
  write(d / "version.restart", other);
  refused(base + " --restart " + (d / "version.restart").string(), "was written by cutcompare 9", "version");
  // the restart file itself was never changed by the refused runs
  EXPECT_EQ(slurp(ck), bytes);
}

// Unwritable output locations are refused before anything runs (exit 2), existing files untouched.
TEST(HostileOutput, UnwritableLocationsAreRefused) {
  const fs::path d = fresh_dir("unwritable");
  const std::string base = "--tool fem --cf 0 --t-end-ms 0.004 --resolution 4 --frames 0 --quiet --threads 1";
  struct Bad {
    std::string out, expect;
  };
  for (const Bad& b : {Bad{"/dev/full", "exists"}, Bad{"/dev/full/run.h5", "/dev/full"},
                       Bad{"/proc/cc_robustness/run.h5", "/proc/cc_robustness"}, Bad{"/proc/run.h5", "/proc"},
                       Bad{(d / "file.txt/run.h5").string(), "file.txt"}}) {
    if (b.out.find("file.txt") != std::string::npos) std::ofstream(d / "file.txt") << "keep me\n";
    const int rc = run(base + " --out " + b.out, d / "log.txt");
    const std::string log = slurp(d / "log.txt");
    EXPECT_EQ(rc, 2) << b.out << ": " << log;
    EXPECT_NE(log.find(b.expect), std::string::npos) << b.out << ": " << log;
  }
  EXPECT_EQ(slurp(d / "file.txt"), "keep me\n");
  // with --overwrite, a name that is not a regular file (device, FIFO) is never replaced
  const fs::path fifo = d / "fifo.h5";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int rc = run(base + " --overwrite --out " + fifo.string(), d / "log.txt");
  EXPECT_EQ(rc, 2) << slurp(d / "log.txt");
  EXPECT_NE(slurp(d / "log.txt").find("not a regular file"), std::string::npos) << slurp(d / "log.txt");
  EXPECT_TRUE(fs::is_fifo(fifo));
}

}  // namespace
