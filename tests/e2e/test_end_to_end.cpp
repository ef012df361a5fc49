// End-to-end: the cutcompare binary on coarse versions of both scenes with every tool model.
// Each run must complete, write the contract's datasets, give finite forces and a positive mean
// cutting force once the tool is engaged (a tool cutting metal is resisted: Fc > 0, docs/numerics.md §5.3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "drivers/output_h5.hpp"
#include "sph/material.hpp"

namespace {
namespace fs = std::filesystem;

const std::string kBinary = std::string(CC_BINARY_DIR) + "/drivers/cutcompare";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(CC_BINARY_DIR) / "test-output" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int run(const std::string& args) {
  const std::string cmd = kBinary + " " + args + " --quiet --threads 2 > /dev/null";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct Case {
  std::string scene, tool, extra;
  double t_engaged_s;  // after this time the tool is in the workpiece
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.scene << " " << c.tool << " " << c.extra; }

class EndToEnd : public ::testing::TestWithParam<Case> {};

TEST_P(EndToEnd, CompletesWithFinitePositiveCuttingForce) {
  const Case c = GetParam();
  const fs::path dir =
      fresh_dir(c.scene + "_" + c.tool + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                "_" + std::to_string(std::hash<std::string>{}(c.extra)));
  const std::string out = (dir / "run.h5").string();
  ASSERT_EQ(run("--scene " + c.scene + " --tool " + c.tool + " " + c.extra + " --resolution 4 --frames 2 --out " + out), 0);
  cc::drivers::RunReader r(out);
  EXPECT_EQ(r.attribute_string("status"), "completed");
  EXPECT_EQ(r.attribute_string("scene"), c.scene);
  EXPECT_EQ(r.attribute_string("tool"), c.tool);
  EXPECT_GT(r.attribute_long("n_steps"), 100);
  // the validation's analytical band reads the yield stress from the file (paper Table 2: 440 MPa)
  if (r.attribute_string("material") == "epp") {
    EXPECT_EQ(r.attribute_double("yield_stress_MPa"), 440.0);
  }
  const auto t = r.read_doubles("/force/t_s");
  const auto fc = r.read_doubles("/force/Fc_N");
  const auto ff = r.read_doubles("/force/Ff_N");
  ASSERT_EQ(t.size(), fc.size());
  ASSERT_GT(t.size(), 10u);
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    ASSERT_TRUE(std::isfinite(fc[k]) && std::isfinite(ff[k])) << "sample " << k;
    if (t[k] > c.t_engaged_s) {
      sum += fc[k];
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(sum / n, 0.0) << "mean cutting force after engagement";
  if (c.scene == "rotational") {
    EXPECT_TRUE(r.exists("/force/Fx_N") && r.exists("/force/Fy_N") && r.exists("/force/torque_Nm"));
  }
  // --frames 2: the start state at t = 0 and two more; the tool outline in every frame (issue 15)
  const auto frames = r.frame_groups();
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(r.object_attribute_double("/frames/" + frames[0], "t_s"), 0.0);
  const auto o0 = r.read_doubles("/frames/" + frames[0] + "/tool_outline_m");
  ASSERT_GE(o0.size(), 6u);
  const std::size_t K = o0.size() / 2;
  const auto edge = [&](const std::vector<double>& o, std::size_t k) {
    const std::size_t j = (k + 1) % K;
    return std::hypot(o[2 * j] - o[2 * k], o[2 * j + 1] - o[2 * k + 1]);
  };
  for (const auto& f : frames) {
    const std::string g = "/frames/" + f + "/";
    const auto o = r.read_doubles(g + "tool_outline_m");
    ASSERT_EQ(o.size(), o0.size()) << f;
    // rigid: every edge keeps its length (round-off of the pose only)
    for (std::size_t k = 0; k < K; ++k) EXPECT_NEAR(edge(o, k), edge(o0, k), 1e-12) << f << " edge " << k;
    if (c.tool == "sph") {  // the SPH tool particles (body 2) lie inside the outline they fill
      const auto x = r.read_doubles(g + "x_m");
      const auto body = r.read_u8(g + "body");
      for (std::size_t i = 0; i < body.size(); ++i) {
        if (body[i] != 2) continue;
        bool inside = false;  // crossing-number test
        for (std::size_t k = 0, j = K - 1; k < K; j = k++) {
          const double yk = o[2 * k + 1], yj = o[2 * j + 1];
          if ((yk > x[2 * i + 1]) != (yj > x[2 * i + 1]) &&
              x[2 * i] < o[2 * k] + (x[2 * i + 1] - yk) * (o[2 * j] - o[2 * k]) / (yj - yk))
            inside = !inside;
        }
        ASSERT_TRUE(inside) << f << ": tool particle " << i << " outside the outline";
      }
    }
  }
  if (c.scene == "orthogonal") {  // the outline travels with the tool: V (t - ramp/2) after the C1 ramp
    const std::string last = "/frames/" + frames.back();
    const auto o = r.read_doubles(last + "/tool_outline_m");
    const double tl = r.object_attribute_double(last, "t_s");
    const double V = r.attribute_double("speed_m_min") / 60.0, ramp = r.attribute_double("ramp_us") * 1e-6;
    ASSERT_GT(tl, ramp);
    for (std::size_t k = 0; k < K; ++k) {
      EXPECT_NEAR(o[2 * k] - o0[2 * k], V * (tl - 0.5 * ramp), 1e-12) << "vertex " << k;
      EXPECT_EQ(o[2 * k + 1], o0[2 * k + 1]) << "vertex " << k;
    }
  }
  EXPECT_TRUE(fs::exists(dir / "run.xmf"));
  EXPECT_TRUE(fs::exists(dir / "run_force.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, EndToEnd,
    ::testing::Values(Case{"orthogonal", "sph", "--t-end-ms 0.03", 0.01e-3},
                      Case{"orthogonal", "fem", "--cf 0 --t-end-ms 0.03", 0.01e-3},
                      Case{"orthogonal", "fem", "--cf 0.17 --t-end-ms 0.03", 0.01e-3},
                      Case{"rotational", "sph", "--t-end-ms 0.04", 0.02e-3},
                      Case{"rotational", "fem", "--cf 0 --t-end-ms 0.04", 0.02e-3},
                      Case{"rotational", "fem", "--cf 0.17 --t-end-ms 0.04", 0.02e-3}),
    [](const auto& info) {
      std::string s = info.param.scene + "_" + info.param.tool + "_" + std::to_string(info.index);
      return s;
    });

// Issue 32: with --gradient-correction the orthogonal FE CF 0.17 run at resolution 10 passes the time at
// which the former guard (det N > 0.1) let the density bound stop it: 27 us, a surface particle carried under
// the tool's edge with its support cut by the tool (docs/numerics.md §3.4). This command exits 3 with that
// guard (checked); the 4 mm workpiece is the default run's (a shorter t_end would shorten it).
// A run with `args --gradient-correction` completes within the default upper density bound 1.1.
void expect_completes_with_correction(const std::string& name, const std::string& args) {
  const fs::path dir = fresh_dir(name);
  const std::string out = (dir / "run.h5").string();
  ASSERT_EQ(run(args + " --gradient-correction --frames 0 --out " + out), 0);
  cc::drivers::RunReader r(out);
  EXPECT_EQ(r.attribute_string("status"), "completed");
  EXPECT_LE(r.attribute_double("rho_ratio_max_seen"), 1.1);
}

TEST(EndToEndGradientCorrection, OrthogonalFemPassesTheToolEdge) {
  expect_completes_with_correction("gradient_correction",
                                   "--scene orthogonal --tool fem --cf 0.17 --resolution 10 --t-end-ms 0.035 --length-mm 4");
}

// Issue 32: with --gradient-correction the rotational SPH.NO.F run (default wall state) at resolution 6 passes
// 30 us, where without the tool guard (the correction across the tool interface, docs/numerics.md §3.4) a
// surface particle at the tool's entry went into tension, was drawn into the tool's particles and stopped
// the run on the upper density bound (rho/rho0 = 1.116 at 29.98 us; this command exits 3 with
// tool_share_weight returning 1, checked).
TEST(EndToEndGradientCorrection, RotationalSphPassesTheEntry) {
  expect_completes_with_correction("gradient_correction_rotational_sph",
                                   "--scene rotational --tool sph --resolution 6 --t-end-ms 0.035");
}

// An existing result is never overwritten without --overwrite, and stays byte-identical.
TEST(EndToEndSafety, ExistingOutputIsRefusedAndKept) {
  const fs::path dir = fresh_dir("overwrite");
  const std::string out = (dir / "run.h5").string();
  ASSERT_EQ(run("--tool fem --cf 0 --resolution 4 --t-end-ms 0.005 --frames 0 --out " + out), 0);
  const auto size = fs::file_size(out);
  const auto mtime = fs::last_write_time(out);
  EXPECT_EQ(run("--tool fem --cf 0 --resolution 4 --t-end-ms 0.005 --frames 0 --out " + out), 2);
  EXPECT_EQ(fs::file_size(out), size);
  EXPECT_EQ(fs::last_write_time(out), mtime);
}

}  // namespace

// --dimension 3 (issue 33, docs/numerics.md §11): the orthogonal slab (width = feed, free sides) with each tool
// model (SPH.NO.F also with the gradient correction and its tool-share guard, with adiabatic heating and with
// heat conduction, the FE tool with the JC material and damage) and the rotational 0.1 mm cut complete; the file is 3D (dimension 3, x_m N x 3, nz = round(b/dx) layers,
// every workpiece particle starting inside |z| < b/2, the SPH tool's particles within the tool's half width);
// the mean cutting force after engagement is positive, and the out-of-plane force vanishes by the slab's mirror
// symmetry about z = 0 (lattice and tool are symmetric; only the sums' order differs between z and -z, so
// |mean Fz| <= 1e-6 mean Fc in these short runs: measured ~1e-15); the per-unit-width attribute is Fc / b.
struct Case3d {
  std::string scene, tool, extra;
  double t_engaged_s;
};
void PrintTo(const Case3d& c, std::ostream* os) { *os << c.scene << " " << c.tool << " " << c.extra; }
class EndToEnd3d : public ::testing::TestWithParam<Case3d> {};

TEST_P(EndToEnd3d, CompletesWithPositiveForceAndNoOutOfPlaneForce) {
  const Case3d c = GetParam();
  const fs::path dir = fresh_dir("3d_" + c.scene + "_" + c.tool + "_" + std::to_string(std::hash<std::string>{}(c.extra)));
  const std::string out = (dir / "run.h5").string();
  ASSERT_EQ(run("--dimension 3 --scene " + c.scene + " --tool " + c.tool + " " + c.extra +
                " --resolution 4 --frames 1 --out " + out), 0);
  cc::drivers::RunReader r(out);
  EXPECT_EQ(r.attribute_string("status"), "completed");
  EXPECT_EQ(r.attribute_long("dimension"), 3);
  const double dx = r.attribute_double("dx_m"), b = r.attribute_double("width_mm") * 1e-3;
  EXPECT_EQ(r.attribute_long("n_z_layers"), std::lround(b / dx));
  const auto t = r.read_doubles("/force/t_s"), fc = r.read_doubles("/force/Fc_N"), fz = r.read_doubles("/force/Fz_N");
  ASSERT_EQ(fz.size(), t.size());
  double sc = 0, sz = 0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    ASSERT_TRUE(std::isfinite(fc[k]) && std::isfinite(fz[k])) << "sample " << k;
    if (t[k] > c.t_engaged_s) sc += fc[k], sz += fz[k], ++n;
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(sc / n, 0.0);
  EXPECT_LE(std::abs(sz / n), 1e-6 * sc / n);
  if (c.scene == "orthogonal")  // (the short rotational runs end before their window: no mean)
    EXPECT_NEAR(r.attribute_double("Fc_mean_N_per_mm"), r.attribute_double("Fc_mean_N") / (b * 1e3),
                1e-12 * std::abs(r.attribute_double("Fc_mean_N_per_mm")));
  if (c.scene == "rotational") EXPECT_TRUE(r.exists("/force/Fx_N") && r.exists("/force/torque_Nm"));
  const auto frames = r.frame_groups();
  ASSERT_EQ(frames.size(), 2u);
  const std::string g0 = "/frames/" + frames[0] + "/";
  const auto x = r.read_doubles(g0 + "x_m");
  const auto body = r.read_u8(g0 + "body");
  ASSERT_EQ(x.size(), 3 * body.size());
  const double w = r.attribute_double("tool_half_width_m");
  EXPECT_GT(w, 0.5 * b);
  for (std::size_t i = 0; i < body.size(); ++i) {
    const double z = x[3 * i + 2];
    if (body[i] == 2) ASSERT_LT(std::abs(z), w) << "tool particle " << i;
    else ASSERT_LT(std::abs(z), 0.5 * b) << "workpiece particle " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, EndToEnd3d,
    ::testing::Values(Case3d{"orthogonal", "sph", "--t-end-ms 0.03", 0.01e-3},
                      Case3d{"orthogonal", "fem", "--cf 0.17 --t-end-ms 0.03", 0.01e-3},
                      Case3d{"orthogonal", "sph", "--gradient-correction --t-end-ms 0.03", 0.01e-3},
                      Case3d{"orthogonal", "sph", "--thermal adiabatic --t-end-ms 0.03", 0.01e-3},
                      Case3d{"orthogonal", "fem", "--cf 0.17 --material jc --damage jc --t-end-ms 0.03", 0.01e-3},
                      Case3d{"orthogonal", "sph", "--thermal conduction --t-end-ms 0.03", 0.01e-3},
                      Case3d{"rotational", "sph", "--t-end-ms 0.03", 0.015e-3},
                      Case3d{"rotational", "fem", "--cf 0 --t-end-ms 0.03", 0.015e-3}),
    [](const auto& info) { return info.param.scene + "_" + info.param.tool + "_" + std::to_string(info.index); });

// Heat in 3D (--thermal adiabatic): the budget attributes are the slab's totals [J], as the forces are [N]
// (2D multiplies its per-unit-width values by b). heat_plastic_J equals sum m c (T - T0) over the
// particles of the last frame (m = rho0 dx^3; the tool particles stay at T0 without conduction) to 1e-9:
// the plastic heat is the heat content's change. Checked: with the 2D scaling by b the attribute is 4e-4 of
// the sum (b = 0.4 mm) and the test fails.
TEST(EndToEnd3dHeat, BudgetsAreTheSlabsTotals) {
  const fs::path dir = fresh_dir("3d_heat_totals");
  const std::string out = (dir / "run.h5").string();
  ASSERT_EQ(run("--dimension 3 --tool sph --thermal adiabatic --t-end-ms 0.02 --resolution 4 --frames 1 --out " + out), 0);
  cc::drivers::RunReader r(out);
  const auto frames = r.frame_groups();
  ASSERT_FALSE(frames.empty());
  const std::string g = "/frames/" + frames.back() + "/";
  const auto T = r.read_doubles(g + "T_K");
  const double dx = r.attribute_double("dx_m"), c = r.attribute_double("c_p_J_per_kg_K"), T0 = r.attribute_double("T0_K");
  const double m = cc::sph::ElasticPlastic{}.rho0 * dx * dx * dx;
  double sum = 0;
  for (const double t : T) sum += m * c * (t - T0);
  ASSERT_GT(sum, 0.0);
  EXPECT_NEAR(r.attribute_double("heat_plastic_J"), sum, 1e-9 * sum);
  EXPECT_NEAR(r.attribute_double("heat_content_change_J"), sum, 1e-9 * sum);
}

// Heat conduction in 3D with the FE tool (--thermal conduction; docs/numerics.md §6.6, §11): the lumped tool
// body's heat capacity is rho c A_profile times the tool's width 2 W (the extruded prism), so what it took,
// heat_into_tool_J, equals C (T_tool - T0) at the end (A_profile by the shoelace formula of the frame's
// tool_outline_m): to 1e-6 (a 0.25 K rise on 298 K: round-off 1e-12, measured 6e-12). The heat budget closes
// (heat_budget_error < 1e-9: its terms are exact transfers). With the 2D capacity (no factor 2 W = 1.6 mm)
// the tool's rise would be 625 x larger and the first check fails; with the 3D corrector skipping the
// conduction step (checked) the budget error was 6e-3 (a 0.03 ms run).
TEST(EndToEnd3dHeat, LumpedFeToolTakesTheHeatWithItsWholeWidth) {
  const fs::path dir = fresh_dir("3d_heat_fe_tool");
  const std::string out = (dir / "run.h5").string();
  ASSERT_EQ(run("--dimension 3 --tool fem --cf 0.17 --thermal conduction --t-end-ms 0.02 --resolution 4 --frames 1 --out " +
                out),
            0);
  cc::drivers::RunReader r(out);
  const auto frames = r.frame_groups();
  ASSERT_FALSE(frames.empty());
  const auto o = r.read_doubles("/frames/" + frames.back() + "/tool_outline_m");
  const std::size_t k = o.size() / 2;
  ASSERT_GE(k, 3u);
  double a2 = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t j = (i + 1) % k;
    a2 += o[2 * i] * o[2 * j + 1] - o[2 * j] * o[2 * i + 1];
  }
  const double C = r.attribute_double("tool_density_kg_m3") * r.attribute_double("tool_c_p_J_per_kg_K") * 0.5 *
                   std::abs(a2) * 2.0 * r.attribute_double("tool_half_width_m");
  const auto Tt = r.read_doubles("/force/T_tool_K");
  ASSERT_FALSE(Tt.empty());
  const double gain = C * (Tt.back() - r.attribute_double("T0_K")), into = r.attribute_double("heat_into_tool_J");
  ASSERT_GT(into, 0.0);
  EXPECT_NEAR(gain, into, 1e-6 * into);
  EXPECT_LT(r.attribute_double("heat_budget_error"), 1e-9);
}

// Chip metrics of the edge slices (issue 33: "chip metrics per z-slice, middle and edges"; docs/output.md): the
// outer layer on each side, |z| >= b/2 - dx, as *_edge_m. With periodic sides the cut is the same in every layer
// (the FE tool keeps the slab z-invariant to round-off: positions of all layers agree to 1e-16 m after 0.05 ms),
// so each edge metric equals the middle one to 1e-9 relative (a bin edge moved by round-off would break it:
// none does here). With free sides plane strain does not hold at the edge (the workpiece flows out sideways),
// and the edge chip differs from the middle's: chip length 0.40 against 0.23 mm in this run, asserted as more
// than 10 % apart. Checked: with the edge slice selecting the middle layers the free case fails; with it
// selecting no particle the edge attributes are absent and both cases fail.
TEST(EndToEnd3dSlices, EdgeEqualsMiddleWhenPeriodicDiffersWhenFree) {
  const fs::path dir = fresh_dir("3d_edge_slices");
  for (const std::string sides : {"periodic", "free"}) {
    const std::string out = (dir / (sides + ".h5")).string();
    ASSERT_EQ(run("--dimension 3 --sides " + sides + " --tool fem --cf 0.17 --t-end-ms 0.05 --resolution 4 --frames 1 --out " +
                  out), 0);
    cc::drivers::RunReader r(out);
    for (const char* m : {"chip_length", "contact_length", "rake_standoff"}) {
      const std::string mid = std::string(m) + "_m", edge = std::string(m) + "_edge_m";
      ASSERT_TRUE(r.has_attribute(mid) && r.has_attribute(edge)) << sides << " " << m;
      const double a = r.attribute_double(mid), e = r.attribute_double(edge);
      if (sides == "periodic") EXPECT_NEAR(e, a, 1e-9 * a) << m;
      if (sides == "free" && std::string(m) == "chip_length") EXPECT_GT(std::abs(e - a), 0.1 * a) << m;
    }
    if (sides == "periodic")
      EXPECT_NEAR(r.attribute_double("chip_thickness_edge_m"), r.attribute_double("chip_thickness_m"),
                  1e-9 * r.attribute_double("chip_thickness_m"));
  }
}
