// Effective friction of the SPH tool, SPH.NO.F (issue 3; paper §3, docs/numerics.md §5.2). The SPH tool has no
// friction model and no coefficient: whatever tangential force it transmits comes implicitly from the
// SPH sums between workpiece and tool particles (the workpiece particle's own stress, including its
// shear stress, enters every tool-workpiece pair term, and its velocity gradient sees the tool
// particles; plus the artificial stress and the artificial viscosity). This test MEASURES
// mu_eff = |F_t|/|F_n| on the tool in the set-up of the FE tool's sliding test
// (tests/fem/test_fe_tool.cpp): an elastic-plastic aluminium block pressed onto a flat tool surface by
// a constant (ramped) body acceleration, with the surface sliding tangentially at the cutting speed.
//
// Set-up (why it is not a free sliding block): a first version let the block slide freely (moving
// surface under a block at rest, 5 MPa push): with AV on the block was simply carried along (slip
// 0 at the end, mu_eff ~1e-5 in the window, i.e. the interface stuck and needed no force once the
// block moved with the surface), so a free block does not measure a sliding friction. Here the slip
// is enforced: the surface (4 rows of tool particles) moves at -V_c along x under the block, and the
// block is held in x by a FRICTIONLESS FeTool wall on its left side (cf = 0, vertical face with normal
// exactly (1, 0): it can only push along x, so it takes none of the normal load). In steady state the
// block stays put and slides over the surface at V_c; F_n on the SPH tool must balance the push.
// Asserted are only facts: the normal reaction balances the applied push in steady state, mu_eff is
// finite and >= 0, the slip is enforced, and switching the artificial viscosity off changes mu_eff
// (all values are printed, for two resolutions).
#include <gtest/gtest.h>

#include "tests/one_thread.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "contact/tool_profile.hpp"
#include "contact/vec2.hpp"
#include "fem/fe_tool.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"
#include "sph/tool.hpp"

using namespace cc::sph;

namespace {

// Constant body acceleration (bx, by) on every workpiece particle, ramped as (1 - cos(pi t/ramp))/2:
// the external push (its reaction is reported like a tool's, so the solver's budgets stay closed).
class BodyForce : public Tool {
 public:
  BodyForce(double bx, double by, double ramp) : bx_(bx), by_(by), ramp_(ramp) {}
  std::string name() const override { return "body force"; }
  void move_to(double, Particles&) override {}
  void add_contribution(Particles& p, double t, double) override {
    const double s = t >= ramp_ ? 1.0 : 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp_));
    fx_ = fy_ = pw_ = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.body_of(i) != Body::Workpiece) continue;
      p.ax[i] += s * bx_;
      p.ay[i] += s * by_;
      fx_ -= p.m[i] * s * bx_;
      fy_ -= p.m[i] * s * by_;
      pw_ += p.m[i] * s * (bx_ * p.vx[i] + by_ * p.vy[i]);
    }
  }
  double force_x() const override { return fx_; }
  double force_y() const override { return fy_; }
  double torque() const override { return 0; }
  double power_on_workpiece() const override { return pw_; }
  void velocity_at(double, double, double& vx, double& vy) const override { vx = vy = 0; }
  ToolDiagnostics diagnostics() const override { return {}; }

 private:
  double bx_, by_, ramp_, fx_ = 0, fy_ = 0, pw_ = 0;
};

using cc::test::OneThread;

constexpr double kW = 1e-4, kH = 4e-5;  // block width and height [m] (10 x 4 particles at dx = 1e-5)
constexpr double kVc = 800.0 / 60.0;    // cutting speed 800 m/min [m/s]
constexpr double kSigmaN = 5e7;         // mean normal contact stress of the push [Pa] (as the FE test)
constexpr double kRampT = 7e-7;         // ramp of the push and of the tool speed [s] (~1000 steps at 1e-5)
constexpr double kRunT = 2.1e-6;        // run length [s]; the window is the last 1e-6 s
constexpr double kWindowT = 1.0e-6;

struct SlideResult {
  double mu_eff = 0;         // sum |F_t| / sum |F_n| over the window
  double fn_over_push = 0;   // window mean of F_n / applied normal push
  double slip_end = 0;       // relative tangential speed block - tool at the end [m/s]
  double min_distance = 1e9; // [dx]
  double momentum_residual = 0;
  double wall_fy_max = 0;    // |F_y| of the frictionless side wall, max over the run [N/m]
  double wall_pen = 0;       // max penetration into the side wall [dx]
  double eps_p_max = 0;      // max plastic strain in the block at the end
  long steps = 0, window_steps = 0;
};

// dx: lattice spacing; av: artificial viscosity on/off.
// state, tool_av: the SPH.NO.F wall-state rule and the AV on tool-workpiece pairs (issue 14).
SlideResult slide(double dx, bool av, double sigma_n = kSigmaN, ToolWallState state = ToolWallState::Evolved,
                  bool tool_av = true) {
  OneThread one;
  const ElasticPlastic mat;  // aluminium, sigma_y 440 MPa (the 5 MPa push stays elastic)
  SolverConfig cfg;
  cfg.xsph_eps = 0.0;
  cfg.artificial_viscosity = av;
  cfg.tool_viscosity = tool_av;
  cfg.v_ref = kVc;
  const double h = cfg.h_over_dx * dx;
  const int nx = static_cast<int>(std::lround(kW / dx)), ny = static_cast<int>(std::lround(kH / dx));
  // tool floor: 4 rows (> support 2h = 3 dx) below y = 0, from -0.2 W to 1.6 W; it moves by
  // -V_c (t - ramp/2) ~ -0.25 W, so it always covers the block [0, W] with > 3 dx to spare
  const int fx0 = -static_cast<int>(std::lround(0.2 * kW / dx)), fx1 = static_cast<int>(std::lround(1.6 * kW / dx));
  Solver s(cfg, mat, dx, -0.8 * kW, 2.2 * kW, -10 * dx, kH + 10 * dx);
  Particles& p = s.particles();
  const double m = mat.rho0 * dx * dx;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) p.add((i + 0.5) * dx, (j + 0.5) * dx, m, mat.rho0, Body::Workpiece);
  std::vector<double> X, Y;
  for (int j = 0; j < 4; ++j)
    for (int i = fx0; i < fx1; ++i) {
      X.push_back((i + 0.5) * dx);
      Y.push_back(-(j + 0.5) * dx);
    }
  SphTool tool(X, Y, RigidMotion::translation(-kVc, 0.0, kRampT), m, mat.rho0, dx, h, p);
  tool.set_wall_state(state);
  const double bn = sigma_n / (mat.rho0 * kH);
  BodyForce push(0.0, -bn, kRampT);
  // frictionless side wall: zero-rake profile, its face x = 0 from the floor surface (tip at y = 0) up
  // to H + 10 dx; r_c = dx/2 puts its contact surface at the block's left edge
  cc::contact::ToolProfileParams pp;
  pp.rake_deg = 0.0;
  pp.clearance_deg = 7.0;
  pp.rake_length = kH + 10 * dx;
  pp.flank_length = kH;
  cc::fem::FeToolParams fp;
  fp.cf = 0.0;
  fp.r_c = 0.5 * dx;
  cc::fem::FeTool wall(cc::contact::ToolProfile(pp), RigidMotion::translation(0.0, 0.0, 0.0),
                       cc::contact::Pose2{}, fp);
  s.add_tool(&push);
  s.add_tool(&tool);
  s.add_tool(&wall);
  s.initialize();
  double mass = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body_of(i) == Body::Workpiece) mass += p.m[i];
  const double push_n = mass * bn;  // applied normal push at full ramp [N/m]
  SlideResult r;
  double sum_ft = 0, sum_fn = 0, sum_ratio = 0;
  while (s.time() < kRunT) {
    s.step();
    ++r.steps;
    r.min_distance = std::min(r.min_distance, tool.diagnostics().min_distance_m / dx);
    r.momentum_residual = std::max(r.momentum_residual, s.budgets().momentum_residual());
    r.wall_fy_max = std::max(r.wall_fy_max, std::abs(wall.force_y()));
    r.wall_pen = std::max(r.wall_pen, wall.diagnostics().max_penetration_m / dx);
    if (s.time() > kRunT - kWindowT) {
      ++r.window_steps;
      sum_ft += std::abs(tool.force_x());
      sum_fn += std::abs(tool.force_y());
      sum_ratio += -tool.force_y() / push_n;
    }
  }
  r.mu_eff = sum_ft / sum_fn;
  r.fn_over_push = sum_ratio / static_cast<double>(r.window_steps);
  double vb = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body_of(i) == Body::Workpiece) vb += p.m[i] * p.vx[i] / mass;
  double vtx, vty;
  tool.velocity_at(0.5 * kW, 0.0, vtx, vty);
  r.slip_end = vb - vtx;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body_of(i) == Body::Workpiece) r.eps_p_max = std::max(r.eps_p_max, p.eps_p[i]);
  return r;
}

}  // namespace

// Normal balance: in steady sliding the block's mean vertical acceleration vanishes, so the window
// mean of F_n equals the applied push; 5 % allows for the ringing of the block on its contact (the
// FE test's stick case uses the same bound), measured below. mu_eff is only reported.
TEST(SphToolFriction, EffectiveFrictionOfSphNoF) {
  struct Case {
    double dx;
    bool av;
  };
  double mu[2][2] = {};
  int k = 0;
  for (const Case c : {Case{1e-5, true}, Case{1e-5, false}, Case{5e-6, true}, Case{5e-6, false}}) {
    const SlideResult r = slide(c.dx, c.av);
    mu[k / 2][k % 2] = r.mu_eff;
    ++k;
    std::printf("SPH.NO.F slide: dx %.0e m (%d particles over H), AV %s: mu_eff = %.5f, F_n/push %.4f, "
                "slip at end %.3f m/s (V_c %.3f), min distance %.3f dx, momentum residual %.2g, "
                "side wall |F_y| max %.2g N/m (pen. %.3g dx), max eps_p %.3g, %ld steps (window %ld)\n",
                c.dx, static_cast<int>(std::lround(kH / c.dx)), c.av ? "on " : "off", r.mu_eff, r.fn_over_push,
                r.slip_end, kVc, r.min_distance, r.momentum_residual, r.wall_fy_max, r.wall_pen, r.eps_p_max,
                r.steps, r.window_steps);
    EXPECT_TRUE(std::isfinite(r.mu_eff));
    EXPECT_GE(r.mu_eff, 0.0);
    EXPECT_NEAR(r.fn_over_push, 1.0, 0.05);
    EXPECT_GT(r.slip_end, 0.5 * kVc) << "the slip must be enforced";
    EXPECT_EQ(r.wall_fy_max, 0.0) << "the frictionless side wall must take no normal load";
    EXPECT_LT(r.momentum_residual, 1e-10);
  }
  for (int res = 0; res < 2; ++res) {
    std::printf("dx %s: mu_eff AV on %.5f, AV off %.5f (change %.3g %%)\n", res == 0 ? "1e-5" : "5e-6",
                mu[res][0], mu[res][1], 100.0 * (mu[res][1] - mu[res][0]) / mu[res][0]);
    EXPECT_NE(mu[res][0], mu[res][1]);
  }
  // Not Coulomb: the tangential traction tau = mu_eff sigma_n is carried by the sheared (plastic) bottom
  // layer of the block and is bounded by its shear yield stress k = sigma_y/sqrt(3) = 254 MPa, so mu_eff
  // depends on the normal stress. Reported, not asserted: the same run at twice the push.
  const SlideResult r2 = slide(1e-5, true, 2.0 * kSigmaN);
  std::printf("dx 1e-5, AV on: sigma_n %.0f MPa: mu_eff %.5f (tau = %.1f MPa); sigma_n %.0f MPa: mu_eff %.5f "
              "(tau = %.1f MPa); k = sigma_y/sqrt(3) = %.1f MPa\n",
              kSigmaN / 1e6, mu[0][0], mu[0][0] * kSigmaN / 1e6, 2 * kSigmaN / 1e6, r2.mu_eff,
              r2.mu_eff * 2 * kSigmaN / 1e6, ElasticPlastic{}.sigma_y / std::sqrt(3.0) / 1e6);
  EXPECT_TRUE(std::isfinite(r2.mu_eff));
  EXPECT_NEAR(r2.fn_over_push, 1.0, 0.05);
}

// The SPH.NO.F wall-state rules of issue 14 in the same sliding set-up (dx = 1e-5, AV on for the
// workpiece): the normal reaction still balances the push (5 %), mu_eff is reported for the report's
// table; the rules must differ (else the switch does nothing).
TEST(SphToolFriction, EffectiveFrictionPerWallStateRule) {
  double mu[2][2] = {};
  for (int st = 0; st < 2; ++st)
    for (int tav = 0; tav < 2; ++tav) {
      const auto state = st ? ToolWallState::Extrapolated : ToolWallState::Evolved;
      const SlideResult r = slide(1e-5, true, kSigmaN, state, tav == 1);
      mu[st][tav] = r.mu_eff;
      std::printf("SPH.NO.F slide dx 1e-5: state %s, tool AV %s: mu_eff = %.5f, F_n/push %.4f, min distance "
                  "%.3f dx, slip at end %.3f m/s\n",
                  st ? "extrapolated" : "evolved", tav ? "on " : "off", r.mu_eff, r.fn_over_push, r.min_distance,
                  r.slip_end);
      EXPECT_TRUE(std::isfinite(r.mu_eff));
      EXPECT_NEAR(r.fn_over_push, 1.0, 0.05);
      EXPECT_GT(r.slip_end, 0.5 * kVc);
      EXPECT_LT(r.momentum_residual, 1e-10);
    }
  EXPECT_NE(mu[0][1], mu[1][1]);
  EXPECT_NE(mu[1][0], mu[1][1]);
}
