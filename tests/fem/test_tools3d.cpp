// Both tool models in 3D (issue 33, docs/numerics.md §11): the FE tool's friction in the tangent plane
// against a hand-computed case, its reduction to the 2D contact at v_z = 0, and, through the 3D solver, the
// reaction of either tool equal and opposite to the momentum it gives the workpiece (x, y and z), the
// energy budget with a tool, and the same bits on 1 and 2 threads. Each test names its tolerance and
// the mutation checked against it.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "contact/tool_profile.hpp"
#include "fem/fe_tool.hpp"
#include "tests/fem/flat_top_tool.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"

using namespace cc::contact;
using namespace cc::fem;
using namespace cc::sph;

namespace {
constexpr double kDx = 1e-5;         // lattice spacing [m]
constexpr double kHalfWidth = 2e-4;  // the prism's half width [m]

using cc::test::flat_top_tool;
using cc::test::kSurfaceY;

// One 3D particle of mass m at (x, y, z) with velocity v; returns its index.
std::size_t add3(Particles& p, double x, double y, double z, double vx, double vy, double vz, double m) {
  const std::size_t i = p.add(x, y, z, m, 2780.0, Body::Workpiece);
  p.vx[i] = vx;
  p.vy[i] = vy;
  p.vz[i] = vz;
  return i;
}
}  // namespace

// A particle 0.3 dx inside the flat top face (gap g = -0.3 dx, r_c = 0), tool at rest, first contact step
// (no friction history): f_N = alpha m 0.3 dx / dt^2 along +y; the trial friction is -k dt v_t with
// v_t = (v_x, 0, v_z), k = alpha m / dt^2. Stick (|v| = 2.5 m/s: |trial| = alpha m 2.5 / dt < mu |f_N|) gives
// f_T = -(alpha m / dt) v_t; slip (|v_t| = 100 m/s) gives f_T = -mu |f_N| v_t / |v_t| = mu |f_N| (-0.8, 0, -0.6).
// Both to 1e-12 relative (one rounding per operation). A particle at |z| > half width is beside the tool:
// no contact. Checked: v_z dropped from v_rel fails f_T,z in both cases and the slip magnitudes (x, F_x);
// the friction's z part not added to a_z fails the a_z assertions.
TEST(FeTool3D, FrictionInTheTangentPlaneHandComputed) {
  const double alpha = 0.1, mu = 0.17, dt = 1e-8, m = 2780.0 * kDx * kDx * kDx;
  FeToolParams fp;
  fp.cf = mu;
  fp.alpha_c = alpha;
  fp.half_width_m = kHalfWidth;
  struct Case {
    double vx, vy, vz;
    bool slip;
  };
  for (const Case c : {Case{2.0, -0.5, 1.5, false}, Case{80.0, -1.0, 60.0, true}}) {
    FeTool tool(flat_top_tool(), RigidMotion::translation(0, 0, 0), Pose2{}, fp);
    Particles p;
    const std::size_t i = add3(p, -1.5e-4, kSurfaceY - 0.3 * kDx, 0.3 * kHalfWidth, c.vx, c.vy, c.vz, m);
    const std::size_t out = add3(p, -1.5e-4, kSurfaceY - 0.3 * kDx, 1.2 * kHalfWidth, c.vx, c.vy, c.vz, m);
    tool.move_to(0.0, p);
    tool.add_contribution(p, 0.0, dt);
    const double fn = alpha * m * 0.3 * kDx / (dt * dt);
    const double vt = std::hypot(c.vx, c.vz);
    const double ftx = c.slip ? -mu * fn * c.vx / vt : -(alpha * m / dt) * c.vx;
    const double ftz = c.slip ? -mu * fn * c.vz / vt : -(alpha * m / dt) * c.vz;
    ASSERT_EQ(tool.diagnostics().contacts, 1) << "the particle beside the prism (|z| > W) is not in contact";
    EXPECT_EQ(tool.stick_contacts(), c.slip ? 0 : 1);
    EXPECT_NEAR(p.ax[i] * m, ftx, 1e-12 * fn);
    EXPECT_NEAR(p.ay[i] * m, fn, 1e-12 * fn);
    EXPECT_NEAR(p.az[i] * m, ftz, 1e-12 * fn);
    EXPECT_NEAR(tool.force_x(), -ftx, 1e-12 * fn);
    EXPECT_NEAR(tool.force_y(), -fn, 1e-12 * fn);
    EXPECT_NEAR(tool.force_z(), -ftz, 1e-12 * fn);
    EXPECT_EQ(p.ax[out], 0.0);
    EXPECT_EQ(p.az[out], 0.0);
  }
}

// At v_z = 0 the 3D contact is the 2D one: a layer of particles (2D, mass rho dx^2) and the same layer in 3D
// (mass rho dx^3, any z inside the prism) get per-unit-mass accelerations equal to 1e-13 relative over 20
// steps of a sliding, penetrating contact with friction (the history goes through the 3D return map); the
// z acceleration and F_z stay exactly 0.
TEST(FeTool3D, ReducesTo2DAtZeroOutOfPlaneVelocity) {
  const double dt = 1e-9;
  FeToolParams fp;
  fp.cf = 0.17;
  FeToolParams fp3 = fp;
  fp3.half_width_m = kHalfWidth;
  FeTool t2(flat_top_tool(), RigidMotion::translation(-3.0, 0, 0), Pose2{}, fp);
  FeTool t3(flat_top_tool(), RigidMotion::translation(-3.0, 0, 0), Pose2{}, fp3);
  Particles p2, p3;
  for (int k = 0; k < 12; ++k) {
    const double x = -2.5e-4 + k * kDx, y = kSurfaceY + (k % 3 - 1.2) * 0.2 * kDx;
    const std::size_t i = p2.add(x, y, 2780.0 * kDx * kDx, 2780.0, Body::Workpiece);
    p2.vy[i] = -0.7;
    add3(p3, x, y, (k - 6) * 1e-5, 0.0, -0.7, 0.0, 2780.0 * kDx * kDx * kDx);
  }
  double worst = 0;
  for (int n = 0; n < 20; ++n) {
    const double t = n * dt;
    t2.move_to(t, p2);
    t3.move_to(t, p3);
    for (std::size_t i = 0; i < p2.size(); ++i) p2.ax[i] = p2.ay[i] = p3.ax[i] = p3.ay[i] = p3.az[i] = 0.0;
    t2.add_contribution(p2, t, dt);
    t3.add_contribution(p3, t, dt);
    double scale = 0;
    for (std::size_t i = 0; i < p2.size(); ++i) scale = std::max(scale, std::hypot(p2.ax[i], p2.ay[i]));
    ASSERT_GT(scale, 0.0);
    for (std::size_t i = 0; i < p2.size(); ++i) {
      worst = std::max({worst, std::abs(p2.ax[i] - p3.ax[i]) / scale, std::abs(p2.ay[i] - p3.ay[i]) / scale});
      EXPECT_EQ(p3.az[i], 0.0);
    }
    EXPECT_EQ(t3.force_z(), 0.0);
    for (std::size_t i = 0; i < p2.size(); ++i) {  // move them on a little (penetrate further)
      p2.y[i] -= 0.7 * dt;
      p3.y[i] -= 0.7 * dt;
    }
  }
  EXPECT_LT(worst, 1e-13);
}

namespace {
SolverConfig config3d() {
  SolverConfig cfg;
  cfg.pair_list = PairList::Full;
  cfg.xsph_eps = 0.0;
  return cfg;
}

// A free nx x ny x nz block of workpiece particles (no fixed ones) with its lower face at y0, spacing kDx,
// z centred on 0, moving at (0, vy, 0); the solver's box holds it and a tool above or below.
std::unique_ptr<Solver> block3d(int nx, int ny, int nz, double y0, double vy, PairList list = PairList::Full) {
  const ElasticPlastic mat;
  SolverConfig cfg = config3d();
  cfg.pair_list = list;
  auto s = std::make_unique<Solver>(cfg, mat, kDx, -4e-4, 1e-4, y0 - 2e-4, y0 + (ny + 20) * kDx,
                                    -kHalfWidth - 1e-4, kHalfWidth + 1e-4);
  const double m = mat.rho0 * kDx * kDx * kDx;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t q = s->particles().add(-2.2e-4 + (i + 0.5) * kDx, y0 + (j + 0.5) * kDx,
                                                 (k + 0.5 - 0.5 * nz) * kDx, m, mat.rho0, Body::Workpiece);
        s->particles().vy[q] = vy;
      }
  return s;
}

struct Totals {
  double px = 0, py = 0, pz = 0;
};
Totals workpiece_momentum(const Particles& p) {
  Totals t;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] != static_cast<std::uint8_t>(Body::Workpiece)) continue;
    t.px += p.m[i] * p.vx[i];
    t.py += p.m[i] * p.vy[i];
    t.pz += p.m[i] * p.vz[i];
  }
  return t;
}

// Runs `steps` steps and returns the largest relative momentum residual |P(t) - P(0) + int F_tool dt| /
// int |F_tool| dt over x, y, z, with the energy error at the end (and the force history for the bits test).
struct ToolRun {
  double residual = 0, energy_error = 0, impulse_z = 0, impulse_y = 0;
  std::vector<double> fz;
};
ToolRun run_tool(Solver& s, Tool& tool, int steps) {
  s.add_tool(&tool);
  s.initialize();
  const Totals p0 = workpiece_momentum(s.particles());
  double ix = 0, iy = 0, iz = 0, scale = 0;
  ToolRun r;
  for (int n = 0; n < steps; ++n) {
    s.step();
    ix += s.dt() * tool.force_x();
    iy += s.dt() * tool.force_y();
    iz += s.dt() * tool.force_z();
    scale += s.dt() * std::hypot(tool.force_x(), tool.force_y(), tool.force_z());
    r.fz.push_back(tool.force_z());
  }
  const Totals p1 = workpiece_momentum(s.particles());
  r.residual = std::max({std::abs(p1.px - p0.px + ix), std::abs(p1.py - p0.py + iy), std::abs(p1.pz - p0.pz + iz)}) / scale;
  r.energy_error = s.budgets().energy_error();
  r.impulse_z = iz;
  r.impulse_y = iy;
  std::printf("%d steps: momentum residual %.3e, impulse y %.4e z %.4e N s, energy error %.3e\n", steps, r.residual,
              iy, iz, r.energy_error);
  return r;
}

// The SPH.NO.F tool in 3D: a 3-layer slab of tool particles over half the block's width (z > 0 only, so the
// pushed material flows sideways and F_z is not zero by symmetry) pressing down at 50 m/s (about 1 dx in 300 steps).
std::unique_ptr<SphTool> press_sph_tool(Particles& p, double y_bottom) {
  std::vector<double> X, Y, Z;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 14; ++i) {
        X.push_back(-2.3e-4 + (i + 0.5) * kDx);
        Y.push_back(y_bottom + (j + 0.5) * kDx);
        Z.push_back((k + 0.5) * kDx);
      }
  const ElasticPlastic mat;
  return std::make_unique<SphTool>(X, Y, Z, RigidMotion::translation(0.0, -50.0, 2e-8), mat.rho0 * kDx * kDx * kDx,
                                   mat.rho0, kDx, 1.5 * kDx, p);
}
}  // namespace

// Newton's third law through the 3D solver: the workpiece's momentum change equals minus the impulse of the
// tool's reaction, in x, y and z, to 1e-12 of the impulse (SPH tool: the reaction is the gather of the same
// antisymmetric pair terms; round-off of the sums only). F_z is not zero (the tool covers half the width):
// its impulse is at least 1 % of the y impulse (measured: 24 %; residual 5e-16). F_z left out of
// SphTool::force_z would leave a z residual of |impulse_z| / scale = 0.24.
// Both 3D pair lists (full, and cluster with its tool-lane mask) give the same physics to round-off.
TEST(Tools3D, SphToolReactionBalancesWorkpieceMomentum) {
  double fz_end[2];
  for (const PairList list : {PairList::Full, PairList::Cluster}) {
    auto s = block3d(10, 6, 10, 0.0, 0.0, list);
    auto tool = press_sph_tool(s->particles(), 6 * kDx + 0.5 * kDx);
    const ToolRun r = run_tool(*s, *tool, 300);
    EXPECT_LT(r.residual, 1e-12);
    EXPECT_GT(std::abs(r.impulse_z), 0.01 * std::abs(r.impulse_y));
    EXPECT_LT(r.energy_error, 1e-3);  // the integrator's error at CFL 0.3 (bar test: 4e-3 over a longer run; measured 4.0e-5)
    fz_end[list == PairList::Full ? 0 : 1] = r.impulse_z;
  }
  std::printf("z impulse full %.17g cluster %.17g\n", fz_end[0], fz_end[1]);
  // the same sums in another order: 300 steps of round-off growth, 1e-9 relative
  EXPECT_NEAR(fz_end[1], fz_end[0], 1e-9 * std::abs(fz_end[0]));
}

// The FE tool in 3D: a block falling at 5 m/s with a sideways v_z = 2 m/s onto the flat top face, with
// friction (CF 0.3): the momentum balance as above to 1e-12 (the reaction is minus the sum of the applied
// contact forces, summed in index order), and the friction takes out z momentum (F_z impulse of the sign of
// v_z, at least 1 % of the normal impulse). Energy: the penalty springs and friction are in the budget
// (interface work); 2 % over the impact (the contact switching on inside a step; measured 7.0e-3). Checked:
// the friction's z part not applied to a_z fails the residual (0.26); v_z dropped from v_rel fails F_z.
TEST(Tools3D, FeToolReactionBalancesWorkpieceMomentum) {
  auto s = block3d(8, 5, 8, kSurfaceY + 0.02 * kDx, -5.0);
  for (double& v : s->particles().vz) v = 2.0;
  FeToolParams fp;
  fp.cf = 0.3;
  fp.r_c = 0.5 * kDx;
  fp.half_width_m = kHalfWidth;
  FeTool tool(flat_top_tool(), RigidMotion::translation(0, 0, 0), Pose2{}, fp);
  const ToolRun r = run_tool(*s, tool, 300);
  EXPECT_LT(r.residual, 1e-12);
  EXPECT_GT(r.impulse_z, 0.01 * std::abs(r.impulse_y));  // on the tool: dragged along +z
  EXPECT_LT(r.energy_error, 2e-2);
}

// The result does not depend on the thread count with a tool in 3D: the F_z history of the SPH-tool run on 1
// and 2 threads is bit-identical (each particle is gathered by one thread; the reaction is summed in index
// order).
TEST(Tools3D, SameBitsOnOneAndTwoThreads) {
  std::vector<double> fz[2];
  for (int t = 1; t <= 2; ++t) {
    omp_set_num_threads(t);
    auto s = block3d(10, 6, 10, 0.0, 0.0);
    auto tool = press_sph_tool(s->particles(), 6 * kDx + 0.5 * kDx);
    fz[t - 1] = run_tool(*s, *tool, 60).fz;
  }
  omp_set_num_threads(omp_get_num_procs());
  ASSERT_EQ(fz[0].size(), fz[1].size());
  EXPECT_EQ(std::memcmp(fz[0].data(), fz[1].data(), fz[0].size() * sizeof(double)), 0);
}
