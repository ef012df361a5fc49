// Health checks (docs/numerics.md §3.5): each failure stops the run with an UnstableError whose check(),
// particle() and step() identify it and whose message names all three.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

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

void expect_names(const UnstableError& e, const std::string& check) {
  const std::string w = e.what();
  EXPECT_EQ(e.check(), check);
  EXPECT_NE(w.find(check), std::string::npos) << w;
  EXPECT_NE(w.find("step " + std::to_string(e.step())), std::string::npos) << w;
  EXPECT_NE(w.find("particle " + std::to_string(e.particle())), std::string::npos) << w;
}
}  // namespace

// A NaN velocity is reported as "NaN/Inf" (not as a grid error), whatever the check interval.
TEST(Health, NaNVelocity) {
  for (int every : {1, 10}) {
    SolverConfig cfg;
    cfg.health_every = every;
    Block b(cfg);
    for (int k = 0; k < 3; ++k) b.s.step();
    b.s.particles().vx[55] = std::numeric_limits<double>::quiet_NaN();
    try {
      for (int k = 0; k < 30; ++k) b.s.step();
      FAIL() << "NaN not detected (health_every " << every << ")";
    } catch (const UnstableError& e) {
      expect_names(e, "NaN/Inf");
      EXPECT_GE(e.particle(), 0);
      EXPECT_LE(e.step(), 3 + every + 1);
    }
  }
}

// A particle compressed beyond rho/rho0 = 1.1 is reported as "density ratio" naming that particle.
TEST(Health, DensityRatio) {
  SolverConfig cfg;
  cfg.health_every = 1;
  Block b(cfg);
  b.s.step();
  b.s.particles().rho[37] = 1.15 * b.mat.rho0;
  try {
    b.s.step();
    FAIL() << "density ratio not detected";
  } catch (const UnstableError& e) {
    expect_names(e, "density ratio");
    EXPECT_EQ(e.particle(), 37);
    EXPECT_EQ(e.step(), 2);
  }
}

// The lower density bound is a setting: a particle at rho/rho0 = 0.85 stops the run with the default 0.9
// and not with 0.8, and either way the health checks record the smallest ratio, its particle and time.
// Tolerance 0.01: one step of 20 ns moves the perturbed density by far less (|drho/rho| dt ~ 1e-3).
TEST(Health, DensityLowerBoundIsASettingAndTheMinimumIsRecorded) {
  for (double bound : {0.9, 0.8}) {
    SCOPED_TRACE(bound);
    SolverConfig cfg;
    cfg.health_every = 1;
    cfg.rho_ratio_min = bound;
    Block b(cfg);
    b.s.step();
    EXPECT_GT(b.s.density_extremes().min_ratio, 0.99);  // at rest: ratio 1 up to round-off
    b.s.particles().rho[37] = 0.85 * b.mat.rho0;
    const double t_before = b.s.time();
    bool stopped = false;
    try {
      b.s.step();
    } catch (const UnstableError& e) {
      stopped = true;
      expect_names(e, "density ratio");
      EXPECT_EQ(e.particle(), 37);
    }
    EXPECT_EQ(stopped, bound > 0.85);
    const DensityExtremes& d = b.s.density_extremes();
    EXPECT_NEAR(d.min_ratio, 0.85, 0.01);
    EXPECT_EQ(d.particle_min, 37);
    EXPECT_GT(d.t_min_s, t_before);
  }
}

// A particle pushed outside the grid is reported as "particle left the grid" naming it (never dropped).
TEST(Health, ParticleLeftTheGrid) {
  SolverConfig cfg;
  Block b(cfg);
  b.s.step();
  b.s.particles().x[12] = 25 * kDx;  // beyond xmax = 20 dx
  try {
    b.s.step();
    FAIL() << "particle outside the grid not detected";
  } catch (const UnstableError& e) {
    expect_names(e, "particle left the grid");
    EXPECT_EQ(e.particle(), 12);
    EXPECT_EQ(e.step(), 1);
  }
}

// A block hitting fixed particles at 20 m/s with cfl = 5 (far above the stable ~0.5) blows up, and the
// blow-up is caught by a physical check (density ratio) before any non-finite value appears.
TEST(Health, LargeCflDetectedBeforeNaN) {
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.cfl = 5.0;
  cfg.v_ref = 20.0;
  Solver s(cfg, mat, kDx, -10 * kDx, 30 * kDx, -10 * kDx, 20 * kDx);
  auto& p = s.particles();
  testutil::add_block(p, 10, 10, kDx, 0, 0, mat.rho0, Body::Workpiece);
  testutil::add_block(p, 3, 10, kDx, 10 * kDx, 0, mat.rho0, Body::Fixed);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body_of(i) == Body::Workpiece) p.vx[i] = 20.0;
  s.initialize();
  long steps = 0;
  try {
    for (; steps < 2000; ++steps) s.step();
    FAIL() << "cfl 5 ran 2000 steps without being detected";
  } catch (const UnstableError& e) {
    std::printf("cfl 5: detected by '%s' at step %ld\n", e.check().c_str(), e.step());
    expect_names(e, e.check());
    EXPECT_NE(e.check(), "NaN/Inf") << e.what();
  }
  // the stable set-up (cfl 0.3) runs the same physical time without complaint
  SolverConfig ok = cfg;
  ok.cfl = 0.3;
  Solver s2(ok, mat, kDx, -10 * kDx, 30 * kDx, -10 * kDx, 20 * kDx);
  testutil::add_block(s2.particles(), 10, 10, kDx, 0, 0, mat.rho0, Body::Workpiece);
  testutil::add_block(s2.particles(), 3, 10, kDx, 10 * kDx, 0, mat.rho0, Body::Fixed);
  for (std::size_t i = 0; i < s2.particles().size(); ++i)
    if (s2.particles().body_of(i) == Body::Workpiece) s2.particles().vx[i] = 20.0;
  s2.initialize();
  EXPECT_NO_THROW(for (int k = 0; k < 300; ++k) s2.step());
}

// check_health scans one range per thread (the step's thread ranges) and combines the results; it must
// report what one pass in index order reports: the first failing particle (not a later range's), and the
// first particle of the smallest density ratio when two particles share it. A 96 x 96 block (9 216
// particles; on 2 threads the cut lies near the middle, 4 608), checked on 1 and 2 threads without a
// step, so the planted ratios are exact; each pair of planted particles straddles the cut.
TEST(Health, ParallelScanReportsWhatTheSerialPassReports) {
  const ElasticPlastic mat;
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    const cc::test::Threads use(threads);
    SolverConfig cfg;
    cfg.rho_ratio_min = 0.8;
    Solver s(cfg, mat, kDx, -10 * kDx, 106 * kDx, -10 * kDx, 106 * kDx);
    testutil::add_block(s.particles(), 96, 96, kDx, 0, 0, mat.rho0, Body::Workpiece);
    s.initialize();
    auto& p = s.particles();
    ASSERT_EQ(p.size(), 9216u);
    // a tie of the smallest ratio, one particle in each range: the first one is recorded
    p.rho[9000] = 0.85 * mat.rho0;
    p.rho[3000] = 0.85 * mat.rho0;
    s.check_health();
    EXPECT_EQ(s.density_extremes().particle_min, 3000);
    EXPECT_DOUBLE_EQ(s.density_extremes().min_ratio, 0.85);
    // two failures, the later one in the second range and of an earlier check (NaN): the first
    // particle in index order is reported
    p.vx[8000] = std::numeric_limits<double>::quiet_NaN();
    p.rho[2000] = 1.15 * mat.rho0;
    try {
      s.check_health();
      FAIL() << "failures not detected";
    } catch (const UnstableError& e) {
      expect_names(e, "density ratio");
      EXPECT_EQ(e.particle(), 2000);
    }
    p.rho[2000] = mat.rho0;
    try {
      s.check_health();
      FAIL() << "NaN not detected";
    } catch (const UnstableError& e) {
      expect_names(e, "NaN/Inf");
      EXPECT_EQ(e.particle(), 8000);
    }
  }
}
