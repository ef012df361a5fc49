// Tool start for any rake (issue 14, item 3): the orthogonal scene places the tool so that its whole
// profile is at least 1 dx clear of the workpiece at t = 0, for negative and positive rakes alike, and
// the run then completes. Before the fix a rake of -20 deg started with the rake face inside the
// workpiece (it leans forward) and stopped at step 10 with a density-ratio error.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "contact/distance2d.hpp"
#include "contact/tool_profile.hpp"
#include "drivers/options.hpp"
#include "run_options.hpp"
#include "drivers/run.hpp"
#include "drivers/scene.hpp"
#include "drivers/tool_model.hpp"
#include "sph/material.hpp"
#include "sph/particles.hpp"

namespace {
namespace fs = std::filesystem;
using namespace cc::drivers;

struct Case {
  double rake_deg;
  std::string tool;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.tool << " rake " << c.rake_deg; }

class ToolStart : public ::testing::TestWithParam<Case> {};

TEST_P(ToolStart, ProfileClearOfTheWorkpieceAndRunCompletes) {
  const Case c = GetParam();
  const fs::path dir = fs::path(CC_BINARY_DIR) / "test-output" / "tool_start";
  fs::create_directories(dir);
  const std::string out = (dir / (c.tool + "_" + std::to_string(static_cast<int>(c.rake_deg * 10)) + ".h5")).string();
  // coarse and short: resolution 4, 0.02 ms (the failure it guards against came at step 10)
  const Options o = cc::test::run_options({"--tool", c.tool, "--rake-deg", std::to_string(c.rake_deg),
                                           "--resolution", "4", "--t-end-ms", "0.02", "--frames", "0", "--threads",
                                           "1", "--quiet", "--overwrite", "--out", out});
  const SceneSetup s = build_scene(o);
  const cc::contact::ToolProfile prof(tool_profile_params(o));
  // the tool as make_tool places it: its lowest point at the depth of cut
  const double lift = prof.bbox_min().y;
  std::vector<cc::contact::Vec2> world;
  for (const auto& v : prof.vertices()) world.push_back({s.tool_x0_m + v.x, s.tool_y0_m - lift + v.y});
  const cc::contact::Polygon2 placed(world);
  // Every workpiece particle centre is >= 1.5 dx from the profile: the profile is >= 1 dx off the
  // workpiece boundary and the centres lie dx/2 inside it (tolerance: round-off of the bisection).
  double dmin = 1e9;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    dmin = std::min(dmin, cc::contact::signed_distance(placed, {s.x[i], s.y[i]}).distance);
  EXPECT_GE(dmin, 1.5 * s.dx_m * (1.0 - 1e-6)) << "closest workpiece particle " << dmin / s.dx_m << " dx";
  // and not so far back that the tool wastes the run: at most 1 dx beyond the clearance for a
  // positive rake (the tip is the frontmost point), and the tool tip still starts left of x = 0
  EXPECT_LT(s.tool_x0_m, 0.0);
  if (c.rake_deg >= 0) {
    EXPECT_LE(dmin, 2.5 * s.dx_m);
  }
  if (c.tool == "sph") {
    // the SPH tool's particles, too, are clear: none within 2 dx of a workpiece particle
    cc::sph::Particles p;
    const cc::sph::ElasticPlastic mat;
    for (std::size_t i = 0; i < s.x.size(); ++i) p.add(s.x[i], s.y[i], 1.0, mat.rho0, s.body[i]);
    const std::size_t nwp = p.size();
    const ToolBuild tb = make_tool(o, planned_runs(o).front(), s, mat, p);
    double pmin = 1e9;
    for (std::size_t k = nwp; k < p.size(); ++k)
      for (std::size_t i = 0; i < nwp; ++i) pmin = std::min(pmin, std::hypot(p.x[k] - p.x[i], p.y[k] - p.y[i]));
    EXPECT_GE(pmin, 2.0 * s.dx_m * (1.0 - 1e-6)) << pmin / s.dx_m << " dx";
  }
  omp_set_num_threads(1);  // as the driver's main does for --threads 1
  const RunResult r = run_simulation(o, planned_runs(o).front());
  EXPECT_EQ(r.exit_code, 0) << r.status;
  EXPECT_EQ(r.status, "completed");
}

INSTANTIATE_TEST_SUITE_P(Rakes, ToolStart,
                         ::testing::Values(Case{-40, "sph"}, Case{-20, "sph"}, Case{0, "sph"}, Case{17.5, "sph"},
                                           Case{40, "sph"}, Case{60, "sph"}, Case{-40, "fem"}, Case{-20, "fem"},
                                           Case{0, "fem"}, Case{17.5, "fem"}, Case{40, "fem"}, Case{60, "fem"}));

TEST(ToolStart, ParserRefusesWhatTheProfileCannotBuildNamingTheOption) {
  // wedge 90 - 80 - 4 = 6 deg: the edge arc's tangent length r / tan(3 deg) = 19 r exceeds the flank
  const char* argv[] = {"cutcompare", "--rake-deg", "80", "--clearance-deg", "4", "--edge-radius-um", "100"};
  const ParseResult r = parse_options(7, argv);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("--edge-radius-um"), std::string::npos) << r.message;
  // rake 60 deg (refused by the profile before issue 14) is now built
  const char* ok[] = {"cutcompare", "--rake-deg", "60", "--out", "/nonexistent-dir/x"};
  const ParseResult r2 = parse_options(5, ok);
  EXPECT_EQ(r2.message.find("rake"), std::string::npos) << r2.message;
}

}  // namespace

namespace {
// Rotational scene: the tool starts on its arc before the entry; its whole profile (as the tool itself
// reports it at t = 0, outline_m) must be clear of every workpiece particle centre by >= 1 dx for both tool
// models and rakes from -20 to 40 deg: no particle inside the tool, and the FE gap s - r_c (r_c = dx/2)
// at least dx/2, so that nothing is in contact at t = 0. Measured: 1.14 dx for every rake (the closest
// point is the tip, which leads on the arc), less than the orthogonal scene's 1.5 dx (test above). Fails
// if the start angle stops accounting for the profile (a rake face leaning into the workpiece).
class RotationalToolStart : public ::testing::TestWithParam<Case> {};

TEST_P(RotationalToolStart, ProfileClearOfTheWorkpiece) {
  const Case c = GetParam();
  const Options o = cc::test::run_options({"--scene", "rotational", "--tool", c.tool, "--rake-deg",
                                           std::to_string(c.rake_deg), "--resolution", "4", "--frames", "0", "--quiet",
                                           "--out", "/tmp/unused.h5"});
  const SceneSetup s = build_scene(o);
  cc::sph::Particles p;
  const cc::sph::ElasticPlastic mat;
  for (std::size_t i = 0; i < s.x.size(); ++i) p.add(s.x[i], s.y[i], 1.0, mat.rho0, s.body[i]);
  const ToolBuild tb = make_tool(o, planned_runs(o).front(), s, mat, p);
  tb.tool->move_to(0.0, p);
  const std::vector<double> xy = tb.tool->outline_m();
  std::vector<cc::contact::Vec2> world;
  for (std::size_t k = 0; k + 1 < xy.size(); k += 2) world.push_back({xy[k], xy[k + 1]});
  ASSERT_GE(world.size(), 3u);
  const cc::contact::Polygon2 placed(world);
  double dmin = 1e9;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (s.body[i] == cc::sph::Body::Workpiece)
      dmin = std::min(dmin, cc::contact::signed_distance(placed, {s.x[i], s.y[i]}).distance);
  EXPECT_GE(dmin, 1.0 * s.dx_m) << "closest workpiece particle " << dmin / s.dx_m << " dx";
}

INSTANTIATE_TEST_SUITE_P(Rakes, RotationalToolStart,
                         ::testing::Values(Case{-20, "sph"}, Case{0, "sph"}, Case{17.5, "sph"}, Case{40, "sph"},
                                           Case{-20, "fem"}, Case{0, "fem"}, Case{17.5, "fem"}, Case{40, "fem"}));
}  // namespace
