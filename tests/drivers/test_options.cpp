// Tests of the command-line / config layer (drivers/options.*).
//
// The main test is a table: each row is one invocation, the expected action and exit code, the substrings the
// message must contain (the field name and, for range errors, the allowed range) and the reason for the row.
// Further tests cover the config file, the documented defaults (docs/scenes.md), --help, --version,
// provenance TOML round trip, output naming and the size guard.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cutcompare_git.hpp"
#include "cutcompare_version.hpp"
#include "drivers/cli_help.hpp"
#include "drivers/options.hpp"
#include "drivers/scene.hpp"

namespace fs = std::filesystem;
using cc::drivers::Options;
using cc::drivers::ParseResult;
using cc::drivers::Support;
using Action = ParseResult::Action;

namespace {

ParseResult parse(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"cutcompare"};
  for (const auto& a : args) argv.push_back(a.c_str());
  return cc::drivers::parse_options(static_cast<int>(argv.size()), argv.data());
}

// Every test runs in its own empty directory, so default outputs (runs/...) never exist beforehand.
class OptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    old_cwd_ = fs::current_path();
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    dir_ = fs::temp_directory_path() / ("cc_test_options_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::current_path(dir_);
  }
  void TearDown() override {
    fs::current_path(old_cwd_);
    fs::remove_all(dir_);
  }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path old_cwd_, dir_;
};

struct Row {
  std::vector<std::string> args;
  Action action;
  int code;
  std::vector<std::string> must_contain;  // substrings of the message
  const char* reason;
};

const std::vector<Row> kTable = {
    // ---- valid invocations ----------------------------------------------------------------------------------
    {{}, Action::Run, 0, {}, "no arguments: the paper's orthogonal scene with every tool"},
    {{"--scene", "rotational"}, Action::Run, 0, {}, "the second reference scene"},
    {{"--tool", "sph"}, Action::Run, 0, {}, "SPH tool alone, no friction coefficient needed"},
    {{"--tool", "fem", "--cf", "0"}, Action::Run, 0, {}, "frictionless FE tool: CF = 0 is the lower bound"},
    {{"--tool", "fem", "--cf", "2"}, Action::Run, 0, {}, "CF = 2 is the upper bound, inclusive"},
    {{"--tool", "all", "--cf", "0,0.17,0.5"}, Action::Run, 0, {}, "a comma list of CFs with --tool all"},
    {{"--cf", " 0 , 0.3 "}, Action::Run, 0, {}, "blanks around list entries are tolerated"},
    {{"--resolution", "4", "--length-mm", "4.8"}, Action::Run, 0, {}, "lowest resolution (coarse dx needs a longer block)"},
    {{"--resolution", "200"}, Action::Run, 0, {}, "highest allowed resolution still passes the size guard"},
    {{"--cfl", "2"}, Action::Run, 0, {}, "CFL past the stable limit is accepted for the stability study"},
    {{"--kernel", "wendland", "--h-over-dx", "2.5", "--length-mm", "4.6"}, Action::Run, 0, {}, "other kernel, widest h/dx"},
    {{"--h-over-dx", "1.0"}, Action::Run, 0, {}, "narrowest h/dx is inclusive"},
    {{"--precision", "mixed"}, Action::Run, 0, {}, "single-precision pair terms (issue 35)"},
    {{"--feed-mm=0.2"}, Action::Run, 0, {}, "--opt=value spelling"},
    {{"--feed-mm", "+0.3"}, Action::Run, 0, {}, "explicit plus sign"},
    {{"--edge-radius-um", "20"}, Action::Run, 0, {}, "rounded edge smaller than the feed"},
    {{"--t-end-ms", "0.05"}, Action::Run, 0, {}, "shorter run (first velocity snapshot of Fig. 7)"},
    {{"--scene", "rotational", "--tip-speed-m-s", "30", "--radial-depth-mm", "0.1", "--tool-radius-mm", "5"},
     Action::Run, 0, {}, "rotational parameters with the rotational scene"},
    {{"--scene", "rotational", "--t-end-ms", "0.1"}, Action::Run, 0, {}, "part of the engagement only"},
    {{"--frames", "0", "--threads", "1", "--quiet", "--overwrite"}, Action::Run, 0, {}, "output/run switches"},
    {{"--xsph", "0", "--art-stress", "0", "--av-alpha", "0", "--av-beta", "0"}, Action::Run, 0, {},
     "stabilisation terms switched off for studies"},
    {{"--continuity", "mass", "--gradient-correction", "--health-every", "1"}, Action::Run, 0, {},
     "solver variants"},
    {{"--rake-deg", "-10", "--ramp-us", "0"}, Action::Run, 0, {}, "negative rake and no ramp are legal"},
    {{"--rake-deg", "-40"}, Action::Run, 0, {}, "a strongly negative rake (the tool starts further back)"},
    {{"--rake-deg", "65"}, Action::Run, 0, {}, "rake 65 deg: the profile builds it (wedge 18 deg)"},
    {{"--resolution", "6"}, Action::Run, 0, {}, "a coarse trial needs no --length-mm (the length follows the cut)"},
    {{"--support", "right", "--sph-tool-state", "extrapolated", "--sph-tool-viscosity", "off"}, Action::Run, 0, {},
     "the paper's support and the other SPH.NO.F wall rules"},
    {{"--width-mm", "2", "--penalty-alpha", "3.9"}, Action::Run, 0, {}, "width and penalty inside the range"},
    {{"--out", "x/y.h5", "--tool", "sph"}, Action::Run, 0, {}, "custom output file"},
    {{"--help"}, Action::Exit, 0, {"--resolution", "--cf"}, "help is a successful exit with the text"},
    {{"-h"}, Action::Exit, 0, {"--scene"}, "short help"},
    {{"--version"}, Action::Exit, 0, {CUTCOMPARE_VERSION}, "version is a successful exit"},
    {{"--print-config", "--resolution", "12"}, Action::Exit, 0, {"resolution = 12"}, "resolved options as TOML"},

    // ---- invalid: unknown / malformed command line ----------------------------------------------------------
    {{"--bogus"}, Action::Exit, 2, {"--bogus"}, "unknown option is named"},
    {{"stray"}, Action::Exit, 2, {"stray"}, "positional arguments are not accepted"},
    {{"--resolution"}, Action::Exit, 2, {"--resolution"}, "option without its value"},
    {{"--feed-mm", "0.3", "--feed-mm", "0.4"}, Action::Exit, 2, {"--feed-mm", "more than once"}, "an option given twice"},
    // ---- invalid: type / range ------------------------------------------------------------------------------
    {{"--resolution", "abc"}, Action::Exit, 2, {"--resolution", "integer", "[4, 200]"}, "non-numeric integer"},
    {{"--resolution", "10.5"}, Action::Exit, 2, {"--resolution", "integer", "[4, 200]"}, "fraction for an integer"},
    {{"--resolution", "3"}, Action::Exit, 2, {"--resolution", "[4, 200]"}, "below the allowed range"},
    {{"--resolution", "201"}, Action::Exit, 2, {"--resolution", "[4, 200]"}, "above the allowed range"},
    {{"--feed-mm", "nan"}, Action::Exit, 2, {"--feed-mm", "(0, 10] mm", "nan"}, "NaN is never a valid value"},
    {{"--feed-mm", "inf"}, Action::Exit, 2, {"--feed-mm", "(0, 10] mm"}, "infinity is never a valid value"},
    {{"--feed-mm", "1e400"}, Action::Exit, 2, {"--feed-mm", "(0, 10] mm"}, "overflowing number"},
    {{"--feed-mm=-0.4"}, Action::Exit, 2, {"--feed-mm", "(0, 10] mm"}, "negative feed"},
    {{"--feed-mm", "0"}, Action::Exit, 2, {"--feed-mm", "(0, 10] mm"}, "zero feed: the open lower bound"},
    {{"--feed-mm", "0.4mm"}, Action::Exit, 2, {"--feed-mm", "0.4mm"}, "units are not part of the value"},
    {{"--feed-mm", ""}, Action::Exit, 2, {"--feed-mm"}, "empty value"},
    {{"--speed-m-min", "abc"}, Action::Exit, 2, {"--speed-m-min", "(0, 10000] m/min"}, "non-numeric speed"},
    {{"--rake-deg", "95"}, Action::Exit, 2, {"--rake-deg", "(-45, 90) deg"}, "rake of 90 deg or more"},
    {{"--clearance-deg", "0"}, Action::Exit, 2, {"--clearance-deg", "(0, 45] deg"}, "no clearance: flank rubs"},
    {{"--clearance-deg=-3"}, Action::Exit, 2, {"--clearance-deg", "(0, 45] deg"}, "negative clearance"},
    {{"--edge-radius-um=-1"}, Action::Exit, 2, {"--edge-radius-um", "[0, 1000] um"}, "negative edge radius"},
    {{"--width-mm", "0"}, Action::Exit, 2, {"--width-mm", "(0, 1000] mm"}, "zero width"},
    {{"--length-mm", "-3"}, Action::Exit, 2, {"--length-mm", "(0, 1000] mm"}, "negative length"},
    {{"--scene", "diagonal"}, Action::Exit, 2, {"--scene", "orthogonal or rotational"}, "unknown scene"},
    {{"--tool", "both"}, Action::Exit, 2, {"--tool", "sph or fem or all"}, "unknown tool"},
    {{"--kernel", "gauss"}, Action::Exit, 2, {"--kernel", "cubic or wendland"}, "unknown kernel"},
    {{"--continuity", "x"}, Action::Exit, 2, {"--continuity", "volume or mass"}, "unknown continuity form"},
    {{"--precision", "single"}, Action::Exit, 2, {"--precision", "double or mixed"}, "unknown precision"},
    {{"--cf", "2.5"}, Action::Exit, 2, {"--cf", "[0, 2]"}, "CF above 2"},
    {{"--cf", "-0.1"}, Action::Exit, 2, {"--cf", "[0, 2]"}, "negative CF"},
    {{"--cf", "0,,0.17"}, Action::Exit, 2, {"--cf", "empty entry"}, "empty list entry"},
    {{"--cf", "0.1,abc"}, Action::Exit, 2, {"--cf", "abc"}, "non-numeric list entry"},
    {{"--cf", "0.17,0.17"}, Action::Exit, 2, {"--cf", "twice"}, "duplicate CF would overwrite its own output"},
    {{"--tool", "fem", "--cf", "0,0.17"}, Action::Exit, 2, {"--cf", "one coefficient", "--tool all"},
     "a list needs --tool all"},
    {{"--tool", "sph", "--cf", "0.1"}, Action::Exit, 2, {"--cf", "--tool sph"}, "CF means nothing to SPH.NO.F"},
    {{"--cf", "0.1", "--tool", "sph"}, Action::Exit, 2, {"--cf", "--tool sph"}, "same, other order"},
    {{"--tool", "sph", "--penalty-alpha", "0.3"}, Action::Exit, 2, {"--penalty-alpha", "only to the FE tool"},
     "the SPH tool has no contact penalty (was accepted and silently ignored)"},
    {{"--contact-query", "exact", "--tool", "sph"}, Action::Exit, 2, {"--contact-query", "only to the FE tool"},
     "the SPH tool has no proximity query (was accepted and silently ignored)"},
    {{"--t-end-ms", "0"}, Action::Exit, 2, {"--t-end-ms", "(0, 100] ms"}, "zero simulated time"},
    {{"--t-end-ms", "-1"}, Action::Exit, 2, {"--t-end-ms", "(0, 100] ms"}, "negative simulated time"},
    {{"--cfl", "0"}, Action::Exit, 2, {"--cfl", "(0, 2]"}, "zero CFL never advances"},
    {{"--cfl", "2.1"}, Action::Exit, 2, {"--cfl", "(0, 2]"}, "CFL above the study range"},
    {{"--h-over-dx", "0.9"}, Action::Exit, 2, {"--h-over-dx", "[1, 2.5]"}, "too few neighbours"},
    {{"--xsph", "1.5"}, Action::Exit, 2, {"--xsph", "[0, 1]"}, "XSPH above 1"},
    {{"--art-stress", "-0.1"}, Action::Exit, 2, {"--art-stress", "[0, 1]"}, "negative artificial stress"},
    {{"--av-alpha", "nan"}, Action::Exit, 2, {"--av-alpha", "[0, 10]"}, "NaN viscosity"},
    {{"--penalty-alpha", "0"}, Action::Exit, 2, {"--penalty-alpha", "(0, 4)"}, "zero penalty: no contact"},
    {{"--penalty-alpha", "4"}, Action::Exit, 2, {"--penalty-alpha", "(0, 4)"}, "open upper bound"},
    {{"--ramp-us", "-1"}, Action::Exit, 2, {"--ramp-us", "[0, 1000] us"}, "negative ramp"},
    {{"--out", "runs/a\xff.h5"}, Action::Exit, 2, {"--out", "UTF-8", "byte 7"},
     "a path that is not UTF-8 cannot go into the provenance TOML (found by the fuzzer)"},
    {{"--out", "runs/\xc3\xa9t\xc3\xa9"}, Action::Run, 0, {}, "a UTF-8 path (directory) with accents is fine"},
    {{"--rho-ratio-min", "1"}, Action::Exit, 2, {"--rho-ratio-min", "(0, 1)"}, "a lower bound of 1 stops every run"},
    {{"--rho-ratio-min", "0"}, Action::Exit, 2, {"--rho-ratio-min", "(0, 1)"}, "a lower bound of 0 checks nothing"},
    {{"--rho-ratio-max", "1"}, Action::Exit, 2, {"--rho-ratio-max", "(1, 10]"}, "an upper bound of 1 stops every run"},
    {{"--threads", "0"}, Action::Exit, 2, {"--threads", "[1, 256]"}, "zero threads"},
    {{"--threads", "257"}, Action::Exit, 2, {"--threads", "[1, 256]"}, "too many threads"},
    {{"--frames", "-1"}, Action::Exit, 2, {"--frames", "[0, 100000]"}, "negative frame count"},
    {{"--health-every", "0"}, Action::Exit, 2, {"--health-every", "[1, 1000000]"}, "health checks every 0 steps"},
    {{"--config", ""}, Action::Exit, 2, {"--config"}, "empty config path"},
    {{"--config", "does_not_exist.toml"}, Action::Exit, 2, {"--config", "does_not_exist.toml", "cannot read"},
     "unreadable config file"},
    // ---- invalid: option of the other scene -----------------------------------------------------------------
    {{"--scene", "rotational", "--feed-mm", "0.3"}, Action::Exit, 2, {"--feed-mm", "--scene orthogonal"},
     "feed is not the radial depth"},
    {{"--scene", "rotational", "--ramp-us", "5"}, Action::Exit, 2, {"--ramp-us", "--scene orthogonal"},
     "the rotational tool starts at full speed: a ramp would be silently ignored"},
    {{"--speed-m-min", "800", "--scene", "rotational"}, Action::Exit, 2, {"--speed-m-min", "--scene orthogonal"},
     "cutting speed of the other scene"},
    {{"--tip-speed-m-s", "20"}, Action::Exit, 2, {"--tip-speed-m-s", "--scene rotational"},
     "tip speed with the orthogonal scene"},
    // ---- invalid: geometry ----------------------------------------------------------------------------------
    {{"--rake-deg", "80"}, Action::Exit, 2, {"--rake-deg", "--clearance-deg", "wedge", "5 deg"},
     "wedge angle 3 deg is too thin"},
    {{"--edge-radius-um", "400"}, Action::Exit, 2, {"--edge-radius-um", "--feed-mm"}, "edge radius = feed"},
    {{"--feed-mm", "1"}, Action::Exit, 2, {"--feed-mm", "--height-mm"}, "feed equals the workpiece height"},
    {{"--height-mm", "0.45"}, Action::Exit, 2, {"--height-mm", "below the cut"}, "no material under the cut"},
    {{"--length-mm", "2"}, Action::Exit, 2, {"--length-mm", "too short", "--speed-m-min"},
     "the tool would run out of workpiece"},
    {{"--scene", "rotational", "--tool-radius-mm", "0.4"}, Action::Exit, 2,
     {"--tool-radius-mm", "twice --radial-depth-mm"}, "tip circle too small to dip in and leave again"},
    {{"--h-over-dx", "2.5", "--length-mm", "3"}, Action::Exit, 2, {"--length-mm", "--length-mm >= "},
     "a wide kernel needs more clearance from the fixed end; the message gives the length to use"},
    {{"--support", "bottom"}, Action::Exit, 2, {"--support", "right or right-bottom"}, "unknown support"},
    {{"--tool", "fem", "--sph-tool-state", "extrapolated"}, Action::Exit, 2, {"--sph-tool-state", "SPH.NO.F"},
     "a wall-state rule of the SPH tool with the FE tool only"},
    {{"--sph-tool-viscosity", "maybe"}, Action::Exit, 2, {"--sph-tool-viscosity", "on or off"}, "not on/off"},
    {{"--rake-deg", "80", "--clearance-deg", "4", "--edge-radius-um", "100"}, Action::Exit, 2,
     {"--edge-radius-um", "tool profile cannot be built"}, "edge arc longer than the flank (wedge 6 deg)"},
    {{"--scene", "rotational", "--edge-radius-um", "200"}, Action::Exit, 2, {"--edge-radius-um",
     "--radial-depth-mm"}, "edge radius = radial depth"},
    {{"--ramp-us", "300"}, Action::Exit, 2, {"--ramp-us", "--t-end-ms"}, "ramp longer than the run"},
    {{"--out", "runs/all.h5"}, Action::Exit, 2, {"--out", "directory"}, "--tool all writes several files"},
    // ---- invalid: size guard --------------------------------------------------------------------------------
    {{"--resolution", "200", "--length-mm", "1000"}, Action::Exit, 2, {"particles", "--max-particles", "GiB"},
     "hundreds of millions of particles"},
    {{"--max-particles", "1e12", "--resolution", "200", "--length-mm", "1000", "--height-mm", "1000"},
     Action::Exit, 2, {"GiB", "MemAvailable"}, "far more memory than any machine has"},
    {{"--max-particles", "0"}, Action::Exit, 2, {"--max-particles", "[1, 1e+12]"}, "zero particle limit"},
    // ---- heat (issue 17) ------------------------------------------------------------------------------------
    {{"--thermal", "conduction"}, Action::Run, 0, {}, "EPP with conduction"},
    {{"--material", "jc", "--thermal", "off"}, Action::Exit, 2, {"--thermal off", "--material jc"},
     "JC softens with T: it needs a temperature"},
    {{"--thermal", "lukewarm"}, Action::Exit, 2, {"--thermal", "off", "adiabatic", "conduction"}, "unknown mode"},
    {{"--thermal", "conduction", "--conductivity", "0"}, Action::Exit, 2, {"--conductivity", "(0, 10000]"},
     "zero conductivity"},
    {{"--conductivity", "100"}, Action::Exit, 2, {"--conductivity", "--thermal conduction"},
     "a conduction constant without conduction"},
    {{"--cp", "900"}, Action::Exit, 2, {"--cp", "--thermal adiabatic or conduction"}, "c_p without a thermal mode"},
    {{"--thermal", "conduction", "--tool", "sph", "--interface-conductance", "1e6"}, Action::Exit, 2,
     {"--interface-conductance", "FE tool"}, "an FE-tool heat option with the SPH tool"},
    {{"--thermal", "conduction", "--friction-heat-to-tool", "1.5"}, Action::Exit, 2,
     {"--friction-heat-to-tool", "[0, 1]"}, "a share above 1"},
};

}  // namespace

TEST_F(OptionsTest, TableOfInvocations) {
  // Reason: every public option is checked for its accepted values and for the message of a rejected one.
  ASSERT_GE(kTable.size(), 40u);
  for (const auto& row : kTable) {
    std::string shown;
    for (const auto& a : row.args) shown += "'" + a + "' ";
    SCOPED_TRACE("args: " + shown + " -- " + row.reason);
    const ParseResult r = parse(row.args);
    EXPECT_EQ(r.action, row.action) << r.message;
    EXPECT_EQ(r.exit_code, row.code) << r.message;
    for (const auto& s : row.must_contain) EXPECT_NE(r.message.find(s), std::string::npos)
        << "missing '" << s << "' in: " << r.message;
    if (row.code == 2) {
      // One message, one line, prefixed, and no output file was decided upon.
      EXPECT_EQ(r.message.rfind("cutcompare: error: ", 0), 0u) << r.message;
      EXPECT_EQ(r.message.find('\n'), r.message.size() - 1) << r.message;
    }
  }
}

TEST_F(OptionsTest, ThermalDefaultFollowsTheMaterial) {
  // Reason: EPP needs no temperature (--thermal off, no arrays), Johnson-Cook heats (adiabatic, as before issue 17)
  EXPECT_EQ(parse({}).options.thermal, cc::sph::ThermalMode::Off);
  EXPECT_EQ(parse({"--material", "jc"}).options.thermal, cc::sph::ThermalMode::Adiabatic);
  EXPECT_EQ(parse({"--material", "jc", "--thermal", "conduction"}).options.thermal, cc::sph::ThermalMode::Conduction);
}

TEST_F(OptionsTest, ParseNeverPrints) {
  // Reason: parse_options must be silent so the caller decides stdout/stderr and the tests stay clean.
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  parse({"--help"});
  parse({"--bogus"});
  parse({"--feed-mm", "nan"});
  parse({"--version"});
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST_F(OptionsTest, OrthogonalDefaultsMatchScenesMd) {
  // Reason: the defaults are the paper's orthogonal case (scenes.md) plus the documented assumptions.
  const ParseResult r = parse({});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  const Options& o = r.options;
  EXPECT_EQ(o.scene, "orthogonal");
  EXPECT_EQ(o.tool, "all");
  EXPECT_EQ(o.cf_list, (std::vector<double>{0.0, 0.17}));
  EXPECT_FALSE(o.cf_given);
  EXPECT_EQ(o.resolution, 10);
  EXPECT_DOUBLE_EQ(o.t_end_ms, 0.3);
  EXPECT_DOUBLE_EQ(o.speed_m_min, 800.0);
  EXPECT_DOUBLE_EQ(o.feed_mm, 0.4);
  EXPECT_DOUBLE_EQ(o.rake_deg, 17.5);
  EXPECT_DOUBLE_EQ(o.clearance_deg, 7.0);
  EXPECT_DOUBLE_EQ(o.edge_radius_um, 0.0);
  EXPECT_DOUBLE_EQ(o.width_mm, 4.0);
  // the length follows the cut: tip end 3.987 - 0.04 mm + 2.5 feed + 3 h + 3 dx = 5.247 -> 5.3 mm
  EXPECT_DOUBLE_EQ(o.length_mm, 5.3);
  EXPECT_FALSE(o.length_given);
  EXPECT_DOUBLE_EQ(o.height_mm, 1.0);
  EXPECT_EQ(o.support, Support::RightBottom);
  EXPECT_EQ(o.sph_tool_state, cc::sph::ToolWallState::Extrapolated);  // steady (docs/numerics.md 5.2)
  EXPECT_FALSE(o.sph_tool_viscosity);  // the paper's momentum equation (Eq. 13) has no viscosity
  EXPECT_FALSE(o.out_given);
  EXPECT_EQ(o.out_path, o.run_dir);  // a new runs/<scene>-<UTC time> directory (RunDirectoryPerRun)
  EXPECT_EQ(o.run_dir.rfind("runs/orthogonal-", 0), 0u) << o.run_dir;
  EXPECT_FALSE(o.overwrite);
  EXPECT_EQ(o.frames, 10);
  EXPECT_GE(o.threads, 1);
  EXPECT_LE(o.threads, 256);
  EXPECT_FALSE(o.quiet);
  EXPECT_DOUBLE_EQ(o.cfl, 0.3);
  EXPECT_EQ(o.kernel, cc::sph::KernelType::CubicSpline);
  EXPECT_DOUBLE_EQ(o.h_over_dx, 1.5);
  EXPECT_DOUBLE_EQ(o.xsph, 0.5);
  EXPECT_DOUBLE_EQ(o.av_alpha, 1.0);
  EXPECT_DOUBLE_EQ(o.av_beta, 1.0);
  EXPECT_DOUBLE_EQ(o.art_stress, 0.3);
  EXPECT_DOUBLE_EQ(o.penalty_alpha, 0.1);
  EXPECT_DOUBLE_EQ(o.ramp_us, 2.0);
  EXPECT_EQ(o.continuity, cc::sph::ContinuityForm::Volume);
  EXPECT_FALSE(o.gradient_correction);
  EXPECT_EQ(o.health_every, 10);
  EXPECT_DOUBLE_EQ(o.max_particles, 20e6);
  EXPECT_TRUE(o.explicit_options.empty());
  EXPECT_DOUBLE_EQ(o.dx_mm(), 0.04);  // 0.4 mm / 10 particles
  EXPECT_TRUE(r.warnings.empty());
}

// More threads than the machine runs at once is legal (same results) but much slower: the parser says
// so (a run with --threads 256 on 2 cores was about 100 x slower without a word). No warning at or below
// the hardware thread count.
TEST_F(OptionsTest, ThreadsAboveTheHardwareAreWarnedAbout) {
  const unsigned hw = std::thread::hardware_concurrency();
  if (hw == 0 || hw >= 256) GTEST_SKIP() << "hardware thread count " << hw << " unknown or >= 256";
  const auto over = parse({"--threads", std::to_string(hw + 1)});
  ASSERT_EQ(over.warnings.size(), 1u);
  EXPECT_NE(over.warnings[0].find("exceeds the " + std::to_string(hw) + " hardware threads"), std::string::npos)
      << over.warnings[0];
  EXPECT_TRUE(parse({"--threads", std::to_string(hw)}).warnings.empty());
}

TEST_F(OptionsTest, RotationalDefaultsMatchScenesMd) {
  // Reason: rotational scene of scenes.md: 19.89 m/s, 0.2 mm deep, 0.1 mm wide, R = 10 mm, whole engagement.
  const ParseResult r = parse({"--scene", "rotational"});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  const Options& o = r.options;
  EXPECT_DOUBLE_EQ(o.tip_speed_m_s, 19.89);
  EXPECT_DOUBLE_EQ(o.radial_depth_mm, 0.2);
  EXPECT_DOUBLE_EQ(o.tool_radius_mm, 10.0);
  EXPECT_DOUBLE_EQ(o.width_mm, 0.1);
  EXPECT_TRUE(std::isnan(o.t_end_ms));
  EXPECT_FALSE(o.t_end_given);
  EXPECT_DOUBLE_EQ(o.dx_mm(), 0.02);
  // scenes.md: the engagement arc is about 4.0 mm, i.e. about 0.20 ms at 19.89 m/s.
  EXPECT_NEAR(cc::drivers::rotational_engagement_ms(o), 0.20, 0.005);
  // An explicit width overrides the scene default.
  EXPECT_DOUBLE_EQ(parse({"--scene", "rotational", "--width-mm", "0.5"}).options.width_mm, 0.5);
}

TEST_F(OptionsTest, ToolSpecificCfDefaults) {
  // Reason: CF defaults depend on the tool: fem 0.17, all {0, 0.17}, sph none.
  EXPECT_EQ(parse({"--tool", "fem"}).options.cf_list, (std::vector<double>{0.17}));
  EXPECT_EQ(parse({"--tool", "sph"}).options.cf_list, (std::vector<double>{}));
  const auto r = parse({"--cf", "0.05,0.3"});
  EXPECT_EQ(r.options.cf_list, (std::vector<double>{0.05, 0.3}));
  EXPECT_TRUE(r.options.cf_given);
}

TEST_F(OptionsTest, OutputNamesAndPlannedRuns) {
  // Reason: the output naming is a public contract (README, docs/cli.md, scripts in validation/).
  const auto fem = parse({"--tool", "fem"}).options;
  auto runs = cc::drivers::planned_runs(fem);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].out_path, fem.run_dir + "/orthogonal_fem_cf0.17.h5");
  EXPECT_EQ(runs[0].model->name, "fem");
  EXPECT_DOUBLE_EQ(runs[0].cf, 0.17);

  const auto rot = parse({"--tool", "sph", "--scene", "rotational"}).options;
  runs = cc::drivers::planned_runs(rot);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(rot.run_dir.rfind("runs/rotational-", 0), 0u) << rot.run_dir;
  EXPECT_EQ(runs[0].out_path, rot.run_dir + "/rotational_sph.h5");

  runs = cc::drivers::planned_runs(parse({"--out", "study"}).options);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].out_path, "study/orthogonal_sph.h5");
  EXPECT_EQ(runs[0].model->name, "sph");
  EXPECT_EQ(runs[1].out_path, "study/orthogonal_fem_cf0.h5");
  EXPECT_EQ(runs[2].out_path, "study/orthogonal_fem_cf0.17.h5");
  EXPECT_DOUBLE_EQ(runs[2].cf, 0.17);
}

TEST_F(OptionsTest, ExistingOutputNeedsOverwrite) {
  // Reason: a finished run must not be destroyed by a repeated command.
  fs::create_directories("runs");
  std::ofstream("runs/orthogonal_sph.h5") << "x";
  auto r = parse({"--tool", "sph", "--out", "runs/orthogonal_sph.h5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("--overwrite"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("runs/orthogonal_sph.h5"), std::string::npos) << r.message;
  EXPECT_EQ(parse({"--tool", "sph", "--out", "runs/orthogonal_sph.h5", "--overwrite"}).action, Action::Run);
  // --tool all checks every file of the directory.
  EXPECT_EQ(parse({"--out", "runs"}).exit_code, 2);
  // Without --out the run goes to a directory of its own: the existing file is not in its way.
  EXPECT_EQ(parse({}).action, Action::Run);
  // A file where the directory should be.
  std::ofstream("plainfile") << "x";
  r = parse({"--out", "plainfile"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("not a directory"), std::string::npos) << r.message;
  // A directory where the file should be.
  r = parse({"--tool", "sph", "--out", "runs"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("is a directory"), std::string::npos) << r.message;
}

TEST_F(OptionsTest, HelpListsEveryOptionWithUnitAndDefault) {
  // Reason: --help is the user's reference: every option, its unit in [brackets] and its default.
  const ParseResult r = parse({"--help"});
  ASSERT_EQ(r.exit_code, 0);
  const std::vector<std::string> names = {
      "--scene", "--tool", "--cf", "--resolution", "--t-end-ms", "--speed-m-min", "--feed-mm", "--length-mm",
      "--height-mm", "--rake-deg", "--clearance-deg", "--edge-radius-um", "--width-mm", "--tip-speed-m-s",
      "--radial-depth-mm", "--tool-radius-mm", "--support", "--sph-tool-state", "--sph-tool-viscosity", "--out", "--overwrite", "--frames", "--cfl", "--kernel",
      "--h-over-dx", "--xsph", "--av-alpha", "--av-beta", "--art-stress", "--penalty-alpha", "--ramp-us",
      "--continuity", "--gradient-correction", "--health-every", "--rho-ratio-min", "--rho-ratio-max", "--threads", "--quiet", "--max-particles",
      "--config", "--print-config", "--version", "--help"};
  std::istringstream in(r.message.substr(0, r.message.find("\nConfig file:")));  // the option entries
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    bool found = false;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      // An option's entry starts (after two blanks, or after "-h, ") with the name; its description
      // follows on the same line and the lines indented deeper.
      std::istringstream words(lines[i]);
      std::string first, second;
      words >> first >> second;
      if (first != name && !(first == "-h," && second == name)) continue;
      std::string l = lines[i];
      for (std::size_t k = i + 1; k < lines.size() && lines[k].rfind("    ", 0) == 0; ++k) l += " " + lines[k];
      found = true;
      EXPECT_NE(l.find('['), std::string::npos) << "no unit in: " << l;
      if (name != "--help" && name != "--version" && name != "--print-config") {
        EXPECT_NE(l.find("default"), std::string::npos) << "no default in: " << l;
      }
    }
    EXPECT_TRUE(found) << "option missing from --help:\n" << r.message;
  }
  // A few units spelled out.
  for (const char* unit : {"[m/min]", "[mm]", "[deg]", "[um]", "[m/s]", "[ms]", "[us]", "[count]", "[path]"})
    EXPECT_NE(r.message.find(unit), std::string::npos) << unit;
}

TEST_F(OptionsTest, VersionText) {
  // Reason: --version says which build made a result: the project version, the git commit the
  // executable was built from (the run files' git_commit), the build type and the solver's ISA.
  const ParseResult r = parse({"--version"});
  EXPECT_EQ(r.action, Action::Exit);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.message.rfind(std::string("cutcompare ") + CUTCOMPARE_VERSION + "\ncommit " + CUTCOMPARE_GIT_COMMIT +
                                "\nbuild " + CUTCOMPARE_BUILD_TYPE + ", ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("\ninstruction set "), std::string::npos) << r.message;
}

TEST_F(OptionsTest, HelpFitsTheTerminalAndListsEveryExitCode) {
  // Reason: --help is read in an 80-120 column terminal: no line longer than the width it is wrapped to
  // (the longest word, a path, is 40 columns, so 60 is a width it can keep), and the exit codes of
  // run.hpp and options.hpp are all there.
  const auto table = cc::drivers::option_table(cc::drivers::builtin_tool_models());
  for (std::size_t width : {60u, 80u, 100u, 120u}) {
    SCOPED_TRACE(width);
    std::istringstream in(cc::drivers::help_text(table, width));
    std::size_t n = 0;
    for (std::string l; std::getline(in, l); ++n) EXPECT_LE(l.size(), width) << l;
    EXPECT_GT(n, table.size());  // one entry per option at least
  }
  ::setenv("COLUMNS", "80", 1);
  const ParseResult r = parse({"--help"});
  ::unsetenv("COLUMNS");
  std::istringstream in(r.message);
  for (std::string l; std::getline(in, l);) EXPECT_LE(l.size(), 80u) << l;
  const std::string codes = r.message.substr(r.message.find("\nExit codes:"));
  for (const char* code : {"\n  0 ", "\n  2 ", "\n  3 ", "\n  4 ", "\n  130 ", "\n  143 "})
    EXPECT_NE(codes.find(code), std::string::npos) << code << " missing in\n" << codes;
}

TEST_F(OptionsTest, RunDirectoryPerRun) {
  // Reason: the README's main command must run twice: without --out every run gets a directory no
  // earlier run used, so nothing is overwritten and no --overwrite is needed.
  const auto a = parse({}).options;
  ASSERT_FALSE(a.run_dir.empty());
  fs::create_directories(a.run_dir);
  std::ofstream(a.run_dir + "/orthogonal_sph.h5") << "x";
  const auto b = parse({});
  ASSERT_EQ(b.action, Action::Run) << b.message;
  EXPECT_NE(b.options.run_dir, a.run_dir);
  EXPECT_FALSE(fs::exists(b.options.run_dir));
  // --out keeps its contract: the named place, nothing else
  const auto c = parse({"--out", "mine"}).options;
  EXPECT_TRUE(c.run_dir.empty());
  EXPECT_EQ(c.out_path, "mine");
}

TEST_F(OptionsTest, ConfigValuesAndCommandLineOverride) {
  // Reason: values come from the file, and the command line wins over the file.
  const auto cfg = write("a.toml",
                         "# study\nresolution = 12\nt-end-ms = 0.1\nfeed-mm = 0.3\ncf = [0, 0.17, 0.3]\n"
                         "kernel = \"wendland\"\nquiet = true\nthreads = 3\n");
  auto r = parse({"--config", cfg});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  EXPECT_EQ(r.options.resolution, 12);
  EXPECT_DOUBLE_EQ(r.options.t_end_ms, 0.1);
  EXPECT_DOUBLE_EQ(r.options.feed_mm, 0.3);
  EXPECT_EQ(r.options.cf_list, (std::vector<double>{0, 0.17, 0.3}));
  EXPECT_EQ(r.options.kernel, cc::sph::KernelType::WendlandC2);
  EXPECT_TRUE(r.options.quiet);
  EXPECT_EQ(r.options.threads, 3);
  EXPECT_EQ(r.options.config_path, cfg);

  r = parse({"--resolution", "8", "--config", cfg, "--cf", "0.5", "--quiet=false"});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  EXPECT_EQ(r.options.resolution, 8);
  EXPECT_DOUBLE_EQ(r.options.feed_mm, 0.3);
  EXPECT_EQ(r.options.cf_list, (std::vector<double>{0.5}));
  EXPECT_FALSE(r.options.quiet);
}

TEST_F(OptionsTest, ConfigCfForms) {
  // Reason: cf may be an array, a single number or the CLI's comma string.
  EXPECT_EQ(parse({"--config", write("s.toml", "cf = \"0,0.5\"\n")}).options.cf_list,
            (std::vector<double>{0, 0.5}));
  EXPECT_EQ(parse({"--tool", "fem", "--config", write("n.toml", "cf = 0.3\n")}).options.cf_list,
            (std::vector<double>{0.3}));
  const auto r = parse({"--config", write("bad.toml", "\ncf = [0, \"x\"]\n")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("line 2"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("'cf'"), std::string::npos) << r.message;
}

TEST_F(OptionsTest, ConfigErrors) {
  // Reason: each config mistake names the file, the key and the line, and exits with 2.
  struct C {
    std::string text;
    std::vector<std::string> must_contain;
    const char* reason;
  };
  const std::vector<C> cases = {
      {"resolution = 12\nfeed-mm = = 0.3\n", {"line 2", "feed-mm", "malformed TOML"}, "malformed TOML"},
      {"resolution = 12\nscene = \"orthogonal\n", {"line 2", "scene"}, "unterminated string"},
      {"resolution = 12\n\nreslution = 4\n", {"unknown key 'reslution'", "line 3", "did you mean 'resolution'"},
       "misspelt key"},
      {"[solver]\ncfl = 0.5\n", {"unknown key 'solver'", "line 1"}, "tables are not part of the format"},
      {"resolution = \"twelve\"\n", {"'resolution'", "integer in [4, 200]", "a string", "line 1"}, "string for int"},
      {"resolution = 12.5\n", {"'resolution'", "integer", "12.5"}, "float for int"},
      {"feed-mm = \"0.3\"\n", {"'feed-mm'", "(0, 10] mm", "a string"}, "quoted number"},
      {"\n\nfeed-mm = -1\n", {"'feed-mm'", "(0, 10] mm", "line 3"}, "out of range in the file"},
      {"feed-mm = nan\n", {"'feed-mm'", "(0, 10] mm"}, "TOML nan"},
      {"overwrite = 1\n", {"'overwrite'", "true or false", "an integer"}, "integer for a flag"},
      {"scene = \"round\"\n", {"'scene'", "orthogonal or rotational"}, "unknown choice"},
      {"config = \"other.toml\"\n", {"'config'", "command line"}, "no nested config files"},
      {"version = true\n", {"'version'", "command line"}, "action flags are command-line only"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    SCOPED_TRACE(std::string(c.reason) + ": " + c.text);
    std::string file = "c";
    file += std::to_string(i);
    file += ".toml";
    const auto path = write(file, c.text);
    const ParseResult r = parse({"--config", path});
    EXPECT_EQ(r.action, Action::Exit);
    EXPECT_EQ(r.exit_code, 2) << r.message;
    EXPECT_NE(r.message.find(path), std::string::npos) << r.message;
    for (const auto& s : c.must_contain) EXPECT_NE(r.message.find(s), std::string::npos) << s << " in " << r.message;
  }
  // A directory is not a config file.
  const ParseResult r = parse({"--config", dir_.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("directory"), std::string::npos) << r.message;
}

TEST_F(OptionsTest, ConfigOptionsOfTheOtherSceneAreIgnoredWithAWarning) {
  // Reason: one config file may serve both scenes and all tools; the unused keys are named, not fatal.
  const auto cfg = write("both.toml", "feed-mm = 0.3\ntip-speed-m-s = 25\ncf = 0.2\n");
  auto r = parse({"--config", cfg, "--scene", "rotational", "--tool", "sph"});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  EXPECT_DOUBLE_EQ(r.options.feed_mm, 0.4);         // ignored
  EXPECT_DOUBLE_EQ(r.options.tip_speed_m_s, 25.0);  // used
  EXPECT_TRUE(r.options.cf_list.empty());
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("'cf'"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[1].find("'feed-mm'"), std::string::npos) << r.warnings[1];
  EXPECT_NE(r.warnings[1].find("line 1"), std::string::npos) << r.warnings[1];
}

TEST_F(OptionsTest, ProvenanceTomlRoundTrip) {
  // Reason: options_to_toml writes every option, and the file reproduces the run when read back.
  const std::vector<std::vector<std::string>> invocations = {
      {},
      {"--scene", "rotational", "--tool", "sph", "--resolution", "16", "--kernel", "wendland", "--quiet"},
      {"--tool", "fem", "--cf", "0.3", "--t-end-ms", "0.14", "--edge-radius-um", "10", "--continuity", "mass",
       "--gradient-correction", "--out", "x y/\"q\".h5", "--frames", "0", "--threads", "2", "--precision", "mixed"},
      {"--scene", "rotational", "--t-end-ms", "0.1", "--width-mm", "0.3", "--cf", "0,1e-05"},
  };
  int k = 0;
  for (const auto& args : invocations) {
    SCOPED_TRACE(k);
    const ParseResult a = parse(args);
    ASSERT_EQ(a.action, Action::Run) << a.message;
    const std::string text = cc::drivers::options_to_toml(a.options);
    std::string file = "p";
    file += std::to_string(k++);
    file += ".toml";
    const auto path = write(file, text);
    const ParseResult b = parse({"--config", path});
    ASSERT_EQ(b.action, Action::Run) << b.message << "\n" << text;
    EXPECT_EQ(a.warnings, b.warnings) << text;  // no "ignored" warnings on re-reading
    const Options &x = a.options, &y = b.options;
    EXPECT_EQ(x.scene, y.scene);
    EXPECT_EQ(x.tool, y.tool);
    EXPECT_EQ(x.cf_list, y.cf_list);
    EXPECT_EQ(x.resolution, y.resolution);
    EXPECT_EQ(std::isnan(x.t_end_ms), std::isnan(y.t_end_ms));
    if (!std::isnan(x.t_end_ms)) {
      EXPECT_EQ(x.t_end_ms, y.t_end_ms);
    }
    for (auto m : {&Options::speed_m_min, &Options::feed_mm, &Options::length_mm, &Options::height_mm,
                   &Options::rake_deg, &Options::clearance_deg, &Options::edge_radius_um, &Options::width_mm,
                   &Options::tip_speed_m_s, &Options::radial_depth_mm, &Options::tool_radius_mm, &Options::cfl,
                   &Options::h_over_dx, &Options::xsph, &Options::av_alpha, &Options::av_beta,
                   &Options::art_stress, &Options::penalty_alpha, &Options::ramp_us, &Options::max_particles,
                   &Options::rho_ratio_min, &Options::rho_ratio_max})
      EXPECT_EQ(x.*m, y.*m) << text;
    EXPECT_EQ(x.out_path, y.out_path);
    EXPECT_EQ(x.overwrite, y.overwrite);
    EXPECT_EQ(x.frames, y.frames);
    EXPECT_EQ(x.threads, y.threads);
    EXPECT_EQ(x.quiet, y.quiet);
    EXPECT_EQ(x.kernel, y.kernel);
    EXPECT_EQ(x.continuity, y.continuity);
    EXPECT_EQ(x.gradient_correction, y.gradient_correction);
    EXPECT_EQ(x.precision, y.precision);
    EXPECT_EQ(x.health_every, y.health_every);
    EXPECT_NE(text.find("# command line: cutcompare"), std::string::npos) << text;
  }
}

TEST_F(OptionsTest, ProvenanceTomlEscapesControlCharactersInItsComments) {
  // Reason: TOML forbids control characters in comments; the command-line comment carries the arguments
  // as typed, so a path with one (found by the fuzzer) must not make the provenance unreadable.
  const auto r = parse({"--out", "runs/a\x0f" "b"});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  const std::string t = cc::drivers::options_to_toml(r.options);
  EXPECT_EQ(t.find('\x0f'), std::string::npos) << t;
  EXPECT_NE(t.find("runs/a\\x0fb"), std::string::npos) << t;  // escaped in the comment
  EXPECT_NE(t.find("runs/a\\u000fb"), std::string::npos) << t;  // and as a TOML escape in the value
}

TEST_F(OptionsTest, ProvenanceTomlMentionsUnusedOptionsAsComments) {
  // Reason: provenance lists every option, but the ones the run does not use must not look active.
  const auto r = parse({"--scene", "rotational", "--tool", "sph"});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  const std::string t = cc::drivers::options_to_toml(r.options);
  EXPECT_NE(t.find("\n# speed-m-min = 800.0  (not used by scene rotational)"), std::string::npos) << t;
  EXPECT_NE(t.find("\n# cf: not used by tool sph"), std::string::npos) << t;
  EXPECT_NE(t.find("\n# t-end-ms unset: the whole engagement"), std::string::npos) << t;
  EXPECT_NE(t.find("\ntip-speed-m-s = 19.89\n"), std::string::npos) << t;
  EXPECT_NE(t.find("\nwidth-mm = 0.1\n"), std::string::npos) << t;
}

TEST_F(OptionsTest, SizeEstimate) {
  // Reason: the size guard's estimate follows the documented formula.
  const Options o = parse({}).options;
  // (5.3 mm (the default length, following the cut) / 0.04 + 6) (1 mm / 0.04 + 3) + (3*10 + 3)^2 = 138.5 * 28 + 1089
  EXPECT_NEAR(cc::drivers::estimate_particles(o), 138.5 * 28.0 + 1089.0, 1e-6);
  EXPECT_DOUBLE_EQ(o.estimated_particles, cc::drivers::estimate_particles(o));
  EXPECT_DOUBLE_EQ(o.estimated_memory_bytes, o.estimated_particles * 1024.0);
  const Options rot = parse({"--scene", "rotational"}).options;
  const double chord = 2.0 * std::sqrt(2.0 * 10.0 * 0.2 - 0.04);
  EXPECT_NEAR(cc::drivers::estimate_particles(rot), ((chord + 0.8) / 0.02 + 6.0) * (0.4 / 0.02 + 3.0) + 1089.0,
              1e-6);
  // The limit is adjustable.
  EXPECT_EQ(parse({"--max-particles", "1000"}).exit_code, 2);
}

TEST_F(OptionsTest, CommandLineAndExplicitOptionsRecorded) {
  // Reason: provenance keeps the exact invocation and which options the user set.
  const auto r = parse({"--resolution", "12", "--out", "a b"});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  EXPECT_EQ(r.options.command_line, "cutcompare --resolution 12 --out 'a b'");
  EXPECT_EQ(r.options.explicit_options, (std::vector<std::string>{"resolution", "out"}));
}

TEST_F(OptionsTest, EdgeRadiusBelowSpacingWarns) {
  // Reason: a 5 um edge at dx = 40 um is accepted but cannot be resolved; the user is told.
  const auto r = parse({"--edge-radius-um", "5"});
  ASSERT_EQ(r.action, Action::Run) << r.message;
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("--resolution"), std::string::npos);
}

// --dimension 3 (docs/numerics.md §11): the 3D defaults (resolution 6, the orthogonal slab as wide as the feed,
// the full pair list), an explicit value kept, 2D unchanged, and what 3D does not run refused with exit 2 and
// the option's name; --sides only in 3D.
TEST_F(OptionsTest, ThreeDDefaultsAndRefusals) {
  const ParseResult d2 = parse({});
  ASSERT_EQ(d2.action, Action::Run) << d2.message;
  EXPECT_EQ(d2.options.dimension, 2);
  EXPECT_EQ(d2.options.resolution, 10);
  EXPECT_DOUBLE_EQ(d2.options.width_mm, 4.0);
  EXPECT_EQ(d2.options.pair_list, cc::sph::PairList::Cluster);
  const ParseResult d3 = parse({"--dimension", "3"});
  ASSERT_EQ(d3.action, Action::Run) << d3.message;
  EXPECT_EQ(d3.options.resolution, cc::drivers::kThreeDResolution);
  EXPECT_DOUBLE_EQ(d3.options.width_mm, cc::drivers::kThreeDWidthOverFeed * d3.options.feed_mm);
  EXPECT_EQ(d3.options.pair_list, cc::sph::PairList::Cluster);
  const ParseResult given = parse({"--dimension", "3", "--resolution", "8", "--width-mm", "4"});
  ASSERT_EQ(given.action, Action::Run) << given.message;
  EXPECT_EQ(given.options.resolution, 8);
  EXPECT_DOUBLE_EQ(given.options.width_mm, 4.0);
  EXPECT_DOUBLE_EQ(parse({"--dimension", "3", "--scene", "rotational"}).options.width_mm, 0.1);
  // periodic sides: the default width is the narrowest period the grid takes, 3 x 2.2 h = 9.9 dx -> 10 layers
  const ParseResult per = parse({"--dimension", "3", "--sides", "periodic"});
  ASSERT_EQ(per.action, Action::Run) << per.message;
  EXPECT_NEAR(per.options.width_mm, 10 * per.options.dx_mm(), 1e-12);
  // the gradient correction, adiabatic heating, conduction and the JC material with damage run in 3D
  const ParseResult gc = parse({"--dimension", "3", "--gradient-correction"});
  EXPECT_EQ(gc.action, Action::Run) << gc.message;
  EXPECT_TRUE(gc.options.gradient_correction);
  const ParseResult jc = parse({"--dimension", "3", "--material", "jc", "--damage", "jc"});
  EXPECT_EQ(jc.action, Action::Run) << jc.message;
  EXPECT_EQ(jc.options.thermal, cc::sph::ThermalMode::Adiabatic);
  EXPECT_EQ(parse({"--dimension", "3", "--thermal", "adiabatic"}).action, Action::Run);
  EXPECT_EQ(parse({"--dimension", "3", "--thermal", "conduction"}).action, Action::Run);
  struct Refused {
    std::vector<std::string> args;
    std::string names;
  };
  for (const Refused& c : {Refused{{"--dimension", "3", "--pair-list", "half"}, "--pair-list"},
                           Refused{{"--dimension", "3", "--scene", "rotational", "--sides", "periodic"}, "--sides"},
                           Refused{{"--sides", "free"}, "--sides"},
                           Refused{{"--dimension", "3", "--sides", "periodic", "--width-mm", "0.4"}, "--width-mm"},
                           Refused{{"--dimension", "4"}, "--dimension"}}) {
    const ParseResult r = parse(c.args);
    EXPECT_EQ(r.action, Action::Exit) << c.names;
    EXPECT_EQ(r.exit_code, 2) << c.names;
    EXPECT_NE(r.message.find(c.names), std::string::npos) << r.message;
  }
}
