// The Verlet list's rebuild criterion (docs/numerics.md §1.4): rebuilt when, and only when, some particle
// has moved more than skin/2 since the last build. The check runs inside the EOS pass (issue 18); a
// check that always fires gives the same forces (only slower) and one that never fires loses pairs
// slowly, so neither shows in a force test: this counts the builds.
#include <gtest/gtest.h>

#include "one_thread.hpp"
#include "sph/solver.hpp"
#include "sph_test_util.hpp"

using namespace cc::sph;

namespace {
constexpr double kDx = 1e-4;

// 10 x 10 aluminium block at rest inside a grid with a margin of 10 dx (tests/sph/sph_test_util.hpp).
struct Block : testutil::RestingBlock {
  explicit Block(SolverConfig cfg) : RestingBlock(cfg, kDx) {}
};
}  // namespace

// At rest nothing moves: the list of initialize() (build 1) serves every step.
TEST(VerletRebuild, BlockAtRestKeepsItsList) {
  for (int threads : {1, 2}) {
    const cc::test::Threads use(threads);  // the check ORs over the threads' ranges
    SolverConfig cfg;
    Block b(cfg);
    ASSERT_EQ(b.s.neighbour_builds(), 1);
    for (int k = 0; k < 30; ++k) b.s.step();
    EXPECT_EQ(b.s.neighbour_builds(), 1) << threads << " thread(s)";
  }
}

// A uniform translation moves every particle by exactly d = v dt per step (no relative velocity: no
// force, no XSPH, no density change). The check sees the mid-step positions, (s - 1/2) d after
// initialize() at step s, then k d after a rebuild k steps back. With d = (skin/2) / 4.25 the first
// rebuild is at step 5 (4.5 d = 1.06 skin/2; step 4: 3.5 d = 0.82 skin/2), then every 5 steps
// (5 d = 1.18, 4 d = 0.94 skin/2): steps 5, 10, ..., 30, so 7 builds with initialize()'s. Every step is
// >= 5.9 % of skin/2 from the threshold, far beyond the round-off of the positions, so the count is exact.
TEST(VerletRebuild, TranslatingBlockRebuildsWhenItHasMovedHalfTheSkin) {
  for (int threads : {1, 2}) {
    const cc::test::Threads use(threads);  // the check ORs over the threads' ranges
    SolverConfig cfg;
    Block b(cfg);
    const double half_skin = 0.5 * cfg.neighbour_skin * b.s.h();
    const double v = half_skin / 4.25 / b.s.dt();
    Particles& p = b.s.particles();
    for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = v;
    for (int k = 0; k < 4; ++k) b.s.step();
    EXPECT_EQ(b.s.neighbour_builds(), 1) << threads << " thread(s): 3.5 d < skin/2 after 4 steps";
    for (int k = 4; k < 30; ++k) b.s.step();
    EXPECT_EQ(b.s.neighbour_builds(), 7) << threads << " thread(s): rebuilds at steps 5, 10, ..., 30";
    EXPECT_NEAR(p.x[0], 0.5 * kDx + 30 * v * b.s.dt(), 1e-9 * kDx) << "the block translates uniformly";
  }
}

// The list holds every pair closer than 2h + skin at the build, so a pair that closes the last gap
// inside the skin interacts without a rebuild. Two particles 2.05 h apart approach at +-v; the first one
// sits 0.01 h inside the first grid column, so with a grid cell of 2h (instead of the list radius 2.2 h)
// the second one would lie two cells away and never become a list candidate. Both move < skin/2 = 0.1 h,
// so the list of initialize() must serve: at a distance of 1.99 h or less (0.01 h inside the support,
// 0.004 h closed per step, far from round-off) each must count the other as a neighbour.
TEST(VerletRebuild, PairEnteringTheSupportInsideTheSkinInteracts) {
  for (int threads : {1, 2}) {
    const cc::test::Threads use(threads);
    SolverConfig cfg;
    ElasticPlastic mat;
    const double h = cfg.h_over_dx * kDx;
    Solver s(cfg, mat, kDx, 0.0, 40 * h, 0.0, 40 * h);
    Particles& p = s.particles();
    const double xa = 1.99 * h, y = 20 * h;  // grid from x = 0: first column [0, cell)
    p.add(xa, y, mat.rho0 * kDx * kDx, mat.rho0, Body::Workpiece);
    p.add(xa + 2.05 * h, y, mat.rho0 * kDx * kDx, mat.rho0, Body::Workpiece);
    s.initialize();
    const double v = 0.002 * h / s.dt();  // 0.004 h of the gap per step
    p.vx[0] = v;
    p.vx[1] = -v;
    int inside = 0;
    for (int k = 0; k < 40; ++k) {
      s.step();
      if (p.x[1] - p.x[0] < 1.99 * h) {
        ++inside;
        EXPECT_EQ(s.neighbours(0), 1) << threads << " thread(s), step " << k;
        EXPECT_EQ(s.neighbours(1), 1) << threads << " thread(s), step " << k;
      }
    }
    EXPECT_EQ(s.neighbour_builds(), 1) << "both moved < skin/2";
    EXPECT_GT(inside, 5) << "the pair must enter the support during the run";
  }
}
