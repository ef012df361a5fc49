// FeTool: penalty + Coulomb contact of SPH particles against the rigid FE tool, through the real
// sph::Solver (drop, pressed and sliding block) and directly (momentum, thread independence).
#include <gtest/gtest.h>

#include "tests/one_thread.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "contact/distance2d.hpp"
#include "contact/tool_profile.hpp"
#include "fem/fe_tool.hpp"
#include "tests/fem/flat_top_tool.hpp"
#include "sph/material.hpp"
#include "sph/particles.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"

using namespace cc::contact;
using namespace cc::fem;
using namespace cc::sph;

namespace {

constexpr double kDx = 1e-5;  // lattice spacing [m]

using cc::test::flat_top_tool;
using cc::test::kSurfaceY;

// A "tool" that only adds a constant body acceleration (bx, by) to every workpiece particle: the
// external push of the pressing tests. Its reaction is reported like a tool's.
// The push ramps up as (1 - cos(pi t/ramp))/2 over `ramp` seconds to limit the impact ringing.
class BodyForce : public cc::sph::Tool {
 public:
  BodyForce(double bx, double by, double ramp) : bx_(bx), by_(by), ramp_(ramp) {}
  std::string name() const override { return "body force"; }
  void move_to(double, Particles&) override {}
  void add_contribution(Particles& p, double t, double) override {
    const double s = t >= ramp_ ? 1.0 : 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp_));
    const double bx = s * bx_, by = s * by_;
    fx_ = fy_ = pw_ = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.body_of(i) != Body::Workpiece) continue;
      p.ax[i] += bx;
      p.ay[i] += by;
      fx_ -= p.m[i] * bx;
      fy_ -= p.m[i] * by;
      pw_ += p.m[i] * (bx * p.vx[i] + by * p.vy[i]);
    }
  }
  double force_x() const override { return fx_; }
  double force_y() const override { return fy_; }
  double torque() const override { return 0; }
  double power_on_workpiece() const override { return pw_; }
  void velocity_at(double, double, double& vx, double& vy) const override { vx = vy = 0; }
  cc::sph::ToolDiagnostics diagnostics() const override { return {}; }

 private:
  double bx_, by_, ramp_, fx_ = 0, fy_ = 0, pw_ = 0;
};

SolverConfig verification_config() {
  SolverConfig cfg;  // defaults, XSPH off for verification (docs/numerics.md §3.3)
  cfg.xsph_eps = 0.0;
  return cfg;
}

// The solver-driven cases are tiny (1-40 particles): run them on one OpenMP thread, since
// fork/join on an oversubscribed machine made a 40-particle run take 30 s instead of 0.7 s.
// Thread independence of FeTool is tested separately below.
using cc::test::OneThread;

double kinetic(const Particles& p) {
  double ke = 0;
  for (std::size_t i = 0; i < p.size(); ++i) ke += 0.5 * p.m[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
  return ke;
}

}  // namespace

namespace {

struct DropResult {
  double gmax = 0, ke0 = 0, ke1 = 0, dt = 0;
  bool rebounded = false;
};

// One particle at v0 = 1 m/s towards the flat surface, released `h0` above it; runs until it
// has left the contact moving away.
DropResult drop(double h0, double xi) {
  const cc::sph::ElasticPlastic mat;
  FeToolParams fp;
  fp.damping_xi = xi;
  FeTool tool(flat_top_tool(), RigidMotion::translation(0, 0, 0), Pose2{}, fp);
  Solver s(verification_config(), mat, kDx, -4e-4, 1e-4, 2e-4, 4e-4);
  const double m = mat.rho0 * kDx * kDx;
  const std::size_t i = s.particles().add(-1.5e-4, kSurfaceY + h0, m, mat.rho0, Body::Workpiece);
  s.particles().vy[i] = -1.0;
  s.add_tool(&tool);
  s.initialize();
  DropResult r;
  r.ke0 = kinetic(s.particles());
  r.dt = s.dt();
  bool touched = false;
  for (int n = 0; n < 2000; ++n) {
    s.step();
    r.gmax = std::max(r.gmax, tool.diagnostics().max_penetration_m);
    if (tool.diagnostics().contacts > 0) touched = true;
    if (touched && tool.diagnostics().contacts == 0 && s.particles().vy[i] > 0) {
      r.rebounded = true;
      break;
    }
  }
  r.ke1 = kinetic(s.particles());
  return r;
}

}  // namespace

// (a) A free particle against the penalty spring k = alpha m/dt^2 is a harmonic oscillator with
// omega = sqrt(alpha)/dt, so the deepest penetration is g_max = v0/omega = v0 dt/sqrt(alpha)
// (docs/numerics.md §6.2: alpha = fraction of the penetration removed per step). Tolerance 20 %
// (docs/numerics.md §7.3 T11): the discrete oscillator at omega dt = 0.32 and the random phase of the first
// contact step change g_max by a few %. Five release heights vary that phase.
// Energy, undamped (xi = 0): the solver moves particles with drift-kick-drift leapfrog, which is
// symplectic for this spring, so the rebound keeps its energy up to the error of the contact
// switching on and off inside a step (measured: KE1/KE0 = 0.993-1.005 over the five phases); bounded
// by 1 %. (The earlier lagged predictor-corrector gained 5-7 % per bounce here.) The strict "no energy
// gain" check uses the approach damping xi = 0.1 (docs/numerics.md §6.2 recommends 0.1-0.2).
TEST(FeTool, DroppedParticleRebounds) {
  OneThread one;
  for (int trial = 0; trial < 5; ++trial) {
    const double h0 = (3.0 + 0.37 * trial) * 1e-9;
    const DropResult r = drop(h0, 0.0);
    ASSERT_TRUE(r.rebounded);
    const double gpred = 1.0 * r.dt / std::sqrt(0.1);
    std::printf("xi 0: gmax/pred %.4f, KE1/KE0 %.6f\n", r.gmax / gpred, r.ke1 / r.ke0);
    EXPECT_NEAR(r.gmax / gpred, 1.0, 0.2);
    EXPECT_GT(r.ke1, 0.8 * r.ke0);  // an elastic rebound, not a stop
    EXPECT_LT(r.ke1, 1.01 * r.ke0);

    const DropResult d = drop(h0, 0.1);
    ASSERT_TRUE(d.rebounded);
    // damped oscillator (zeta = 0.1): g_max = v0/omega exp(-zeta/sqrt(1-zeta^2) atan(sqrt(1-zeta^2)/zeta))
    const double z = 0.1, q = std::sqrt(1 - z * z);
    const double gdamp = gpred * std::exp(-z / q * std::atan(q / z));
    std::printf("xi 0.1: gmax/pred %.4f, KE1/KE0 %.6f\n", d.gmax / gdamp, d.ke1 / d.ke0);
    EXPECT_NEAR(d.gmax / gdamp, 1.0, 0.2);
    EXPECT_LE(d.ke1, d.ke0) << "energy gain in the damped rebound";
    EXPECT_GT(d.ke1, 0.3 * d.ke0);
  }
}

namespace {

struct BlockRun {
  std::vector<double> ft, fn, friction;  // per step: tool force x, -tool force y, friction x
  std::vector<double> pen;               // per step: max penetration
  std::vector<long> contacts, stick;     // per step
  double mean_vx_end = 0, mean_dx_end = 0;
  long fallbacks = 0;
};

// A 10 x 4 elastic aluminium block resting on the flat surface, pushed by the body force (bx, by)
// ramped over 1000 steps and started at tangential speed vx0.
BlockRun run_block(double cf, double vx0, double bx, double by, int nsteps) {
  const cc::sph::ElasticPlastic mat;
  FeToolParams fp;
  fp.cf = cf;
  FeTool tool(flat_top_tool(), RigidMotion::translation(0, 0, 0), Pose2{}, fp);
  Solver s(verification_config(), mat, kDx, -4e-4, 1e-4, 2e-4, 4e-4);
  BodyForce push(bx, by, 1000 * s.cfl_dt());
  const double m = mat.rho0 * kDx * kDx;
  std::vector<double> x0;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 10; ++i) {
      const std::size_t k =
          s.particles().add(-2e-4 + (i + 0.5) * kDx, kSurfaceY + 1e-10 + j * kDx, m, mat.rho0, Body::Workpiece);
      s.particles().vx[k] = vx0;
      x0.push_back(s.particles().x[k]);
    }
  s.add_tool(&push);
  s.add_tool(&tool);
  s.initialize();
  BlockRun r;
  for (int n = 0; n < nsteps; ++n) {
    s.step();
    r.ft.push_back(tool.force_x());
    r.fn.push_back(-tool.force_y());
    r.friction.push_back(tool.friction_force_x());
    r.pen.push_back(tool.diagnostics().max_penetration_m);
    r.contacts.push_back(tool.diagnostics().contacts);
    r.stick.push_back(tool.stick_contacts());
  }
  const Particles& p = s.particles();
  for (std::size_t k = 0; k < p.size(); ++k) {
    r.mean_vx_end += p.vx[k] / static_cast<double>(p.size());
    r.mean_dx_end += (p.x[k] - x0[k]) / static_cast<double>(p.size());
  }
  r.fallbacks = tool.diagnostics().fallbacks;
  return r;
}

// body acceleration for a mean contact stress sigma under the 4 dx high block: b = sigma/(rho H)
double push_for_stress(double sigma) { return sigma / (2700.0 * 4 * kDx); }

constexpr int kSteps = 3000, kWindow = 1500;  // ramp 1000 steps, measure the last 1500
constexpr double kVc = 800.0 / 60.0;         // cutting speed 800 m/min [m/s]

}  // namespace

// (b) Sliding block, CF = 0.17 and 0.5, pushed down (50 MPa) and along +x by CF x the normal push
// so that it keeps sliding, started at the cutting speed V_c = 13.3 m/s. (At 2 m/s the shear waves
// of the contact onset, particle speeds ~ sigma/(rho c_S) ~ 6 m/s, reversed the local slip velocity
// and about 30 % of the steps had a transiently sticking contact.) At every step where all contacts slip, |F_t|/|F_n| = CF to
// 1e-12 relative (each contact has |f_T| = CF |f_N| and all normals are exactly (0, 1), so only the
// round-off of the sums remains). The window mean, which would include steps with a transiently
// sticking contact, is CF within 1 % (the brief's tolerance), and full slip must be the rule.
// Steady penetration < 0.1 dx (docs/numerics.md §6.2: ~0.003 dx expected at 50 MPa).
TEST(FeTool, SlidingBlockFrictionRatio) {
  OneThread one;
  const double bn = push_for_stress(5e7);
  for (double cf : {0.17, 0.5}) {
    const BlockRun r = run_block(cf, kVc, cf * bn, -bn, kSteps);
    double sum_ft = 0, sum_fn = 0, worst_slip = 0, pen = 0;
    int full_slip = 0;
    for (std::size_t n = kSteps - kWindow; n < r.ft.size(); ++n) {
      ASSERT_GT(r.contacts[n], 0);
      sum_ft += r.ft[n];
      sum_fn += r.fn[n];
      pen = std::max(pen, r.pen[n]);
      if (r.stick[n] == 0) {
        ++full_slip;
        worst_slip = std::max(worst_slip, std::abs(std::abs(r.ft[n]) / r.fn[n] - cf) / cf);
      }
    }
    std::printf("cf %.2f: mean ratio %.9f, full-slip steps %d/%d (worst rel dev %.2e), max pen %.4f dx, "
                "vx end %.4f m/s\n", cf, std::abs(sum_ft) / sum_fn, full_slip, kWindow, worst_slip, pen / kDx,
                r.mean_vx_end);
    EXPECT_NEAR(std::abs(sum_ft) / sum_fn, cf, 0.01 * cf);
    EXPECT_GT(full_slip, kWindow / 2);  // slipping is the rule, sticking the exception
    EXPECT_LT(worst_slip, 1e-12);
    EXPECT_LT(pen, 0.1 * kDx);
    EXPECT_GT(sum_ft, 0.0);  // the block drags the tool along +x
    EXPECT_GT(r.mean_vx_end, 0.0);  // still sliding
    EXPECT_EQ(r.fallbacks, 0);
  }
}

// CF = 0: tangential force exactly 0 at every step (f_T is exactly zero and n = (0, 1) exactly
// gives f_N,x = 0), so the block slides on at its initial speed (x-momentum changes only by
// round-off of the antisymmetric SPH pair forces: 1e-12 relative).
TEST(FeTool, FrictionlessBlockHasExactlyZeroTangentialForce) {
  OneThread one;
  const double bn = push_for_stress(5e7);
  const BlockRun r = run_block(0.0, 2.0, 0.0, -bn, 2000);
  long with_contact = 0;
  for (std::size_t n = 0; n < r.ft.size(); ++n) {
    EXPECT_EQ(r.ft[n], 0.0) << "step " << n;
    EXPECT_EQ(r.friction[n], 0.0) << "step " << n;
    EXPECT_EQ(r.stick[n], 0);
    if (r.contacts[n] > 0) ++with_contact;
  }
  EXPECT_GT(with_contact, 1000);
  EXPECT_NEAR(r.mean_vx_end, 2.0, 2e-12);
}

// Stick: tangential push at half the Coulomb limit (0.5 CF x normal push), block at rest. After
// the ramp every contact sticks, |F_t| < CF |F_n| at every step, the tangential reaction balances
// the push on average (5 %: the block rings in its contact springs), and the block creeps by less
// than 0.01 dx (tangential spring deflection ~2e-4 dx plus the elastic shear of the block; measured
// 1.6e-3 dx).
TEST(FeTool, BlockSticksBelowThreshold) {
  OneThread one;
  const double bn = push_for_stress(5e7), cf = 0.5;
  const BlockRun r = run_block(cf, 0.0, 0.5 * cf * bn, -bn, kSteps);
  double sum_ft = 0, sum_fn = 0;
  for (std::size_t n = kSteps - kWindow; n < r.ft.size(); ++n) {
    ASSERT_GT(r.contacts[n], 0);
    EXPECT_EQ(r.stick[n], r.contacts[n]) << "step " << n;
    EXPECT_LT(std::abs(r.ft[n]), cf * r.fn[n]) << "step " << n;
    sum_ft += r.ft[n];
    sum_fn += r.fn[n];
  }
  std::printf("stick: mean F_t/F_n %.6f (push ratio %.3f), mean dx %.3e dx\n", sum_ft / sum_fn, 0.5 * cf,
              r.mean_dx_end / kDx);
  EXPECT_NEAR(sum_ft / sum_fn, 0.5 * cf, 0.05 * 0.5 * cf);
  EXPECT_LT(std::abs(r.mean_dx_end), 0.01 * kDx);
}

namespace {

struct Scatter {
  Particles p;
  double t = 0, dt = 7.1e-10;
};

// n particles scattered within +-2 um of the boundary of a rounded tool that rotates about the
// world origin, with random velocities up to 20 m/s; every 10th particle is Fixed or Tool and must
// be ignored. Accelerations start at zero.
Scatter scatter(const FeTool& tool, std::size_t n, unsigned seed) {
  Scatter s;
  s.t = tool.time();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& poly = tool.profile().polygon();
  const double m = 2700.0 * kDx * kDx;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(u(rng) * poly.size()) % poly.size();
    const Vec2 b = poly.edge_start(k) + u(rng) * poly.edge_vector(k);
    const Vec2 q = b + (4e-6 * (u(rng) - 0.5)) * poly.edge_normal(k);
    const Vec2 w = tool.pose().to_world(q);
    const Body body = (i % 10 == 3) ? Body::Fixed : (i % 10 == 7 ? Body::Tool : Body::Workpiece);
    const std::size_t j = s.p.add(w.x, w.y, m * (0.5 + u(rng)), 2700.0, body);
    s.p.vx[j] = 40.0 * (u(rng) - 0.5);
    s.p.vy[j] = 40.0 * (u(rng) - 0.5);
  }
  return s;
}

FeTool rotating_tool(double cf, bool use_fcl) {
  ToolProfileParams pp;
  pp.edge_radius = 2e-5;
  pp.rake_length = 4e-4;
  pp.flank_length = 3e-4;
  FeToolParams fp;
  fp.cf = cf;
  fp.use_fcl = use_fcl;
  fp.damping_xi = 0.1;
  FeTool tool(ToolProfile(pp), RigidMotion::rotation(0.0, 0.0, 1.0e4, 0.0),
              Pose2::make(0.3, Vec2{1e-3, 5e-4}), fp);
  Particles none;
  tool.move_to(1e-6, none);
  return tool;
}

}  // namespace

// (c) Momentum: the reaction equals minus the sum of the contact forces applied, sum m_i da_i,
// to 1e-12 relative (each m (f/m) differs from f by one rounding; the sums by n eps). Particles of
// other bodies are untouched (bitwise). Torque, power and interface power match their definitions
// recomputed from the exact nearest points (1e-9 relative: the nearest points of the FCL path
// differ from the oracle's by ~1e-19 m). The friction history is cleared when contact is lost.
TEST(FeTool, ReactionEqualsMinusAppliedForces) {
  FeTool tool = rotating_tool(0.17, true);
  Scatter s = scatter(tool, 3000, 99u);
  tool.add_contribution(s.p, s.t, s.dt);
  const auto d = tool.diagnostics();
  ASSERT_GT(d.contacts, 500);
  EXPECT_LT(d.min_distance_m, 0.0);
  EXPECT_GT(d.max_penetration_m, 0.0);
  EXPECT_EQ(d.fallbacks, 0);
  double sx = 0, sy = 0, scale = 0, tq = 0, pw = 0, ip = 0;
  const Vec2 c = tool.torque_centre();
  EXPECT_EQ(c.x, 0.0);
  EXPECT_EQ(c.y, 0.0);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    if (s.p.body_of(i) != Body::Workpiece) {
      EXPECT_EQ(s.p.ax[i], 0.0);
      EXPECT_EQ(s.p.ay[i], 0.0);
      continue;
    }
    const double fx = s.p.m[i] * s.p.ax[i], fy = s.p.m[i] * s.p.ay[i];
    sx += fx;
    sy += fy;
    scale += std::hypot(fx, fy);
    if (fx == 0.0 && fy == 0.0) continue;
    const auto sd = cc::contact::signed_distance(tool.profile().polygon(), tool.pose().to_local({s.p.x[i], s.p.y[i]}));
    const Vec2 pw_i = tool.pose().to_world(sd.nearest);
    double vtx, vty;
    tool.velocity_at(pw_i.x, pw_i.y, vtx, vty);
    tq += cross(pw_i - c, Vec2{-fx, -fy});
    pw += fx * vtx + fy * vty;
    ip -= fx * (s.p.vx[i] - vtx) + fy * (s.p.vy[i] - vty);
  }
  EXPECT_NEAR(tool.force_x(), -sx, 1e-12 * scale);
  EXPECT_NEAR(tool.force_y(), -sy, 1e-12 * scale);
  EXPECT_NEAR(tool.torque(), tq, 1e-9 * std::abs(tq));
  EXPECT_NEAR(tool.power_on_workpiece(), pw, 1e-9 * std::abs(pw));
  EXPECT_NEAR(tool.interface_power(), ip, 1e-9 * std::abs(ip));
  EXPECT_NE(tool.friction_force_x(), 0.0);

  // contact lost (particles moved far away): forces vanish and the friction history is reset
  std::size_t with_history = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    if (tool.friction_history_x()[i] != 0.0 || tool.friction_history_y()[i] != 0.0) ++with_history;
  EXPECT_GT(with_history, 100u);
  for (std::size_t i = 0; i < s.p.size(); ++i) s.p.y[i] += 1.0;
  tool.add_contribution(s.p, s.t, s.dt);
  EXPECT_EQ(tool.diagnostics().contacts, 0);
  EXPECT_EQ(tool.force_x(), 0.0);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    EXPECT_EQ(tool.friction_history_x()[i], 0.0);
    EXPECT_EQ(tool.friction_history_y()[i], 0.0);
  }
}

// Bit-identical results for 1 and 4 threads (each query writes only its particle, the sums are
// serial), on 5000 particles with more queries than the parallel threshold (16).
TEST(FeTool, ThreadCountIndependent) {
  const int prev = omp_get_max_threads();
  std::vector<double> ax[2], ay[2];
  double f[2][5];
  for (int r = 0; r < 2; ++r) {
    omp_set_num_threads(r == 0 ? 1 : 4);
    FeTool tool = rotating_tool(0.5, true);
    Scatter s = scatter(tool, 5000, 5u);
    for (int rep = 0; rep < 3; ++rep) tool.add_contribution(s.p, s.t, s.dt);  // with history
    EXPECT_GE(tool.queries_last_step(), 16);  // the parallel path ran
    ax[r].assign(s.p.ax.begin(), s.p.ax.end());
    ay[r].assign(s.p.ay.begin(), s.p.ay.end());
    f[r][0] = tool.force_x();
    f[r][1] = tool.force_y();
    f[r][2] = tool.torque();
    f[r][3] = tool.power_on_workpiece();
    f[r][4] = tool.interface_power();
  }
  omp_set_num_threads(prev);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(f[0][k], f[1][k]) << "output " << k;
  EXPECT_TRUE(ax[0] == ax[1]);
  EXPECT_TRUE(ay[0] == ay[1]);
}

// The FCL path and the exact 2D path give the same contact forces (1e-9 relative: the penetration
// depths agree to ~1e-19 m on depths of ~1e-6 m, a relative 1e-13, amplified by nothing worse
// than the friction return map's normalisation).
TEST(FeTool, FclAndExactPathsAgree) {
  FeTool a = rotating_tool(0.17, true), b = rotating_tool(0.17, false);
  Scatter sa = scatter(a, 3000, 11u), sb = scatter(b, 3000, 11u);
  a.add_contribution(sa.p, sa.t, sa.dt);
  b.add_contribution(sb.p, sb.t, sb.dt);
  EXPECT_EQ(a.diagnostics().contacts, b.diagnostics().contacts);
  const double scale = std::hypot(a.force_x(), a.force_y());
  EXPECT_NEAR(a.force_x(), b.force_x(), 1e-9 * scale);
  EXPECT_NEAR(a.force_y(), b.force_y(), 1e-9 * scale);
  EXPECT_NEAR(a.torque(), b.torque(), 1e-9 * std::abs(b.torque()));
}

TEST(FeTool, InvalidParametersNameTheField) {
  const auto expect_field = [](FeToolParams fp, const std::string& field) {
    try {
      FeTool t(flat_top_tool(), RigidMotion::translation(0, 0, 0), Pose2{}, fp);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  FeToolParams p;
  p.cf = -0.1;
  expect_field(p, "cf");
  p = {};
  p.alpha_c = 0.0;
  expect_field(p, "alpha_c");
  p = {};
  p.r_c = -1e-6;
  expect_field(p, "r_c");
  p = {};
  p.damping_xi = -1.0;
  expect_field(p, "damping_xi");
}

// Gap convention g = s - r_c (docs/numerics.md §6.1): with r_c = dx/2 a particle 0.3 dx above the surface
// is 0.2 dx in contact and gets a = alpha (0.2 dx) / dt^2 along +y (1e-12 relative: a few roundings);
// one 0.6 dx above is out of contact (exactly zero).
TEST(FeTool, ContactOffsetShiftsTheGap) {
  FeToolParams fp;
  fp.r_c = 0.5 * kDx;
  FeTool tool(flat_top_tool(), RigidMotion::translation(0, 0, 0), Pose2{}, fp);
  Particles p;
  const double m = 2700.0 * kDx * kDx, dt = 7e-10;
  p.add(-1e-4, kSurfaceY + 0.3 * kDx, m, 2700.0, Body::Workpiece);
  p.add(-1.5e-4, kSurfaceY + 0.6 * kDx, m, 2700.0, Body::Workpiece);
  tool.move_to(0.0, p);
  tool.add_contribution(p, 0.0, dt);
  const double expect = 0.1 * (0.5 * kDx - (p.y[0] - kSurfaceY)) / (dt * dt);
  EXPECT_NEAR(p.ay[0], expect, 1e-12 * expect);
  EXPECT_EQ(p.ax[0], 0.0);
  EXPECT_EQ(p.ay[1], 0.0);
  EXPECT_EQ(tool.diagnostics().contacts, 1);
  EXPECT_NEAR(tool.diagnostics().max_penetration_m, 0.2 * kDx, 1e-12 * kDx);
  EXPECT_NEAR(tool.diagnostics().min_distance_m, 0.3 * kDx, 1e-12 * kDx);
}

// The distance cache skips only particles that provably cannot touch the tool, so over a run in
// which particles and the rotating tool move (particles drift at up to 20 m/s from -2 to +30 um of
// the surface; the tool turns at 1e4 rad/s about a point 1.1 mm away) the forces of every step are
// bit-identical with and without it (the cache changes which particles are queried, never a
// queried result), while it saves most of the queries after the first step.
TEST(FeTool, DistanceCacheChangesNoForceAndSavesQueries) {
  const auto make = [](bool cache) {
    ToolProfileParams pp;
    pp.edge_radius = 2e-5;
    pp.rake_length = 4e-4;
    pp.flank_length = 3e-4;
    FeToolParams fp;
    fp.cf = 0.17;
    fp.use_fcl = false;
    fp.distance_cache = cache;
    fp.cache_horizon = 1e-6;
    return FeTool(ToolProfile(pp), RigidMotion::rotation(0.0, 0.0, 1.0e4, 0.0),
                  Pose2::make(0.3, Vec2{1e-3, 5e-4}), fp);
  };
  FeTool on = make(true), off = make(false);
  Particles p;
  std::mt19937_64 rng(7u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& poly = on.profile().polygon();
  const double m = 2700.0 * kDx * kDx;
  for (int i = 0; i < 3000; ++i) {
    const std::size_t k = static_cast<std::size_t>(u(rng) * poly.size()) % poly.size();
    const Vec2 b = poly.edge_start(k) + u(rng) * poly.edge_vector(k);
    const Vec2 q = b + (-2e-6 + 32e-6 * u(rng)) * poly.edge_normal(k);
    const Vec2 w = on.pose().to_world(q);
    const std::size_t j = p.add(w.x, w.y, m, 2700.0, Body::Workpiece);
    p.vx[j] = 40.0 * (u(rng) - 0.5);
    p.vy[j] = 40.0 * (u(rng) - 0.5);
  }
  Particles q = p;
  const double dt = 7.1e-10;
  long queries_on = 0, queries_off = 0, contacts = 0;
  for (int step = 0; step < 400; ++step) {
    const double t = step * dt;
    on.move_to(t, p);
    off.move_to(t, q);
    std::fill(p.ax.begin(), p.ax.end(), 0.0);
    std::fill(p.ay.begin(), p.ay.end(), 0.0);
    std::fill(q.ax.begin(), q.ax.end(), 0.0);
    std::fill(q.ay.begin(), q.ay.end(), 0.0);
    on.add_contribution(p, t, dt);
    off.add_contribution(q, t, dt);
    ASSERT_EQ(on.force_x(), off.force_x()) << "step " << step;
    ASSERT_EQ(on.force_y(), off.force_y()) << "step " << step;
    ASSERT_EQ(on.torque(), off.torque()) << "step " << step;
    ASSERT_TRUE(p.ax == q.ax && p.ay == q.ay) << "step " << step;
    queries_on += on.queries_last_step();
    queries_off += off.queries_last_step();
    contacts += on.diagnostics().contacts;
    for (std::size_t i = 0; i < p.size(); ++i) {  // the same drift for both copies
      p.x[i] += dt * p.vx[i];
      p.y[i] += dt * p.vy[i];
      q.x[i] = p.x[i];
      q.y[i] = p.y[i];
    }
  }
  EXPECT_GT(contacts, 0);
  // about 1/16 of the particles lie within 2 um (+ horizon 1 um) of the surface: the cached run
  // must query well under half as often (measured ratio printed on failure)
  EXPECT_LT(static_cast<double>(queries_on), 0.5 * static_cast<double>(queries_off))
      << queries_on << " vs " << queries_off;
}

// Heat at the FE tool (issue 17; fem/fe_tool.hpp, docs/numerics.md §6.4), on the pressed block of run_block:
// a 10 x 4 block at 400 K pressed (50 MPa) on the flat tool at 300 K, --thermal conduction.
namespace {

struct HeatRun {
  double q_tool = 0, q_expected = 0;   // heat flow into the tool at the last step, h W (T_bottom - T_tool) [W/m]
  double heat_block = 0;               // sum m c (T - T0) of the block at the end [J/m]
  double friction_work = 0;            // int F_friction . v_block dt from the tool's friction force [J/m]
  double into_tool = 0, tool_gain = 0; // int heat_into_tool dt; C (T_tool - T_tool0) [J/m]
  double heat_error = 0;
  long slip_steps = 0, steps = 0;
};

HeatRun heat_block(double cf, double vx0, double bx, double h, double beta, double T_block, int nsteps) {
  const cc::sph::ElasticPlastic mat;
  FeToolParams fp;
  fp.cf = cf;
  fp.heat = true;
  fp.conductance = h;
  fp.friction_to_tool = beta;
  fp.tool_heat_capacity = 1e3;  // J/(m K): a tool body that stays near 300 K
  fp.tool_T0 = 300.0;
  FeTool tool(flat_top_tool(), RigidMotion::translation(0, 0, 0), Pose2{}, fp);
  SolverConfig cfg = verification_config();
  cfg.thermal = ThermalMode::Conduction;
  Solver s(cfg, mat, kDx, -4e-4, 1e-4, 2e-4, 4e-4);
  const double bn = push_for_stress(5e7);
  BodyForce push(bx * bn, -bn, 1000 * s.cfl_dt());
  const double m = mat.rho0 * kDx * kDx;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 10; ++i) {
      const std::size_t k =
          s.particles().add(-2e-4 + (i + 0.5) * kDx, kSurfaceY + 1e-10 + j * kDx, m, mat.rho0, Body::Workpiece);
      s.particles().vx[k] = vx0;
    }
  s.particles().T.assign(40, T_block);
  s.add_tool(&push);
  s.add_tool(&tool);
  s.initialize();
  const Particles& p = s.particles();
  HeatRun r;
  for (int n = 0; n < nsteps; ++n) {
    s.step();
    double vx = 0;
    for (std::size_t k = 0; k < p.size(); ++k) vx += p.vx[k] / 40.0;
    r.friction_work += s.dt() * tool.friction_force_x() * vx;  // friction on the tool x block speed: its dissipation
    r.into_tool += s.dt() * tool.heat_into_tool();
    if (tool.stick_contacts() == 0 && tool.diagnostics().contacts > 0) ++r.slip_steps;
  }
  r.steps = nsteps;
  double tb = 0;
  int nb = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.y[k] < kSurfaceY + 0.5 * kDx) tb += p.T[k], ++nb;  // the bottom row, in contact
  r.q_tool = tool.heat_into_tool();
  r.q_expected = h * 10 * kDx * (tb / nb - tool.tool_temperature());
  for (std::size_t k = 0; k < p.size(); ++k) r.heat_block += p.m[k] * cfg.heat.c_wp * (p.T[k] - T_block);
  r.tool_gain = fp.tool_heat_capacity * (tool.tool_temperature() - fp.tool_T0);
  r.heat_error = s.budgets().heat_error();
  return r;
}

}  // namespace

// Interface conductance: after the push's ramp the whole bottom row (10 particles, W = 10 dx) is in contact and
// the heat flow into the tool is h W (T_bottom - T_tool) to 2 %: each contact carries h sqrt(m/rho) (T_i - T_tool),
// and sqrt(m/rho) = dx to the block's elastic compression (5e-4 at 50 MPa). A frictionless contact (cf = 0), so
// conduction is the only exchange. The block's heat loss is what the tool gains (the lumped body's C dT).
TEST(FeToolHeat, InterfaceConductanceGivesHADeltaT) {
  OneThread one;
  const double h = 1e5;  // W/(m^2 K): the block cools by ~0.1 K per microsecond, so T stays near 400 K
  const HeatRun r = heat_block(0.0, 0.0, 0.0, h, 0.1, 400.0, kSteps);
  std::printf("q_tool %.4f W/m, h W dT %.4f W/m (%.3f %%); block heat %.4e J/m, tool gain %.4e J/m, into tool %.4e J/m\n",
              r.q_tool, r.q_expected, 100 * (r.q_tool / r.q_expected - 1), r.heat_block, r.tool_gain, r.into_tool);
  EXPECT_GT(r.q_tool, 0.0);  // hot block, cold tool
  EXPECT_NEAR(r.q_tool, r.q_expected, 0.02 * r.q_expected);
  // C (T_tool - T0) of a 2e-6 K rise on 300 K: round-off 300 eps / 2e-6 ~ 1e-8 relative
  EXPECT_NEAR(r.into_tool, r.tool_gain, 1e-6 * std::abs(r.tool_gain));
  // block heat sum m c (T - 400 K) of a ~0.5 K loss per particle: round-off ~400 eps / 0.5 per particle, far
  // below 1e-6; the solver's heat budget is a sum of exact transfers, round-off only (1e-9 leaves 10^6 ulp)
  EXPECT_NEAR(-r.heat_block, r.into_tool, 1e-6 * r.into_tool);
  EXPECT_LT(r.heat_error, 1e-9);
}

// Friction heat: the block slides at V_c under CF 0.3 (pushed along x by CF x the normal push, as the sliding
// test); no conductance (h = 0) and no plastic flow (50 MPa), so the block heats only by the share 1 - beta of the
// friction work, and the tool gets beta of it. The friction work is measured independently of the heat code,
// from the tool's friction force times the block's speed each step; to 1 % (the brief's tolerance; a contact that
// transiently sticks stores spring energy instead of heat).
TEST(FeToolHeat, FrictionHeatsBlockAndToolByThePartition) {
  OneThread one;
  const double cf = 0.3, beta = 0.1;
  const HeatRun r = heat_block(cf, kVc, cf, 0.0, beta, 300.0, kSteps);
  std::printf("friction work %.5e J/m: block heat %.5e J/m (%.3f of it), tool %.5e J/m (%.3f); slip steps %ld/%ld\n",
              r.friction_work, r.heat_block, r.heat_block / r.friction_work, r.into_tool,
              r.into_tool / r.friction_work, r.slip_steps, r.steps);
  EXPECT_GT(r.friction_work, 0.0);
  EXPECT_NEAR(r.heat_block, (1 - beta) * r.friction_work, 0.01 * (1 - beta) * r.friction_work);
  EXPECT_NEAR(r.into_tool, beta * r.friction_work, 0.01 * beta * r.friction_work);
  EXPECT_LT(r.heat_error, 1e-9);  // the particles gain exactly what the tool hands them: round-off only
}
