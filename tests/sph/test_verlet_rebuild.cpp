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
