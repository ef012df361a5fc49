// Both tool models behind the one interface sph::Tool (issue 2): a small elastic-plastic aluminium
// block with Fixed particles on its right side is pushed in +x by the flat, vertical face of a moving
// tool. The test body drives the tool only through sph::Tool* (move_to, add_contribution via the
// solver, force_x/y, velocity_at, diagnostics); only the factory knows the concrete class.
//   SPH tool (SPH.NO.F, rule A1): particles from contact::layered_fill of the profile (4 layers).
//   FE tool: the same profile, penalty contact with r_c = dx/2 (so its contact surface sits where
//   the SPH tool's geometric surface is: dx/2 outside the outer particle layer), frictionless, with
//   the FCL query and with the exact 2D query.
#include <gtest/gtest.h>

#include "tests/one_thread.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "contact/layered_fill.hpp"
#include "contact/tool_profile.hpp"
#include "contact/vec2.hpp"
#include "fem/fe_tool.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"
#include "sph/tool.hpp"

using namespace cc::sph;
using cc::contact::Pose2;
using cc::contact::ToolProfile;
using cc::contact::ToolProfileParams;
using cc::contact::Vec2;

namespace {

constexpr double kDx = 2e-5;          // lattice spacing [m]
constexpr int kNx = 20, kNy = 10;     // workpiece block [particles]
constexpr int kFixedCols = 3;         // Fixed columns on the right (>= the kernel support 2h = 3 dx)
constexpr double kV = 2.0;            // tool speed along +x [m/s]
constexpr int kRampSteps = 100;       // C1 start ramp of the tool [steps]
constexpr int kSteps = 1500;          // run length: the tool advances ~0.2 dx, ~1 % strain (yields)

// Zero-rake profile: its rake face is the vertical segment x = 0, 0 <= y <= 30 dx of the tool frame
// with outward normal exactly (1, 0); the body lies at x < 0. Placed with the sharp tip 10 dx below the
// block, the face covers the block's left side (0 <= y <= 10 dx) with 10 dx to spare at either end,
// so the block sees only a flat wall (the tip and the flank are > 3 dx = 2h away).
ToolProfile wall_profile() {
  ToolProfileParams pp;
  pp.rake_deg = 0.0;
  pp.clearance_deg = 7.0;
  pp.rake_length = 30 * kDx;
  pp.flank_length = 30 * kDx;
  return ToolProfile(pp);
}
const Pose2 kReference = Pose2::make(0.0, Vec2{0.0, -10 * kDx});

enum class Model { Sph, FeFcl, FeExact };

std::string model_name(Model m) {
  switch (m) {
    case Model::Sph: return "SphTool";
    case Model::FeFcl: return "FeToolFcl";
    case Model::FeExact: return "FeToolExact";
  }
  return "?";
}

// The only place that knows the concrete tool classes.
std::unique_ptr<Tool> make_tool(Model model, Particles& p, double h, double ramp_s) {
  const ToolProfile prof = wall_profile();
  const double rho0 = ElasticPlastic{}.rho0;
  const RigidMotion m = RigidMotion::translation(kV, 0.0, ramp_s);
  if (model == Model::Sph) {
    std::vector<double> X, Y;
    for (const Vec2& q : cc::contact::layered_fill(prof.polygon(), kDx, 4)) {
      const Vec2 w = kReference.to_world(q);
      X.push_back(w.x);
      Y.push_back(w.y);
    }
    return std::make_unique<SphTool>(X, Y, m, rho0 * kDx * kDx, rho0, kDx, h, p);
  }
  cc::fem::FeToolParams fp;
  fp.r_c = 0.5 * kDx;
  fp.use_fcl = (model == Model::FeFcl);
  return std::make_unique<cc::fem::FeTool>(prof, m, kReference, fp);
}
// Small runs: one OpenMP thread (fork/join overhead dominates at ~1000 particles on a loaded machine).
using cc::test::OneThread;

struct PushResult {
  double worst_budget = 0;       // max over steps of Budgets::momentum_residual()
  double worst_direct = 0;       // same budget summed here from the Tool* reaction
  double min_distance = 1e300;   // min over steps of diagnostics().min_distance_m
  double max_penetration = 0;    // max over steps of diagnostics().max_penetration_m
  long first_contact = -1;       // first step with a contact and a non-zero reaction
  long steps_in_contact = 0, steps_not_opposing = 0;
  double final_fx = 0, final_supp_x = 0, final_eps_p = 0, tool_travel = 0;
};

PushResult push(Model model) {
  OneThread one;
  const ElasticPlastic mat;  // aluminium of the paper (E 73 GPa, nu 0.33, sigma_y 440 MPa)
  SolverConfig cfg;
  cfg.xsph_eps = 0.0;  // verification setting (docs/numerics.md §3.3)
  cfg.v_ref = kV;
  const double h = cfg.h_over_dx * kDx;
  Solver s(cfg, mat, kDx, -35 * kDx, 30 * kDx, -15 * kDx, 25 * kDx);
  Particles& p = s.particles();
  const double m = mat.rho0 * kDx * kDx;
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < kNx + kFixedCols; ++i)
      p.add((i + 0.5) * kDx, (j + 0.5) * kDx, m, mat.rho0, i < kNx ? Body::Workpiece : Body::Fixed);
  std::unique_ptr<Tool> owned = make_tool(model, p, h, kRampSteps * s.cfl_dt());
  Tool* tool = owned.get();
  s.add_tool(tool);
  s.initialize();

  PushResult r;
  double px0 = 0, py0 = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body_of(i) == Body::Workpiece) px0 += p.m[i] * p.vx[i], py0 += p.m[i] * p.vy[i];
  double ix = 0, iy = 0;
  double x_face0 = 0, y_face = 5 * kDx;  // a material point of the face, tracked via velocity_at
  for (long n = 0; n < kSteps; ++n) {
    s.step();
    r.worst_budget = std::max(r.worst_budget, s.budgets().momentum_residual());
    ix += s.dt() * (-tool->force_x() + s.support_force_x());
    iy += s.dt() * (-tool->force_y() + s.support_force_y());
    double px = 0, py = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.body_of(i) == Body::Workpiece) px += p.m[i] * p.vx[i], py += p.m[i] * p.vy[i];
    const double sc = std::max({std::hypot(px, py), std::hypot(ix, iy), 1e-300});
    r.worst_direct = std::max(r.worst_direct, std::hypot(px - px0 - ix, py - py0 - iy) / sc);

    const ToolDiagnostics d = tool->diagnostics();
    r.min_distance = std::min(r.min_distance, d.min_distance_m);
    r.max_penetration = std::max(r.max_penetration, d.max_penetration_m);
    double vx, vy;
    tool->velocity_at(x_face0, y_face, vx, vy);
    x_face0 += s.dt() * vx;
    const double fdotv = tool->force_x() * vx + tool->force_y() * vy;
    if (r.first_contact < 0 && d.contacts > 0 && (tool->force_x() != 0.0 || tool->force_y() != 0.0))
      r.first_contact = n;
    if (r.first_contact >= 0) {
      ++r.steps_in_contact;
      if (!(fdotv < 0.0)) ++r.steps_not_opposing;
    }
  }
  r.final_fx = tool->force_x();
  r.final_supp_x = s.support_force_x();
  r.tool_travel = x_face0;
  for (std::size_t i = 0; i < p.size(); ++i) r.final_eps_p = std::max(r.final_eps_p, p.eps_p[i]);
  return r;
}

class ToolInterface : public ::testing::TestWithParam<Model> {};

}  // namespace

// (a) Momentum budget d/dt sum m v (workpiece) = -F_tool + F_supports closed to 1e-10 relative: the
//     pair forces are antisymmetric and the FE reaction is minus the sum of the applied contact forces,
//     so only round-off of the sums remains (~1e-14 expected; 1e-10 leaves room for the ~1e5 steps
//     of accumulation of a long run without hiding a missing force, which would show at O(1)).
// (b) Non-penetration. SPH tool: no workpiece particle closer than 0.5 dx to a tool particle (the
//     particles start dx apart; 0.5 dx means the surface rows have interpenetrated by half a spacing,
//     i.e. the pressure repulsion failed; measured 0.97 dx at ~1 % strain).
//     FE tool: penetration below the contact surface (gap s - r_c < 0) < 0.1 dx (docs/numerics.md §6.2: the
//     penalty spring alpha_c m/dt^2 under the ~9e3 N/m per surface particle of this push gives
//     g = f dt^2/(alpha_c m) ~ 0.008 dx (measured 0.0098 dx); 0.1 dx is where the contact surface
//     would visibly move at this resolution).
// (c) Once in contact the reaction opposes the motion at every step: F_tool . V_tool < 0.
TEST_P(ToolInterface, PushedBlockBudgetContactAndReaction) {
  const Model model = GetParam();
  const PushResult r = push(model);
  std::printf("%s: momentum residual %.3g (direct %.3g), min distance %.4f dx, max penetration %.3g dx, "
              "first contact step %ld, steps in contact %ld (not opposing %ld), final F_tool,x %.4g N/m, "
              "F_supp,x %.4g N/m, tool travel %.3f dx, max eps_p %.3g\n",
              model_name(model).c_str(), r.worst_budget, r.worst_direct, r.min_distance / kDx,
              r.max_penetration / kDx, r.first_contact, r.steps_in_contact, r.steps_not_opposing, r.final_fx,
              r.final_supp_x, r.tool_travel / kDx, r.final_eps_p);
  EXPECT_LT(r.worst_budget, 1e-10);
  EXPECT_LT(r.worst_direct, 1e-10);
  if (model == Model::Sph) {
    EXPECT_GT(r.min_distance, 0.5 * kDx);
  } else {
    EXPECT_LT(r.max_penetration, 0.1 * kDx);
  }
  ASSERT_GE(r.first_contact, 0) << "the tool never touched the block";
  EXPECT_EQ(r.steps_not_opposing, 0);
  EXPECT_GT(r.steps_in_contact, kSteps / 2);
  EXPECT_LT(r.final_fx, 0.0);       // the block pushes the tool back (-x)
  EXPECT_LT(r.final_supp_x, 0.0);   // and the Fixed columns push the block back (-x)
  EXPECT_GT(r.final_eps_p, 0.0);    // elastic-plastic: the push yields the block
}

INSTANTIATE_TEST_SUITE_P(BothModels, ToolInterface,
                         ::testing::Values(Model::Sph, Model::FeFcl, Model::FeExact),
                         [](const ::testing::TestParamInfo<Model>& i) { return model_name(i.param); });
