// Conservation (docs/numerics.md §7.1, §7.2): linear momentum of an isolated body to round-off, the energy
// budget with XSPH off, the momentum budget of a block pushed by an SPH tool against fixed
// particles, the contact distance of that push, and thread-count determinism.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"
#include "sph_test_util.hpp"

using namespace cc::sph;

namespace {
constexpr double kDx = 1e-4;
}

// Isolated 16 x 16 block with a drift (1, -0.5) m/s plus a random velocity field of +-2 m/s (it rings
// and dissipates through AV): sum m v stays constant to 1e-12 relative to sum m |v| over 500 steps
// (antisymmetric pair forces, round-off only); Budgets::momentum_residual() < 1e-12. (The energy of
// this white-noise field sits in grid-scale modes with omega dt ~ 1, where the O((omega dt)^2)
// integrator error is ~1 %; the energy budget is asserted on a smooth mode below.)
TEST(Conservation, IsolatedBodyMomentum) {
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.xsph_eps = 0.0;
  Solver s(cfg, mat, kDx, -20 * kDx, 40 * kDx, -20 * kDx, 40 * kDx);
  auto& p = s.particles();
  testutil::add_block(p, 16, 16, kDx, 0, 0, mat.rho0, Body::Workpiece);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  double scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 1.0 + u(rng);
    p.vy[i] = -0.5 + u(rng);
    scale += p.m[i] * std::hypot(p.vx[i], p.vy[i]);
  }
  s.initialize();
  double px0, py0;
  testutil::workpiece_momentum(p, px0, py0);
  const double ke0 = s.budgets().kinetic;
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    s.step();
    double px, py;
    testutil::workpiece_momentum(p, px, py);
    worst = std::max(worst, std::hypot(px - px0, py - py0) / scale);
  }
  std::printf("isolated: momentum drift %.3g (rel. sum m|v|), residual %.3g, KE %.3g -> %.3g\n", worst,
              s.budgets().momentum_residual(), ke0, s.budgets().kinetic);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(s.budgets().momentum_residual(), 1e-12);
  EXPECT_LT(s.budgets().kinetic, 0.9 * ke0) << "the test must exercise the AV dissipation path";
}

// Isolated oscillating body: a 32 x 16 block with the smooth axial mode v_x = 2 sin(pi x/L) m/s
// rings for 800 steps (several periods); KE + sum m e is closed to 1e-3 (XSPH off, AV on).
TEST(Conservation, IsolatedBodyEnergy) {
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.xsph_eps = 0.0;
  Solver s(cfg, mat, kDx, -20 * kDx, 52 * kDx, -20 * kDx, 36 * kDx);
  auto& p = s.particles();
  testutil::add_block(p, 32, 16, kDx, 0, 0, mat.rho0, Body::Workpiece);
  for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = 2.0 * std::sin(3.141592653589793 * p.x[i] / (32 * kDx));
  s.initialize();
  double worst = 0;
  for (int k = 0; k < 800; ++k) {
    s.step();
    worst = std::max(worst, s.budgets().energy_error());
  }
  std::printf("isolated smooth mode: energy error %.3g (KE %.3g, internal %.3g J/m)\n", worst, s.budgets().kinetic,
              s.budgets().internal);
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(s.budgets().internal, 0.1 * s.budgets().kinetic) << "energy must have been exchanged";
}

namespace {

struct PushRun {
  std::vector<double> fx, fy;  // tool force series
  double worst_momentum = 0, worst_energy = 0, min_distance = 1e9, supp_x = 0;
  double tool_work = 0, final_ke = 0;
  double px_direct_residual = 0;
  std::vector<double> final_state;  // x, y, vx, vy, rho, sxx, syy, sxy of every particle after the last step
  double skip_fraction = 0;         // Solver::cluster_skip_fraction() after the last step
};

// 20 x 12 block, 3 fixed columns at its right end, a 3-column SphTool wall at its left moving +x at
// 2 m/s (ramp 200 ns); XSPH off.
// switch_every > 0: the thread count alternates between 1 and 2 every switch_every steps (as the driver's
// adaptive thread count may change it between any two steps).
PushRun run_push(int steps, PairList pairs = PairList::Half, double xsph = 0.0, bool corr = false,
                 int switch_every = 0, bool skip_clusters = true) {
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.skip_clusters_outside_support = skip_clusters;
  cfg.xsph_eps = xsph;
  cfg.pair_list = pairs;
  cfg.gradient_correction = corr;
  const double h = cfg.h_over_dx * kDx;
  Solver s(cfg, mat, kDx, -20 * kDx, 40 * kDx, -20 * kDx, 40 * kDx);
  auto& p = s.particles();
  testutil::add_block(p, 20, 12, kDx, 0, 0, mat.rho0, Body::Workpiece);
  testutil::add_block(p, 3, 12, kDx, 20 * kDx, 0, mat.rho0, Body::Fixed);
  std::vector<double> X, Y;
  testutil::tool_lattice(3, 12, kDx, -3 * kDx, 0, X, Y);
  SphTool tool(X, Y, RigidMotion::translation(2.0, 0.0, 2e-7), mat.rho0 * kDx * kDx, mat.rho0, kDx, h, p);
  s.add_tool(&tool);
  s.initialize();
  PushRun r;
  double px0, py0, ix = 0, iy = 0;
  testutil::workpiece_momentum(p, px0, py0);
  for (int k = 0; k < steps; ++k) {
    if (switch_every > 0) omp_set_num_threads(k / switch_every % 2 == 0 ? 1 : 2);
    s.step();
    r.fx.push_back(tool.force_x());
    r.fy.push_back(tool.force_y());
    r.worst_momentum = std::max(r.worst_momentum, s.budgets().momentum_residual());
    // Budgets::energy_error() is relative to max(E0, W_tool, E_tot), which is ~0 in the first steps of a
    // push from rest (E0 = 0); judge it once the tool has done 1 % of its final work (step 70).
    if (k >= 70) r.worst_energy = std::max(r.worst_energy, s.budgets().energy_error());
    r.min_distance = std::min(r.min_distance, tool.diagnostics().min_distance_m);
    // direct budget: d/dt sum m v = -F_tool + F_supp, integrated with the solver's step
    ix += s.dt() * (-tool.force_x() + s.support_force_x());
    iy += s.dt() * (-tool.force_y() + s.support_force_y());
    double px, py;
    testutil::workpiece_momentum(p, px, py);
    const double sc = std::max({std::hypot(px, py), std::hypot(ix, iy), 1e-300});
    r.px_direct_residual = std::max(r.px_direct_residual, std::hypot(px - px0 - ix, py - py0 - iy) / sc);
  }
  r.supp_x = s.support_force_x();
  r.tool_work = s.budgets().tool_work;
  r.final_ke = s.budgets().kinetic;
  for (const Field* f : {&p.x, &p.y, &p.vx, &p.vy, &p.rho, &p.sxx, &p.syy, &p.sxy})
    r.final_state.insert(r.final_state.end(), f->begin(), f->end());
  r.skip_fraction = s.cluster_skip_fraction();
  return r;
}

}  // namespace

// Pushed block: momentum budget d/dt sum m v = -F_tool + F_supp closed to 1e-10 relative (budget
// and direct sums), energy budget with the tool work closed to 1e-3, no workpiece particle closer than
// 0.5 dx to a tool particle, and the wall really loads the supports.
TEST(Conservation, PushedBlockBudgets) {
  const PushRun r = run_push(700);
  std::printf("push: momentum residual %.3g (direct %.3g), energy error %.3g, tool work %.3g J/m, KE %.3g J/m, "
              "min distance %.3f dx, F_supp,x %.3g N/m\n",
              r.worst_momentum, r.px_direct_residual, r.worst_energy, r.tool_work, r.final_ke,
              r.min_distance / kDx, r.supp_x);
  EXPECT_LT(r.worst_momentum, 1e-10);
  EXPECT_LT(r.px_direct_residual, 1e-10);
  EXPECT_LT(r.worst_energy, 1e-3);
  EXPECT_GT(r.min_distance, 0.5 * kDx);
  EXPECT_GT(r.tool_work, 0.0);
  EXPECT_LT(r.supp_x, 0.0) << "the fixed columns must push back (-x) on the block";
}

// Bit-identical tool force series, every step, and not trivially zero.
static void expect_same_forces(const PushRun& a, const PushRun& b) {
  ASSERT_EQ(a.fx.size(), b.fx.size());
  for (std::size_t k = 0; k < a.fx.size(); ++k) {
    ASSERT_EQ(a.fx[k], b.fx[k]) << "step " << k;
    ASSERT_EQ(a.fy[k], b.fy[k]) << "step " << k;
  }
  EXPECT_NE(a.fx.back(), 0.0);
}

// The same push with 1 and 2 OpenMP threads gives bit-identical tool force series (gather loop,
// serial reductions in index order).
TEST(Conservation, ThreadCountDeterminism) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const PushRun a = run_push(200);
  omp_set_num_threads(2);
  const PushRun b = run_push(200);
  omp_set_num_threads(saved);
  expect_same_forces(a, b);
}

// The thread count may change between any two steps (drivers/thread_governor.hpp): alternating 1 and 2
// threads every 3 steps (so that list rebuilds fall under both counts) gives the bits of a 1-thread run,
// for the default (cluster) and the half list.
TEST(Conservation, ThreadCountMayChangeBetweenSteps) {
  for (const PairList pl : {PairList::Cluster, PairList::Half}) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const PushRun one = run_push(200, pl, 0.5, false);
    const PushRun mixed = run_push(200, pl, 0.5, false, 3);
    omp_set_num_threads(saved);
    expect_same_forces(one, mixed);
  }
}

// The cluster loop skips a row's clusters whose bounding box lies outside the support 2h. Their lanes
// have mask 0 and add exact zeros, and the box test is conservative (never above a lane's r^2), so the
// skip must change no bit: the tool force series of every step and the final state of every particle
// are bit-identical with and without it (XSPH on; with and without the gradient correction, so that every
// sum is used). A box test that dropped a lane inside the support would change the forces at once. The
// skip is not idle here: the last step's pair loop skipped at least 5 % of the list's entries (the list's
// radius is 2h + 0.2 h; 14-20 % is typical of the block and the scenes), and none with the skip off.
TEST(Conservation, ClusterSkipChangesNoBit) {
  for (const bool corr : {false, true}) {
    const PushRun skip = run_push(200, PairList::Cluster, 0.5, corr, 0, true);
    const PushRun all = run_push(200, PairList::Cluster, 0.5, corr, 0, false);
    expect_same_forces(skip, all);
    ASSERT_EQ(skip.final_state.size(), all.final_state.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < skip.final_state.size(); ++k)
      differ += std::memcmp(&skip.final_state[k], &all.final_state[k], sizeof(double)) != 0 ? 1 : 0;
    EXPECT_EQ(differ, 0u) << "state values that differ (correction " << corr << ")";
    std::printf("cluster skip (correction %d): the last step skipped %.1f %% of the list entries\n", int(corr),
                100.0 * skip.skip_fraction);
    EXPECT_GT(skip.skip_fraction, 0.05);
    EXPECT_EQ(all.skip_fraction, 0.0);
  }
}

// Each pair once (half list, Newton's third law), the gather over clusters of 8 lanes (cluster list) and
// every pair from both sides (gather) are the same sums in other orders: the tool force series agree to
// round-off. 1e-9 relative: the orders differ by a few ulp per step, amplified over 200 steps of an
// elastic-plastic push to ~1e-12 here (measured); a term missing on one side of the pair (e.g. the j-side
// of the energy or XSPH sum) gives > 1e-3, a lane left unmasked (i itself, a tool-tool pair) more.
// With XSPH and the gradient correction on, so that every scattered quantity is used.
TEST(Conservation, HalfAndClusterListsEqualGather) {
  for (const PairList pl : {PairList::Half, PairList::Cluster})
    for (const bool corr : {false, true}) {
      const PushRun a = run_push(200, pl, 0.5, corr);
      const PushRun b = run_push(200, PairList::Full, 0.5, corr);
      ASSERT_EQ(a.fx.size(), b.fx.size());
      double scale = 0, worst = 0;
      for (std::size_t k = 0; k < a.fx.size(); ++k) scale = std::max({scale, std::abs(b.fx[k]), std::abs(b.fy[k])});
      for (std::size_t k = 0; k < a.fx.size(); ++k)
        worst = std::max({worst, std::abs(a.fx[k] - b.fx[k]), std::abs(a.fy[k] - b.fy[k])});
      std::printf("%s vs gather (correction %d): max |dF| / max |F| = %.3g, momentum residual %.3g / %.3g\n",
                  pl == PairList::Half ? "half" : "cluster", int(corr), worst / scale, a.worst_momentum,
                  b.worst_momentum);
      EXPECT_GT(scale, 0.0);
      EXPECT_LT(worst, 1e-9 * scale);
      EXPECT_LT(a.worst_momentum, 1e-10);
    }
  // and both are bit-identical for 1 and 2 threads (half: fixed blocks, slots merged in slot order;
  // cluster: a gather, lanes added in lane order)
  for (const PairList pl : {PairList::Half, PairList::Cluster}) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const PushRun one = run_push(200, pl, 0.5, false);
    omp_set_num_threads(2);
    const PushRun two = run_push(200, pl, 0.5, false);
    omp_set_num_threads(saved);
    expect_same_forces(one, two);
  }
}
