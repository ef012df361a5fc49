// Run output (HDF5 + XDMF + CSV): the file contract, flushing, crash safety, overwrite safety.
// Values written as IEEE doubles are compared EXACTLY: HDF5 stores them bit for bit and the CSV
// uses %.17g, which round-trips every double; a difference would be a real defect.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <H5Cpp.h>

#include "cutcompare_version.hpp"
#include "contact/tool_profile.hpp"
#include "drivers/checkpoint.hpp"
#include "drivers/output_h5.hpp"
#include "sph/particle_fields.hpp"
#include "sph/particles.hpp"

namespace fs = std::filesystem;
using namespace cc::drivers;
using cc::sph::Body;
using cc::sph::Particles;

namespace {

constexpr unsigned long long kUnlimited = std::numeric_limits<unsigned long long>::max();

std::vector<fs::path>& created_dirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}

// Removes the test directories at the end of the program, unless CC_KEEP_TEST_FILES is set.
class CleanupEnvironment : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("CC_KEEP_TEST_FILES")) return;
    std::error_code ec;
    for (const fs::path& d : created_dirs()) fs::remove_all(d, ec);
  }
};
[[maybe_unused]] const auto* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new CleanupEnvironment);

// A fresh, empty directory per test.
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path d = fs::temp_directory_path() /
               ("cc_test_output_" + std::to_string(::getpid()) + "_" + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  created_dirs().push_back(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}

// Particles with distinct, known values; body cycles workpiece / fixed / tool.
Particles make_particles(std::size_t n, double shift = 0.0) {
  Particles P;
  for (std::size_t i = 0; i < n; ++i) {
    const double k = static_cast<double>(i);
    P.add(1e-5 * k + shift, -2e-5 * k, 2.7e-7, 2700.0 + k, static_cast<Body>(i % 3));
    P.vx[i] = 13.3 + 0.1 * k;
    P.vy[i] = -0.5 * k;
    P.p[i] = 1e6 * k - 3e5;
    P.sxx[i] = 1e7 * (k + 1);
    P.syy[i] = -3e6 * k;
    P.szz[i] = -P.sxx[i] - P.syy[i];
    P.sxy[i] = 2e6 * k;
    P.eps_p[i] = 0.01 * k;
  }
  return P;
}

double von_mises(const Particles& P, std::size_t i) {
  return std::sqrt(1.5 * (P.sxx[i] * P.sxx[i] + P.syy[i] * P.syy[i] + P.szz[i] * P.szz[i] +
                          2.0 * P.sxy[i] * P.sxy[i]));
}

// A tool outline of 4 vertices (x0, y0, ...) [m].
const std::array<double, 8> kOutline = {-1e-4, 0.0, 0.0, 0.0, 0.0, 2e-4, -1e-4, 2e-4};

// ---- minimal XML checker for the XDMF file: balanced tags, DataItem texts and attributes ----
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attr;
  std::string text;
};

// Parses `doc`; fails the test on unbalanced tags. Returns every element in document order.
std::vector<XmlElement> parse_xml(const std::string& doc) {
  std::vector<XmlElement> all;
  std::vector<std::size_t> stack;
  std::size_t pos = 0;
  while ((pos = doc.find('<', pos)) != std::string::npos) {
    const std::size_t end = doc.find('>', pos);
    EXPECT_NE(end, std::string::npos) << "unterminated tag";
    if (end == std::string::npos) break;
    std::string tag = doc.substr(pos + 1, end - pos - 1);
    const std::size_t text_start = end + 1;
    pos = end + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      EXPECT_FALSE(stack.empty()) << "closing </" << name << "> without opening tag";
      if (stack.empty()) break;
      EXPECT_EQ(all[stack.back()].name, name) << "mismatched closing tag";
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.pop_back();
    XmlElement e;
    std::istringstream in(tag);
    in >> e.name;
    std::string rest((std::istreambuf_iterator<char>(in)), {});
    std::size_t p = 0;
    while ((p = rest.find('=', p)) != std::string::npos) {
      std::size_t k0 = rest.find_last_of(" \t\n", p);
      const std::string key = rest.substr(k0 + 1, p - k0 - 1);
      const std::size_t q0 = rest.find('"', p);
      const std::size_t q1 = rest.find('"', q0 + 1);
      e.attr[key] = rest.substr(q0 + 1, q1 - q0 - 1);
      p = q1 + 1;
    }
    const std::size_t next = doc.find('<', text_start);
    if (!self_closing) e.text = doc.substr(text_start, next - text_start);
    all.push_back(e);
    if (!self_closing) stack.push_back(all.size() - 1);
  }
  EXPECT_TRUE(stack.empty()) << "unclosed tags at end of document";
  return all;
}

}  // namespace

TEST(OutputH5, LayoutRoundTrip) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "run.h5").string();
  const Particles P0 = make_particles(7);
  const Particles P1 = make_particles(7, 1e-3);
  std::vector<double> T(7);
  for (std::size_t i = 0; i < T.size(); ++i) T[i] = 293.15 + i;
  {
    RunWriter w(h5, false, false);
    EXPECT_FALSE(w.staged());
    w.set_attribute("scene", "orthogonal");
    w.set_attribute("tool", std::string("fe"));
    w.set_attribute("cf", 0.17);
    w.set_attribute("resolution", 40);                  // int -> long
    w.set_attribute("dx_m", 1e-5);
    w.set_attribute("h_m", 1.5e-5);
    w.set_attribute("dt_s", 7.09e-10);
    w.set_attribute("n_particles", static_cast<std::size_t>(7));  // size_t -> long
    w.set_attribute("n_tool_segments", 4L);
    w.set_attribute("n_steps", 123456789012L);
    w.set_attribute("wall_s", 12.5);
    w.set_attribute("particle_steps_per_s", 3.2e6);
    w.set_attribute("command_line", "cutcompare --scene orthogonal --tool fe --cf 0.17");
    w.set_attribute("cutting_speed_m_s", 13.333);
    for (int i = 0; i < 10; ++i) w.append_force(1e-6 * i, 100.0 + i, -20.0 - i);
    EXPECT_EQ(w.write_frame(0.0, P0), 0u);
    EXPECT_EQ(w.write_frame(5e-5, P1, kOutline), 1u);
    w.add_frame_dataset("T_K", T);
    EXPECT_EQ(w.close("completed"), "completed");
    EXPECT_EQ(w.final_h5_path(), h5);
  }
  RunReader r(h5);
  const std::set<std::string> want = {
      "cutcompare_version", "build_isa", "git_commit", "scene",          "tool",       "cf",
      "resolution",         "dx_m",           "h_m",        "dt_s",
      "n_particles",        "n_tool_segments", "n_steps",   "wall_s",
      "particle_steps_per_s", "status",       "command_line", "cutting_speed_m_s", "body_codes",
      "dimension"};  // dimension: written by the first frame (2 here: plane-strain particles)
  const auto names = r.attribute_names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), want);
  EXPECT_EQ(r.attribute_string("cutcompare_version"), CUTCOMPARE_VERSION);
  // the build's commit (40 hex digits, "-dirty" when tracked files differ from it) or "unknown" outside git
  EXPECT_TRUE(std::regex_match(r.attribute_string("git_commit"), std::regex("[0-9a-f]{40}(-dirty)?|unknown")))
      << r.attribute_string("git_commit");
  EXPECT_EQ(r.attribute_string("status"), "completed");
  EXPECT_EQ(r.attribute_string("body_codes"), kBodyCodes);
  EXPECT_EQ(r.attribute_long("dimension"), 2);
  EXPECT_EQ(r.attribute_string("scene"), "orthogonal");
  EXPECT_EQ(r.attribute_string("tool"), "fe");
  EXPECT_EQ(r.attribute_string("command_line"), "cutcompare --scene orthogonal --tool fe --cf 0.17");
  EXPECT_EQ(r.attribute_double("cf"), 0.17);
  EXPECT_EQ(r.attribute_long("resolution"), 40);
  EXPECT_EQ(r.attribute_double("dx_m"), 1e-5);
  EXPECT_EQ(r.attribute_double("h_m"), 1.5e-5);
  EXPECT_EQ(r.attribute_double("dt_s"), 7.09e-10);
  EXPECT_EQ(r.attribute_long("n_particles"), 7);
  EXPECT_EQ(r.attribute_long("n_tool_segments"), 4);
  EXPECT_EQ(r.attribute_long("n_steps"), 123456789012L);
  EXPECT_EQ(r.attribute_double("wall_s"), 12.5);
  EXPECT_EQ(r.attribute_double("particle_steps_per_s"), 3.2e6);
  EXPECT_EQ(r.attribute_double("cutting_speed_m_s"), 13.333);

  // Force series: chunked, extendible, exact values.
  for (const char* n : {"/force/t_s", "/force/Fc_N", "/force/Ff_N"}) {
    EXPECT_EQ(r.shape(n), (std::vector<unsigned long long>{10})) << n;
    EXPECT_EQ(r.max_shape(n), (std::vector<unsigned long long>{kUnlimited})) << n;
    EXPECT_TRUE(r.chunked(n)) << n;
  }
  EXPECT_FALSE(r.exists("/force/Fx_N"));
  EXPECT_FALSE(r.exists("/force/torque_Nm"));
  const auto t = r.read_doubles("/force/t_s"), fc = r.read_doubles("/force/Fc_N"),
             ff = r.read_doubles("/force/Ff_N");
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(t[i], 1e-6 * i);
    EXPECT_EQ(fc[i], 100.0 + i);
    EXPECT_EQ(ff[i], -20.0 - i);
  }

  // Frames.
  EXPECT_EQ(r.frame_groups(), (std::vector<std::string>{"0000", "0001"}));
  EXPECT_EQ(r.object_attribute_double("/frames/0000", "t_s"), 0.0);
  EXPECT_EQ(r.object_attribute_double("/frames/0001", "t_s"), 5e-5);
  const Particles* frames[2] = {&P0, &P1};
  for (int f = 0; f < 2; ++f) {
    const Particles& P = *frames[f];
    const std::string g = f == 0 ? "/frames/0000/" : "/frames/0001/";
    EXPECT_EQ(r.shape(g + "x_m"), (std::vector<unsigned long long>{7, 2}));
    EXPECT_EQ(r.shape(g + "v_m_s"), (std::vector<unsigned long long>{7, 2}));
    for (const char* n : {"rho_kg_m3", "p_Pa", "von_mises_Pa", "eps_p", "body"}) {
      EXPECT_EQ(r.shape(g + n), (std::vector<unsigned long long>{7})) << g << n;
    }
    const auto x = r.read_doubles(g + "x_m"), v = r.read_doubles(g + "v_m_s"),
               rho = r.read_doubles(g + "rho_kg_m3"), p = r.read_doubles(g + "p_Pa"),
               vm = r.read_doubles(g + "von_mises_Pa"), ep = r.read_doubles(g + "eps_p");
    const auto body = r.read_u8(g + "body");
    for (std::size_t i = 0; i < 7; ++i) {
      EXPECT_EQ(x[2 * i], P.x[i]);
      EXPECT_EQ(x[2 * i + 1], P.y[i]);
      EXPECT_EQ(v[2 * i], P.vx[i]);
      EXPECT_EQ(v[2 * i + 1], P.vy[i]);
      EXPECT_EQ(rho[i], P.rho[i]);
      EXPECT_EQ(p[i], P.p[i]);
      EXPECT_EQ(vm[i], von_mises(P, i));  // same formula, same operation order
      EXPECT_EQ(ep[i], P.eps_p[i]);
      EXPECT_EQ(body[i], P.body[i]);
    }
  }
  EXPECT_FALSE(r.exists("/frames/0000/T_K"));
  EXPECT_EQ(r.read_doubles("/frames/0001/T_K"), T);

  // The XDMF companions: the padded velocity, the tool outline where one was given, the connectivity.
  for (int f = 0; f < 2; ++f) {
    const Particles& P = *frames[f];
    const std::string g = f == 0 ? "/frames/0000/" : "/frames/0001/";
    EXPECT_EQ(r.shape(g + "v_xyz_m_s"), (std::vector<unsigned long long>{7, 3}));
    const auto v3 = r.read_doubles(g + "v_xyz_m_s");
    for (std::size_t i = 0; i < 7; ++i) {
      EXPECT_EQ(v3[3 * i], P.vx[i]);
      EXPECT_EQ(v3[3 * i + 1], P.vy[i]);
      EXPECT_EQ(v3[3 * i + 2], 0.0);
    }
  }
  EXPECT_FALSE(r.exists("/frames/0000/tool_outline_m"));
  EXPECT_EQ(r.shape("/frames/0001/tool_outline_m"), (std::vector<unsigned long long>{4, 2}));
  EXPECT_EQ(r.read_doubles("/frames/0001/tool_outline_m"), std::vector<double>(kOutline.begin(), kOutline.end()));
  EXPECT_EQ(r.read_i32("/xdmf/particle_index_7"), (std::vector<std::int32_t>{0, 1, 2, 3, 4, 5, 6}));

  // Every dataset carries its units (issue 15), the unit its name ends with.
  const std::map<std::string, std::string> units = {
      {"/force/t_s", "s"}, {"/force/Fc_N", "N"}, {"/force/Ff_N", "N"},
      {"/frames/0000/x_m", "m"}, {"/frames/0000/v_m_s", "m/s"}, {"/frames/0000/v_xyz_m_s", "m/s"},
      {"/frames/0000/rho_kg_m3", "kg/m^3"}, {"/frames/0000/p_Pa", "Pa"},
      {"/frames/0000/von_mises_Pa", "Pa"}, {"/frames/0000/eps_p", "1"}, {"/frames/0000/body", "1"},
      {"/frames/0001/tool_outline_m", "m"}, {"/frames/0001/T_K", "K"}, {"/xdmf/particle_index_7", "1"}};
  for (const auto& [ds, u] : units) EXPECT_EQ(r.object_attribute_string(ds, "units"), u) << ds;
}

TEST(OutputH5, UnitsFromNames) {
  EXPECT_EQ(dataset_units("torque_Nm"), "N m");
  EXPECT_EQ(dataset_units("Fx_N"), "N");
  EXPECT_EQ(dataset_units("v_m_s"), "m/s");
  EXPECT_EQ(dataset_units("t_s"), "s");
  EXPECT_EQ(dataset_units("rho_kg_m3"), "kg/m^3");
  EXPECT_EQ(dataset_units("T_K"), "K");
  EXPECT_EQ(dataset_units("damage"), "1");
  EXPECT_EQ(dataset_units("eps_p"), "1");
}

TEST(OutputH5, VonMisesOfKnownStressStates) {
  // Uniaxial stress s: deviator (2s/3, -s/3, -s/3, 0) -> sigma_vm = s. Pure shear tau: sqrt(3) tau.
  // Tolerance 1e-12 relative: only round-off of a handful of operations.
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "vm.h5").string();
  Particles P;
  P.add(0, 0, 1, 2700, Body::Workpiece);
  P.add(1e-5, 0, 1, 2700, Body::Workpiece);
  const double s = 440e6, tau = 100e6;
  P.sxx[0] = 2.0 * s / 3.0;
  P.syy[0] = -s / 3.0;
  P.szz[0] = -s / 3.0;
  P.sxy[1] = tau;
  {
    RunWriter w(h5, false, false);
    w.write_frame(0.0, P);
    w.close("completed");
  }
  const auto vm = RunReader(h5).read_doubles("/frames/0000/von_mises_Pa");
  EXPECT_NEAR(vm[0], s, 1e-12 * s);
  EXPECT_NEAR(vm[1], std::sqrt(3.0) * tau, 1e-12 * tau);
}

TEST(OutputH5, RotationalForceDatasetsAndCsvHeader) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "rot.h5").string();
  {
    RunWriter w(h5, false, true);
    for (int i = 0; i < 5; ++i) w.append_force(1e-6 * i, 1.0 * i, 2.0 * i, 3.0 * i, 4.0 * i, 5.0 * i);
    w.close("completed");
  }
  RunReader r(h5);
  const char* names[6] = {"t_s", "Fc_N", "Ff_N", "Fx_N", "Fy_N", "torque_Nm"};
  for (int k = 0; k < 6; ++k) {
    const std::string n = std::string("/force/") + names[k];
    ASSERT_TRUE(r.exists(n)) << n;
    EXPECT_TRUE(r.chunked(n));
    EXPECT_EQ(r.max_shape(n), (std::vector<unsigned long long>{kUnlimited}));
    const auto v = r.read_doubles(n);
    ASSERT_EQ(v.size(), 5u);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(v[i], k == 0 ? 1e-6 * i : 1.0 * k * i);
  }
  const auto lines = lines_of(dir / "rot_force.csv");
  ASSERT_EQ(lines.size(), 6u);  // header + 5 rows
  EXPECT_EQ(lines[0], "t_s,Fc_N,Ff_N,Fx_N,Fy_N,torque_Nm");
}

TEST(OutputH5, AppendAcrossFlushesAndAutoFlush) {
  // 2.5 x kAutoFlushSamples samples with explicit flushes in between: several chunk boundaries,
  // explicit and automatic flushes. Every sample must come back, in order, exactly, in HDF5 and CSV.
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "long.h5").string();
  const std::size_t n = RunWriter::kAutoFlushSamples * 5 / 2;
  {
    RunWriter w(h5, false, false);
    for (std::size_t i = 0; i < n; ++i) {
      w.append_force(1e-7 * i, std::sin(1e-3 * i), std::cos(1e-3 * i));
      if (i == 10 || i == 3000 || i == 3001) w.flush();
    }
    EXPECT_EQ(w.n_force_samples(), n);
    w.flush();
    w.flush();  // a flush with nothing buffered changes nothing
    w.close("completed");
  }
  RunReader r(h5);
  const auto t = r.read_doubles("/force/t_s"), fc = r.read_doubles("/force/Fc_N"),
             ff = r.read_doubles("/force/Ff_N");
  ASSERT_EQ(t.size(), n);
  ASSERT_EQ(fc.size(), n);
  ASSERT_EQ(ff.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(t[i], 1e-7 * i) << i;
    ASSERT_EQ(fc[i], std::sin(1e-3 * i)) << i;
    ASSERT_EQ(ff[i], std::cos(1e-3 * i)) << i;
  }
  const auto lines = lines_of(dir / "long_force.csv");
  ASSERT_EQ(lines.size(), n + 1);
  EXPECT_EQ(lines[0], "t_s,Fc_N,Ff_N");
  // CSV values round-trip exactly (%.17g).
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, n / 2, n - 1}) {
    std::istringstream in(lines[i + 1]);
    std::string a, b, c;
    std::getline(in, a, ',');
    std::getline(in, b, ',');
    std::getline(in, c, ',');
    EXPECT_EQ(std::stod(a), t[i]);
    EXPECT_EQ(std::stod(b), fc[i]);
    EXPECT_EQ(std::stod(c), ff[i]);
  }
}

TEST(OutputH5, KilledRunLeavesReadableFileUpToLastFlush) {
  // A child process writes, flushes, buffers more samples and dies by SIGKILL. The file must open,
  // say status "running", and hold exactly the flushed samples and the written frame.
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "killed.h5").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    RunWriter* w = new RunWriter(h5, false, false);  // never destroyed: the process is killed
    w->set_attribute("scene", "orthogonal");
    for (int i = 0; i < 100; ++i) w->append_force(1e-6 * i, 1.0 * i, -1.0 * i);
    w->write_frame(1e-4, make_particles(5));  // flushes the 100 samples
    for (int i = 100; i < 150; ++i) w->append_force(1e-6 * i, 1.0 * i, -1.0 * i);
    w->set_attribute("wall_s", 1.0);  // modified after the last flush
    ::kill(::getpid(), SIGKILL);
    ::_exit(3);  // not reached
  }
  int st = 0;
  ASSERT_EQ(::waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(WTERMSIG(st), SIGKILL);

  RunReader r(h5);
  EXPECT_EQ(r.attribute_string("status"), "running");
  EXPECT_EQ(r.attribute_string("scene"), "orthogonal");
  const auto t = r.read_doubles("/force/t_s");
  ASSERT_EQ(t.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(t[i], 1e-6 * i);
  EXPECT_EQ(r.frame_groups(), (std::vector<std::string>{"0000"}));
  EXPECT_EQ(r.shape("/frames/0000/x_m"), (std::vector<unsigned long long>{5, 2}));
  EXPECT_EQ(lines_of(dir / "killed_force.csv").size(), 101u);
  const auto xml = parse_xml(slurp(dir / "killed.xmf"));
  int grids = 0;
  for (const auto& e : xml) grids += (e.name == "Grid" && e.attr.at("GridType") == "Uniform");
  EXPECT_EQ(grids, 1);
}

TEST(OutputH5, StatusLifecycleAndAttributeReplacement) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "st.h5").string();
  RunWriter w(h5, false, false);
  w.set_attribute("wall_s", 1.0);
  w.set_attribute("wall_s", 2.0);        // same type, replaced
  w.set_attribute("n_steps", 5L);
  w.set_attribute("n_steps", "unknown");  // other type, replaced
  w.flush();
  {
    // The flushed state as another reader sees it (same process: HDF5 shares the open file).
    RunReader r(h5);
    EXPECT_EQ(r.attribute_string("status"), "running");
    EXPECT_EQ(r.attribute_double("wall_s"), 2.0);
    EXPECT_EQ(r.attribute_string("n_steps"), "unknown");
  }
  EXPECT_EQ(w.close("interrupted"), "interrupted");
  EXPECT_FALSE(w.is_open());
  EXPECT_EQ(w.close("completed"), "interrupted");  // idempotent
  EXPECT_THROW(w.append_force(0, 0, 0), std::runtime_error);
  EXPECT_EQ(RunReader(h5).attribute_string("status"), "interrupted");
}

TEST(OutputH5, DestructorWithoutCloseMarksInterrupted) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "d.h5").string();
  { RunWriter w(h5, false, false); w.append_force(0.0, 1.0, 2.0); }
  RunReader r(h5);
  EXPECT_EQ(r.attribute_string("status"), "interrupted");
  EXPECT_EQ(r.read_doubles("/force/Fc_N"), std::vector<double>{1.0});
}

TEST(OutputH5, NonFiniteDataIsNeverCompleted) {
  const fs::path dir = test_dir();
  {
    RunWriter w((dir / "a.h5").string(), false, false);
    w.append_force(0.0, 1.0, 2.0);
    w.append_force(1e-6, std::numeric_limits<double>::quiet_NaN(), 2.0);
    const std::string s = w.close("completed");
    EXPECT_EQ(s.rfind("unstable: ", 0), 0u) << s;
    EXPECT_NE(s.find("/force/Fc_N"), std::string::npos) << s;
  }
  EXPECT_EQ(RunReader((dir / "a.h5").string()).attribute_string("status").rfind("unstable: ", 0), 0u);
  {
    RunWriter w((dir / "b.h5").string(), false, false);
    Particles P = make_particles(4);
    P.rho[2] = std::numeric_limits<double>::infinity();
    w.write_frame(0.0, P);
    const std::string s = w.close("completed");
    EXPECT_NE(s.find("/frames/0000/rho_kg_m3"), std::string::npos) << s;
  }
  {
    // The caller's own reason is kept verbatim.
    RunWriter w((dir / "c.h5").string(), false, false);
    EXPECT_EQ(w.close("unstable: density ratio 1.3 at particle 17, step 900"),
              "unstable: density ratio 1.3 at particle 17, step 900");
  }
  EXPECT_EQ(RunReader((dir / "c.h5").string()).attribute_string("status"),
            "unstable: density ratio 1.3 at particle 17, step 900");
}

TEST(OutputH5, FrameDatasetArgumentChecks) {
  const fs::path dir = test_dir();
  RunWriter w((dir / "f.h5").string(), false, false);
  const std::vector<double> v(3, 1.0);
  EXPECT_THROW(w.add_frame_dataset("T_K", v), std::runtime_error);  // no frame yet
  w.write_frame(0.0, make_particles(3));
  EXPECT_THROW(w.add_frame_dataset("T_K", std::vector<double>(2, 1.0)), std::runtime_error);
  EXPECT_THROW(w.add_frame_dataset("p_Pa", v), std::runtime_error);  // duplicate
  EXPECT_NO_THROW(w.add_frame_dataset("T_K", v));
  EXPECT_NO_THROW(w.add_frame_dataset("q_W_m2", std::vector<double>(6, 2.0), 2));
  Particles bad = make_particles(3);
  bad.eps_p.pop_back();
  EXPECT_THROW(w.write_frame(1.0, bad), std::runtime_error);
  w.close("completed");
}

TEST(OutputSafety, RefusesToOverwriteAndLeavesFileByteIdentical) {
  const fs::path dir = test_dir();
  const fs::path h5 = dir / "run.h5";
  { std::ofstream(h5, std::ios::binary) << "precious earlier result\n"; }
  const std::string before = slurp(h5);
  try {
    RunWriter::check_writable(h5.string(), false);
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(h5.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RunWriter(h5.string(), false, false), std::runtime_error);
  EXPECT_EQ(slurp(h5), before);
  EXPECT_FALSE(fs::exists(dir / "run.xmf"));
  EXPECT_FALSE(fs::exists(dir / "run_force.csv"));
  EXPECT_FALSE(fs::exists(dir / "run.partial.h5"));

  // An existing companion (here the CSV) alone is also protected.
  const fs::path csv = dir / "other_force.csv";
  { std::ofstream(csv) << "t_s,Fc_N,Ff_N\n1,2,3\n"; }
  const std::string csv_before = slurp(csv);
  EXPECT_THROW(RunWriter::check_writable((dir / "other.h5").string(), false), std::runtime_error);
  EXPECT_THROW(RunWriter((dir / "other.h5").string(), false, false), std::runtime_error);
  EXPECT_EQ(slurp(csv), csv_before);
  EXPECT_FALSE(fs::exists(dir / "other.h5"));
}

TEST(OutputSafety, OverwriteKeepsEarlierResultUntilCompleted) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "run.h5").string();
  {
    RunWriter w(h5, false, false);
    w.append_force(0.0, 1.0, 1.0);
    w.write_frame(0.0, make_particles(3));
    w.close("completed");
  }
  const std::string h5_before = slurp(h5), xmf_before = slurp(dir / "run.xmf"),
                    csv_before = slurp(dir / "run_force.csv");

  // Second run that goes unstable: the earlier result survives byte for byte.
  {
    RunWriter w(h5, true, false);
    EXPECT_TRUE(w.staged());
    EXPECT_EQ(w.current_paths().h5, (dir / "run.partial.h5").string());
    w.append_force(0.0, 9.0, 9.0);
    w.write_frame(0.0, make_particles(4));
    EXPECT_EQ(slurp(h5), h5_before);
    EXPECT_EQ(w.close("unstable: test"), "unstable: test");
    EXPECT_EQ(w.final_h5_path(), (dir / "run.partial.h5").string());
  }
  EXPECT_EQ(slurp(h5), h5_before);
  EXPECT_EQ(slurp(dir / "run.xmf"), xmf_before);
  EXPECT_EQ(slurp(dir / "run_force.csv"), csv_before);
  EXPECT_EQ(RunReader((dir / "run.partial.h5").string()).attribute_string("status"), "unstable: test");
  EXPECT_NE(slurp(dir / "run.partial.xmf").find("run.partial.h5:/frames/0000/x_m"), std::string::npos);

  // Third run completes: it replaces the result; the staging files are gone.
  {
    RunWriter w(h5, true, false);
    w.append_force(0.0, 7.0, 7.0);
    w.append_force(1e-6, 8.0, 8.0);
    w.write_frame(0.0, make_particles(5));
    EXPECT_EQ(slurp(h5), h5_before);  // still intact while the run is going
    EXPECT_EQ(w.close("completed"), "completed");
    EXPECT_EQ(w.final_h5_path(), h5);
  }
  RunReader r(h5);
  EXPECT_EQ(r.attribute_string("status"), "completed");
  EXPECT_EQ(r.read_doubles("/force/Fc_N"), (std::vector<double>{7.0, 8.0}));
  EXPECT_EQ(r.shape("/frames/0000/x_m"), (std::vector<unsigned long long>{5, 2}));
  EXPECT_EQ(lines_of(dir / "run_force.csv").size(), 3u);
  const std::string xmf = slurp(dir / "run.xmf");
  EXPECT_NE(xmf.find("\"5 2\""), std::string::npos);
  EXPECT_NE(xmf.find(">run.h5:/frames/0000/x_m<"), std::string::npos);
  EXPECT_EQ(xmf.find("partial"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "run.partial.h5"));
  EXPECT_FALSE(fs::exists(dir / "run.partial.xmf"));
  EXPECT_FALSE(fs::exists(dir / "run.partial_force.csv"));
}

// Every file of a run, the restart file included, is named from one stem: before, checkpoint_path
// stripped only ".h5", so "run.hdf5" wrote "run.hdf5.restart" beside "run.xmf" and "run_force.csv".
TEST(OutputPaths, RestartFileSharesTheStemOfTheOtherFiles) {
  for (const std::string ext : {".h5", ".hdf5", ".hdf"}) {
    const std::string h5 = "/tmp/some dir/run" + ext;
    const auto p = RunWriter::final_paths(h5);
    EXPECT_EQ(p.xmf, "/tmp/some dir/run.xmf") << ext;
    EXPECT_EQ(p.csv, "/tmp/some dir/run_force.csv") << ext;
    EXPECT_EQ(cc::drivers::checkpoint_path(h5), "/tmp/some dir/run.restart") << ext;
  }
  // any other name keeps its extension in the stem, for every file alike
  EXPECT_EQ(RunWriter::final_paths("/tmp/run.dat").xmf, "/tmp/run.dat.xmf");
  EXPECT_EQ(cc::drivers::checkpoint_path("/tmp/run.dat"), "/tmp/run.dat.restart");
}

TEST(OutputSafety, UnusableLocationRefusedUpFront) {
  const fs::path dir = test_dir();
  // Missing directory: refused, named, nothing created.
  const fs::path missing = dir / "no_such_dir" / "run.h5";
  try {
    RunWriter::check_writable(missing.string(), true);
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(missing.string()), std::string::npos) << m;
    EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(dir / "no_such_dir"));
  // Parent is a regular file.
  { std::ofstream(dir / "plain") << "x"; }
  EXPECT_THROW(RunWriter::check_writable((dir / "plain" / "run.h5").string(), true),
               std::runtime_error);
  // The path is a directory.
  fs::create_directories(dir / "adir.h5");
  EXPECT_THROW(RunWriter::check_writable((dir / "adir.h5").string(), true), std::runtime_error);
  EXPECT_THROW(RunWriter::check_writable("", true), std::runtime_error);
  // A writable, empty location passes and stays empty.
  EXPECT_NO_THROW(RunWriter::check_writable((dir / "ok.h5").string(), false));
  EXPECT_FALSE(fs::exists(dir / "ok.h5"));
}

TEST(OutputSafety, ReadOnlyDirectoryRefused) {
  if (::geteuid() == 0) GTEST_SKIP() << "root may write into a mode-0555 directory";
  const fs::path dir = test_dir();
  const fs::path ro = dir / "ro";
  fs::create_directories(ro);
  ::chmod(ro.c_str(), 0555);
  try {
    RunWriter::check_writable((ro / "run.h5").string(), false);
    ::chmod(ro.c_str(), 0755);
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not writable"), std::string::npos) << e.what();
  }
  ::chmod(ro.c_str(), 0755);
}

TEST(OutputXdmf, WellFormedAndEveryDataItemResolves) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "movie.h5").string();
  const double times[3] = {0.0, 1e-5, 2.5e-5};
  {
    RunWriter w(h5, false, false);
    for (int f = 0; f < 3; ++f) {
      const Particles P = make_particles(4 + f);
      // frame 0 without a tool outline, frames 1 and 2 with one
      w.write_frame(times[f], P, f == 0 ? std::span<const double>() : std::span<const double>(kOutline));
      if (f == 2) w.add_frame_dataset("T_K", std::vector<double>(6, 300.0));
      // The XDMF on disk is complete after every frame: one spatial collection per frame.
      const auto partial = parse_xml(slurp(dir / "movie.xmf"));
      int frames = 0;
      for (const auto& e : partial)
        frames += (e.name == "Grid" && e.attr.count("CollectionType") && e.attr.at("CollectionType") == "Spatial");
      EXPECT_EQ(frames, f + 1);
    }
    w.close("completed");
  }
  // Move the pair to another directory: the relative (basename) references must still resolve.
  const fs::path moved = dir / "moved";
  fs::create_directories(moved);
  fs::rename(dir / "movie.h5", moved / "movie.h5");
  fs::rename(dir / "movie.xmf", moved / "movie.xmf");
  const auto xml = parse_xml(slurp(moved / "movie.xmf"));
  ASSERT_FALSE(xml.empty());
  EXPECT_EQ(xml.front().name, "Xdmf");
  RunReader r((moved / "movie.h5").string());

  std::vector<double> grid_times;
  std::size_t n_hdf = 0, n_geom = 0, n_tool = 0, n_conn = 0;
  bool seen_T = false, temporal = false;
  std::string grid, topology_n, attribute;  // the uniform grid, its node count, the attribute we are in
  for (std::size_t k = 0; k < xml.size(); ++k) {
    const XmlElement& e = xml[k];
    if (e.name == "Grid" && e.attr.at("GridType") == "Collection" && e.attr.at("CollectionType") == "Temporal")
      temporal = true;
    if (e.name == "Grid" && e.attr.at("GridType") == "Uniform") grid = e.attr.at("Name"), attribute.clear();
    if (e.name == "Time") grid_times.push_back(std::stod(e.attr.at("Value")));
    if (e.name == "Topology") {
      if (grid == "particles") {
        EXPECT_EQ(e.attr.at("TopologyType"), "Polyvertex");
        EXPECT_EQ(e.attr.at("NodesPerElement"), "1");
        topology_n = e.attr.at("NumberOfElements");
      } else {
        EXPECT_EQ(grid, "tool");
        EXPECT_EQ(e.attr.at("TopologyType"), "Polyline");
        EXPECT_EQ(e.attr.at("NumberOfElements"), "1");
        EXPECT_EQ(e.attr.at("NodesPerElement"), "5");  // 4 vertices, the first repeated: closed
        topology_n = "4";
        ++n_tool;
      }
    }
    if (e.name == "Geometry") {
      EXPECT_EQ(e.attr.at("GeometryType"), "XY");
      ++n_geom;
    }
    if (e.name == "Attribute") {
      attribute = e.attr.at("Name");
      if (attribute == "T_K") seen_T = true;
      EXPECT_EQ(e.attr.at("AttributeType"), attribute == "v_m_s" ? "Vector" : "Scalar") << attribute;
    }
    if (e.name != "DataItem") continue;
    if (e.attr.at("Format") == "XML") {  // the tool's connectivity, inline
      EXPECT_EQ(xml[k - 1].name, "Topology");
      EXPECT_EQ(e.text, "0 1 2 3 0");
      continue;
    }
    ++n_hdf;
    EXPECT_EQ(e.attr.at("Format"), "HDF");
    const std::size_t colon = e.text.find(':');
    ASSERT_NE(colon, std::string::npos) << e.text;
    const std::string file = e.text.substr(0, colon), ds = e.text.substr(colon + 1);
    EXPECT_EQ(file, "movie.h5") << "must be the basename, relative to the .xmf";
    EXPECT_TRUE(fs::exists(moved / file));
    ASSERT_TRUE(r.exists(ds)) << ds;
    // Dimensions attribute equals the dataset shape; first dimension equals the grid's node count.
    std::string dims;
    for (auto d : r.shape(ds)) {
      if (!dims.empty()) dims += ' ';
      dims += std::to_string(d);
    }
    EXPECT_EQ(e.attr.at("Dimensions"), dims) << ds;
    EXPECT_EQ(std::to_string(r.shape(ds)[0]), topology_n) << ds;
    if (xml[k - 1].name == "Topology") {  // explicit connectivity 0 ... N-1: every reader makes N cells
      ++n_conn;
      EXPECT_EQ(ds, "/xdmf/particle_index_" + topology_n);
      const auto ids = r.read_i32(ds);
      for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], static_cast<std::int32_t>(i));
    }
    if (xml[k - 1].name == "Geometry") {
      EXPECT_EQ(ds.substr(ds.find_last_of('/')), grid == "tool" ? "/tool_outline_m" : "/x_m");
    }
    if (attribute == "v_m_s") {  // the 3-component copy: Calculator and Glyph take it as a vector
      EXPECT_EQ(ds.substr(ds.find_last_of('/')), "/v_xyz_m_s");
      EXPECT_EQ(r.shape(ds)[1], 3u);
    }
  }
  EXPECT_TRUE(temporal);
  EXPECT_EQ(grid_times, (std::vector<double>{times[0], times[1], times[2]}));
  EXPECT_EQ(n_geom, 3u + 2u);  // particles in every frame, the tool in frames 1 and 2
  EXPECT_EQ(n_tool, 2u);
  EXPECT_EQ(n_conn, 3u);
  EXPECT_EQ(n_hdf, 3u * 8u + 2u + 1u);  // per frame: connectivity, x_m, 6 attributes; tool x 2; T_K once
  EXPECT_TRUE(seen_T);
}

// Frames follow the particle-field table (sph/particle_fields.hpp): every row with a frame name is
// written with the table's unit when its array exists (T_K and damage only for a model that has them),
// and the frame's attribute particle_fields lists exactly the per-particle datasets, also those added by
// add_frame_dataset. Fails when a table row is not written or the list misses a dataset.
TEST(OutputH5, FramesFollowTheParticleFieldTable) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "fields.h5").string();
  const Particles plain = make_particles(5);
  Particles jc = make_particles(5);
  jc.T.assign(5, 300.0);
  jc.damage.assign(5, 0.25);
  const std::vector<double> extra(5, 1.0);
  {
    RunWriter w(h5, false, false);
    w.write_frame(0.0, plain);
    w.write_frame(1e-6, jc);
    w.add_frame_dataset("extra_m", extra);
    w.close("completed");
  }
  RunReader r(h5);
  const auto listed = [&](const std::string& frame) {
    std::set<std::string> names;
    H5::H5File file(h5, H5F_ACC_RDONLY);
    H5::Attribute a = file.openGroup("/frames/" + frame).openAttribute("particle_fields");
    std::string text;
    a.read(a.getStrType(), text);
    std::stringstream ss(text);
    for (std::string n; std::getline(ss, n, ',');) names.insert(n);
    return names;
  };
  const std::set<std::string> base = {"x_m", "v_m_s", "von_mises_Pa", "rho_kg_m3", "p_Pa", "eps_p", "body"};
  EXPECT_EQ(listed("0000"), base);
  std::set<std::string> with_jc = base;
  with_jc.insert({"T_K", "damage", "extra_m"});
  EXPECT_EQ(listed("0001"), with_jc);
  for (const auto& frame : {"0000", "0001"})
    for (const auto& name : listed(frame)) {
      const std::string path = std::string("/frames/") + frame + "/" + name;
      ASSERT_TRUE(r.exists(path)) << path;
      EXPECT_EQ(r.shape(path).at(0), 5u) << path;
    }
  for (const cc::sph::ParticleField& f : cc::sph::kParticleFields) {
    if (!f.frame_name) continue;
    EXPECT_EQ(r.object_attribute_string(std::string("/frames/0001/") + f.frame_name, "units"), f.unit) << f.name;
  }
  EXPECT_EQ(r.read_doubles("/frames/0001/T_K").at(2), 300.0);
  EXPECT_EQ(r.read_doubles("/frames/0001/damage").at(4), 0.25);
  EXPECT_FALSE(r.exists("/frames/0000/T_K"));
}

// ------------------------------------------------------------------------------------------------
// 3D frames (issue 33): x_m and v_m_s N x 3, the six-component deviatoric stress, von Mises from all six,
// root attribute dimension = 3, and the tool as the closed triangle surface of its extruded outline.

namespace {

// The synthetic 3-D set: a 3 x 4 x 5 lattice of spacing kDx3 (x, y, z), z centred on 0, so z spans
// [-2 dx, 2 dx] (the slab z in [-W/2, W/2] with W = 4 dx), with distinct known values per particle.
constexpr double kDx3 = 1e-5;                       // lattice spacing [m]
constexpr std::size_t kNx3 = 3, kNy3 = 4, kNz3 = 5;  // particles along x, y, z
constexpr double kSlabHalfWidth3 = 2.0 * kDx3;      // W/2 [m]
constexpr double kToolHalfWidth3 = 3.0 * kDx3;      // Wt/2 > W/2 [m]
// The deviatoric stress of particle 0 [Pa] (trace-free: 1 + 2 - 3 = 0); particle i has (1 + i/100) times it.
// von Mises of it: sqrt(1.5 ((1^2 + 2^2 + 3^2) + 2 (0.4^2 + 0.5^2 + 0.6^2))) MPa = sqrt(1.5 * 15.54) MPa
// = sqrt(23.31) MPa.
constexpr double kSxx3 = 1e6, kSyy3 = 2e6, kSzz3 = -3e6, kSxy3 = 4e5, kSxz3 = 5e5, kSyz3 = 6e5;

Particles make_lattice_3d() {
  Particles P;
  for (std::size_t iz = 0; iz < kNz3; ++iz)
    for (std::size_t iy = 0; iy < kNy3; ++iy)
      for (std::size_t ix = 0; ix < kNx3; ++ix) {
        const std::size_t i = P.size();
        const double k = static_cast<double>(i);
        P.add(1e-3 + kDx3 * static_cast<double>(ix), 2e-4 + kDx3 * static_cast<double>(iy),
              kDx3 * (static_cast<double>(iz) - 2.0), 2.7e-12, 2700.0 + k, static_cast<Body>(i % 3));
        P.vx[i] = 13.3 + 0.1 * k;
        P.vy[i] = -0.5 * k;
        P.vz[i] = 0.25 * k - 3.0;
        P.p[i] = 1e6 * k - 3e5;
        P.eps_p[i] = 0.01 * k;
        const double f = 1.0 + 0.01 * k;
        P.sxx[i] = kSxx3 * f;
        P.syy[i] = kSyy3 * f;
        P.szz[i] = kSzz3 * f;
        P.sxy[i] = kSxy3 * f;
        P.sxz[i] = kSxz3 * f;
        P.syz[i] = kSyz3 * f;
      }
  return P;
}

// The real tool profile (rounded edge: an arc of several vertices), placed in the world at (x0, y0).
std::vector<double> tool_outline_3d(double x0, double y0) {
  cc::contact::ToolProfileParams pp;
  pp.edge_radius = 2e-5;
  pp.rake_length = 2e-4;
  pp.flank_length = 2e-4;
  const cc::contact::ToolProfile prof(pp);
  std::vector<double> xy;
  for (const cc::contact::Vec2& v : prof.vertices()) xy.insert(xy.end(), {v.x + x0, v.y + y0});
  return xy;
}

// Shoelace area [m^2], about vertex 0 (coordinates relative to it: no cancellation for a polygon far
// from the origin).
double polygon_area(std::span<const double> xy) {
  const std::size_t k = xy.size() / 2;
  double a2 = 0.0;
  for (std::size_t i = 1; i + 1 < k; ++i) {
    const double ax = xy[2 * i] - xy[0], ay = xy[2 * i + 1] - xy[1];
    const double bx = xy[2 * i + 2] - xy[0], by = xy[2 * i + 3] - xy[1];
    a2 += ax * by - bx * ay;
  }
  return 0.5 * a2;
}

double polygon_perimeter(std::span<const double> xy) {
  const std::size_t k = xy.size() / 2;
  double p = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t j = (i + 1) % k;
    p += std::hypot(xy[2 * j] - xy[2 * i], xy[2 * j + 1] - xy[2 * i + 1]);
  }
  return p;
}

// Even-odd point-in-polygon test (the point is never on the boundary where it is used).
bool inside_polygon(std::span<const double> xy, double px, double py) {
  const std::size_t k = xy.size() / 2;
  bool in = false;
  for (std::size_t i = 0, j = k - 1; i < k; j = i++) {
    const double xi = xy[2 * i], yi = xy[2 * i + 1], xj = xy[2 * j], yj = xy[2 * j + 1];
    if ((yi > py) != (yj > py) && px < xi + (py - yi) * (xj - xi) / (yj - yi)) in = !in;
  }
  return in;
}

// The surface (2K x 3 vertices, T x 3 triangles) of the polygon xy (K vertices, CCW) extruded over
// z in [-w, w]: the vertex layers, T = 4K - 4 (none of the test polygons has a collinear vertex that ear
// clipping drops), the area 2 A + P 2 w to 1e-12 relative, closed and consistently oriented (every directed
// edge once, and its reverse once), and every triangle's normal pointing out of the prism: a point a small
// step along the normal from its centroid is outside the prism, the step against it inside.
void expect_closed_outward_prism(std::span<const double> verts, std::span<const std::int32_t> tris,
                                 std::span<const double> xy, double w, const std::string& what) {
  SCOPED_TRACE(what);
  const std::size_t k = xy.size() / 2;
  ASSERT_EQ(verts.size(), 6 * k);
  for (std::size_t layer = 0; layer < 2; ++layer)
    for (std::size_t i = 0; i < k; ++i) {
      const double* v = &verts[3 * (layer * k + i)];
      EXPECT_EQ(v[0], xy[2 * i]);
      EXPECT_EQ(v[1], xy[2 * i + 1]);
      EXPECT_EQ(v[2], layer == 0 ? -w : w);
    }
  ASSERT_EQ(tris.size(), 3 * (4 * k - 4));
  double area = 0.0;
  std::map<std::pair<std::int32_t, std::int32_t>, int> edges;
  double size = 0.0;
  for (std::size_t i = 0; i < k; ++i) size = std::max({size, std::abs(xy[2 * i]), std::abs(xy[2 * i + 1])});
  const double step = 1e-6 * std::max(size, w);
  int outward = 0;
  for (std::size_t t = 0; t < tris.size() / 3; ++t) {
    const std::int32_t* c = &tris[3 * t];
    for (int e = 0; e < 3; ++e) {
      ASSERT_GE(c[e], 0);
      ASSERT_LT(c[e], static_cast<std::int32_t>(2 * k));
      ++edges[{c[e], c[(e + 1) % 3]}];
    }
    const double* p0 = &verts[3 * static_cast<std::size_t>(c[0])];
    const double* p1 = &verts[3 * static_cast<std::size_t>(c[1])];
    const double* p2 = &verts[3 * static_cast<std::size_t>(c[2])];
    const double a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    const double b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    const double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    ASSERT_GT(len, 0.0) << "degenerate triangle " << t;
    area += 0.5 * len;
    const auto in_prism = [&](double s) {
      double q[3];
      for (int d = 0; d < 3; ++d) q[d] = (p0[d] + p1[d] + p2[d]) / 3.0 + s * step * n[d] / len;
      return std::abs(q[2]) < w && inside_polygon(xy, q[0], q[1]);
    };
    const bool ok = !in_prism(+1.0) && in_prism(-1.0);
    EXPECT_TRUE(ok) << "triangle " << t << " (" << c[0] << ", " << c[1] << ", " << c[2]
                    << ") has an inward normal";
    outward += ok;
  }
  EXPECT_EQ(outward, static_cast<int>(tris.size() / 3));
  const double want = 2.0 * polygon_area(xy) + polygon_perimeter(xy) * 2.0 * w;
  EXPECT_NEAR(area, want, 1e-12 * want) << "surface area of the extruded prism";
  for (const auto& [edge, count] : edges) {
    EXPECT_EQ(count, 1) << "directed edge " << edge.first << " -> " << edge.second << " used " << count << " times";
    EXPECT_EQ(edges.count({edge.second, edge.first}), 1u)
        << "edge " << edge.first << " -> " << edge.second << " has no opposite: the surface is not closed";
  }
}

// The directory of the 3-D file: $CC_OUTPUT3D_DIR when set (the ParaView test, tests/paraview.cmake, opens
// the file written there; nothing is removed), else a fresh test directory.
fs::path output3d_dir() {
  if (const char* d = std::getenv("CC_OUTPUT3D_DIR"); d && *d) {
    fs::create_directories(d);
    return d;
  }
  return test_dir();
}

}  // namespace

// The 3-D frame layout read back with the HDF5 C++ API: shapes, values (exact), units, von Mises from all
// six components against the hand value, the tool's extruded surface. Also writes the ParaView test's file
// (lattice3d.h5/.xmf, 2 frames; the second with the tool moved by -dx in x).
TEST(Output3d, FrameLayoutValuesUnitsAndToolSurface) {
  const fs::path dir = output3d_dir();
  const std::string h5 = (dir / "lattice3d.h5").string();
  const Particles P = make_lattice_3d();
  const std::size_t n = P.size();
  ASSERT_EQ(n, kNx3 * kNy3 * kNz3);
  const std::vector<double> tool0 = tool_outline_3d(1.05e-3, 2.1e-4), tool1 = tool_outline_3d(1.05e-3 - kDx3, 2.1e-4);
  const std::size_t k = tool0.size() / 2;
  ASSERT_GE(k, 6u) << "the rounded profile has an arc of several vertices";
  {
    RunWriter w(h5, true, false);
    EXPECT_EQ(w.write_frame(0.0, P, tool0, kToolHalfWidth3), 0u);
    EXPECT_EQ(w.write_frame(1e-5, P, tool1, kToolHalfWidth3), 1u);
    EXPECT_EQ(w.close("completed"), "completed");
  }
  RunReader r(h5);
  EXPECT_EQ(r.attribute_long("dimension"), 3);
  for (const char* g : {"/frames/0000", "/frames/0001"}) {
    SCOPED_TRACE(g);
    const std::string G = g;
    const auto x = r.read_doubles(G + "/x_m"), v = r.read_doubles(G + "/v_m_s");
    EXPECT_EQ(r.shape(G + "/x_m"), (std::vector<unsigned long long>{n, 3}));
    EXPECT_EQ(r.shape(G + "/v_m_s"), (std::vector<unsigned long long>{n, 3}));
    EXPECT_FALSE(r.exists(G + "/v_xyz_m_s")) << "3D: the XDMF vector reads v_m_s itself";
    EXPECT_EQ(r.shape(G + "/stress_dev_Pa"), (std::vector<unsigned long long>{n, 6}));
    EXPECT_EQ(r.object_attribute_string(G + "/stress_dev_Pa", "components"), "xx,yy,zz,xy,yz,xz");
    EXPECT_EQ(std::string(kStressDevComponents), "xx,yy,zz,xy,yz,xz");
    const auto s = r.read_doubles(G + "/stress_dev_Pa"), vm = r.read_doubles(G + "/von_mises_Pa");
    ASSERT_EQ(x.size(), 3 * n);
    ASSERT_EQ(s.size(), 6 * n);
    ASSERT_EQ(vm.size(), n);
    double zmin = 1.0, zmax = -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(x[3 * i], P.x[i]);
      EXPECT_EQ(x[3 * i + 1], P.y[i]);
      EXPECT_EQ(x[3 * i + 2], P.z[i]);
      EXPECT_EQ(v[3 * i], P.vx[i]);
      EXPECT_EQ(v[3 * i + 1], P.vy[i]);
      EXPECT_EQ(v[3 * i + 2], P.vz[i]);
      const double want_s[6] = {P.sxx[i], P.syy[i], P.szz[i], P.sxy[i], P.syz[i], P.sxz[i]};
      for (int c = 0; c < 6; ++c) EXPECT_EQ(s[6 * i + c], want_s[c]) << "particle " << i << " column " << c;
      const double hand = std::sqrt(23.31) * 1e6 * (1.0 + 0.01 * static_cast<double>(i));  // see kSxx3
      EXPECT_NEAR(vm[i], hand, 1e-14 * hand) << "particle " << i;
      zmin = std::min(zmin, x[3 * i + 2]);
      zmax = std::max(zmax, x[3 * i + 2]);
    }
    EXPECT_EQ(zmin, -kSlabHalfWidth3);
    EXPECT_EQ(zmax, kSlabHalfWidth3);
    EXPECT_EQ(r.read_doubles(G + "/p_Pa"), std::vector<double>(P.p.begin(), P.p.end()));
    EXPECT_EQ(r.read_doubles(G + "/eps_p"), std::vector<double>(P.eps_p.begin(), P.eps_p.end()));
    EXPECT_EQ(r.read_u8(G + "/body"), P.body);
    for (const auto& [ds, units] : std::vector<std::pair<std::string, std::string>>{
             {"x_m", "m"}, {"v_m_s", "m/s"}, {"stress_dev_Pa", "Pa"}, {"von_mises_Pa", "Pa"}, {"p_Pa", "Pa"},
             {"rho_kg_m3", "kg/m^3"}, {"eps_p", "1"}, {"body", "1"}, {"tool_outline_m", "m"},
             {"tool_surface_m", "m"}, {"tool_triangles", "1"}})
      EXPECT_EQ(r.object_attribute_string(G + "/" + ds, "units"), units) << ds;
    // the tool: the outline (K x 2, as in 2D) and its extrusion over z in [-Wt/2, Wt/2]
    const std::vector<double>& tool = G == "/frames/0000" ? tool0 : tool1;
    EXPECT_EQ(r.shape(G + "/tool_outline_m"), (std::vector<unsigned long long>{k, 2}));
    EXPECT_EQ(r.read_doubles(G + "/tool_outline_m"), tool);
    EXPECT_EQ(r.shape(G + "/tool_surface_m"), (std::vector<unsigned long long>{2 * k, 3}));
    EXPECT_EQ(r.shape(G + "/tool_triangles"), (std::vector<unsigned long long>{4 * k - 4, 3}));
    EXPECT_EQ(r.object_attribute_double(G + "/tool_surface_m", "half_width_m"), kToolHalfWidth3);
    expect_closed_outward_prism(r.read_doubles(G + "/tool_surface_m"), r.read_i32(G + "/tool_triangles"), tool,
                                kToolHalfWidth3, "file " + G);
  }
}

// The XDMF of a 3-D frame: geometry XYZ (N x 3), v_m_s a Vector on the N x 3 v_m_s itself, stress_dev_Pa a
// 6-component Matrix (every ParaView reader keeps its 6 components; a Tensor6 becomes 9 in XDMFReader), the
// tool a Triangle topology over tool_surface_m; every HDF DataItem's Dimensions equal the dataset's shape.
TEST(Output3d, XdmfGridsOfA3dFrame) {
  const fs::path dir = test_dir();
  const std::string h5 = (dir / "run3d.h5").string();
  const Particles P = make_lattice_3d();
  const std::vector<double> tool = tool_outline_3d(1.05e-3, 2.1e-4);
  const std::size_t n = P.size(), k = tool.size() / 2;
  {
    RunWriter w(h5, false, false);
    w.write_frame(0.0, P, tool, kToolHalfWidth3);
    w.close("completed");
  }
  const auto xml = parse_xml(slurp(dir / "run3d.xmf"));
  RunReader r(h5);
  std::string grid, attribute, parent;
  std::map<std::string, std::string> seen;  // what each checked element said
  std::size_t n_hdf = 0;
  for (std::size_t q = 0; q < xml.size(); ++q) {
    const XmlElement& e = xml[q];
    if (e.name == "Grid" && e.attr.at("GridType") == "Uniform") grid = e.attr.at("Name"), attribute.clear();
    if (e.name == "Topology") {
      seen[grid + " topology"] = e.attr.at("TopologyType") + " " + e.attr.at("NumberOfElements") + " " +
                                 e.attr.at("NodesPerElement");
    }
    if (e.name == "Geometry") seen[grid + " geometry"] = e.attr.at("GeometryType");
    if (e.name == "Attribute") {
      attribute = e.attr.at("Name");
      seen[attribute] = e.attr.at("AttributeType");
    }
    if (e.name == "Topology" || e.name == "Geometry" || e.name == "Attribute") parent = e.name;
    if (e.name != "DataItem") continue;
    ASSERT_EQ(e.attr.at("Format"), "HDF") << "3D: no inline connectivity";
    ++n_hdf;
    const std::string ds = e.text.substr(e.text.find(':') + 1);
    ASSERT_TRUE(r.exists(ds)) << ds;
    std::string dims;
    for (auto d : r.shape(ds)) dims += (dims.empty() ? "" : " ") + std::to_string(d);
    EXPECT_EQ(e.attr.at("Dimensions"), dims) << ds;
    const std::string key = grid + " " + (parent == "Attribute" ? attribute : parent) + " data";
    seen[key] = ds.substr(ds.find_last_of('/') + 1) + " " + dims;
  }
  const std::string N = std::to_string(n), T = std::to_string(4 * k - 4), V = std::to_string(2 * k);
  EXPECT_EQ(seen["particles geometry"], "XYZ");
  EXPECT_EQ(seen["particles Geometry data"], "x_m " + N + " 3");
  EXPECT_EQ(seen["v_m_s"], "Vector");
  EXPECT_EQ(seen["particles v_m_s data"], "v_m_s " + N + " 3");
  EXPECT_EQ(seen["stress_dev_Pa"], "Matrix");
  EXPECT_EQ(seen["particles stress_dev_Pa data"], "stress_dev_Pa " + N + " 6");
  EXPECT_EQ(seen["von_mises_Pa"], "Scalar");
  EXPECT_EQ(seen["tool topology"], "Triangle " + T + " 3");
  EXPECT_EQ(seen["tool Topology data"], "tool_triangles " + T + " 3");
  EXPECT_EQ(seen["tool geometry"], "XYZ");
  EXPECT_EQ(seen["tool Geometry data"], "tool_surface_m " + V + " 3");
  // connectivity, x_m, v_m_s, von_mises_Pa, rho, p, eps_p, body, stress_dev_Pa; the tool's triangles, vertices
  EXPECT_EQ(n_hdf, 9u + 2u);
}

// extrude_polygon on convex and non-convex profiles: closed, outward, the prism's surface area; and
// triangulate_polygon's triangles add up to the polygon's area, each counter-clockwise.
TEST(Output3d, ExtrudedSurfaceOfConvexAndNonConvexOutlines) {
  const std::vector<std::pair<std::string, std::vector<double>>> polys = {
      {"rounded tool profile", tool_outline_3d(0.0, 0.0)},
      {"sharp tool profile, moved", [] {
         cc::contact::ToolProfileParams pp;
         pp.rake_deg = -10.0;
         const cc::contact::ToolProfile prof(pp);
         std::vector<double> xy;
         for (const auto& v : prof.vertices()) xy.insert(xy.end(), {v.x + 0.3, v.y - 0.1});
         return xy;
       }()},
      // a U (comb): reflex corners at vertices 4 and 5; area 5, perimeter 12
      {"U shape", {0, 0, 3, 0, 3, 2, 2, 2, 2, 1, 1, 1, 1, 2, 0, 2}},
      // the same U starting on a prong: a fan from vertex 0 would cross the notch (e.g. its triangle
      // 0, 2, 3 covers (1.5, 1.5), outside the polygon)
      {"U shape from a prong", {0, 2, 0, 0, 3, 0, 3, 2, 2, 2, 2, 1, 1, 1, 1, 2}},
      // a square with a notch whose bottom, vertex 0, is reflex
      {"notched square", {1.0, 0.8, 0.0, 2.0, 0.0, 0.0, 2.0, 0.0, 2.0, 2.0}},
      // a collinear vertex (1, 0) on the bottom edge
      {"rectangle with a collinear vertex", {0, 0, 1, 0, 2, 0, 2, 1, 0, 1}},
  };
  for (const auto& [name, xy] : polys) {
    const auto tris = triangulate_polygon(xy);
    EXPECT_EQ(tris.size(), xy.size() / 2 - 2) << name;
    double area = 0.0;
    for (const auto& t : tris) {
      const double* a = &xy[2 * static_cast<std::size_t>(t[0])];
      const double* b = &xy[2 * static_cast<std::size_t>(t[1])];
      const double* c = &xy[2 * static_cast<std::size_t>(t[2])];
      const double a2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      EXPECT_GT(a2, 0.0) << name << ": a clockwise or degenerate triangle";
      // each triangle lies inside the polygon (its centroid does; with the area sum: no overlap, no gap)
      EXPECT_TRUE(inside_polygon(xy, (a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0)) << name;
      area += 0.5 * a2;
    }
    EXPECT_NEAR(area, polygon_area(xy), 1e-12 * polygon_area(xy)) << name;
    const double w = name.starts_with("U shape") || name.starts_with("notched") || name.starts_with("rect") ? 0.75
                                                                                                     : 2.5e-4;
    const ExtrudedSurface s = extrude_polygon(xy, w);
    expect_closed_outward_prism(s.vertices_m, s.triangles, xy, w, name);
  }
  EXPECT_EQ(polygon_area(polys[2].second), 5.0);
  EXPECT_EQ(polygon_perimeter(polys[2].second), 12.0);
}

// What the 3-D output refuses, each with a message that names the argument.
TEST(Output3d, ArgumentChecks) {
  const auto throws_with = [](auto&& f, const std::string& part) {
    try {
      f();
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "no exception; expected one naming '" << part << "'";
  };
  const std::vector<double> square = {0, 0, 1, 0, 1, 1, 0, 1};
  const std::vector<double> clockwise = {0, 0, 0, 1, 1, 1, 1, 0};
  const std::vector<double> bow_tie = {0, 0, 1, 1, 1, 0, 0, 1};
  throws_with([&] { triangulate_polygon(clockwise); }, "counter-clockwise");
  throws_with([&] { triangulate_polygon(bow_tie); }, "tool outline polygon");
  throws_with([&] { triangulate_polygon(std::vector<double>{0, 0, 1, 0}); }, "at least 3 vertices");
  throws_with([&] { triangulate_polygon(std::vector<double>{0, 0, 1, 0, NAN, 1}); }, "not finite");
  throws_with([&] { extrude_polygon(square, 0.0); }, "half_width_m");
  throws_with([&] { extrude_polygon(square, std::numeric_limits<double>::infinity()); }, "half_width_m");

  const fs::path dir = test_dir();
  RunWriter w((dir / "bad.h5").string(), false, false);
  const Particles P3 = make_lattice_3d(), P2 = make_particles(4);
  throws_with([&] { w.write_frame(0.0, P3, square, -1e-4); }, "tool_half_width_m");
  throws_with([&] { w.write_frame(0.0, P3, square, NAN); }, "tool_half_width_m");
  throws_with([&] { w.write_frame(0.0, P2, square, 1e-4); }, "3-D particles");
  throws_with([&] { w.write_frame(0.0, P3, {}, 1e-4); }, "a tool outline");
  throws_with([&] { w.write_frame(0.0, P3, clockwise, 1e-4); }, "counter-clockwise");
  Particles short_vz = P3;
  short_vz.vz.pop_back();
  throws_with([&] { w.write_frame(0.0, short_vz); }, "'vz'");
  EXPECT_EQ(w.n_frames(), 0u) << "a refused frame writes nothing";
  // 3D without a half width: the outline alone, drawn as in 2D (closed polyline)
  EXPECT_EQ(w.write_frame(0.0, P3, square), 0u);
  throws_with([&] { w.write_frame(1e-6, P2); }, "one run has one dimension");
  w.close("completed");
  RunReader r((dir / "bad.h5").string());
  EXPECT_EQ(r.attribute_long("dimension"), 3);
  EXPECT_FALSE(r.exists("/frames/0000/tool_surface_m"));
  EXPECT_EQ(r.shape("/frames/0000/tool_outline_m"), (std::vector<unsigned long long>{4, 2}));
  const std::string xmf = slurp(dir / "bad.xmf");
  EXPECT_NE(xmf.find("TopologyType=\"Polyline\""), std::string::npos);
  EXPECT_EQ(xmf.find("TopologyType=\"Triangle\""), std::string::npos);
}
