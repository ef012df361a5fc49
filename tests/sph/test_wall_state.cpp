// Extrapolated wall state (sph/wall_state.hpp; Adami, Hu & Adams 2012, J. Comput. Phys. 231:7057,
// Eq. (27)): on a block of workpiece particles at a uniform pressure p0 the wall (tool) particles
// get exactly p0 (the kernel-weighted average of a constant), to round-off: 1e-12 relative. The
// acceleration term, the no-adhesion clip, the EOS-inverse density and the no-neighbour rule are
// checked against hand values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/particles.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"
#include "sph/wall_state.hpp"

namespace {
using namespace cc::sph;

struct Scene {
  Particles p;
  NeighbourGrid grid;
  NeighbourList nl;
  std::vector<double> c, vol, sexx, seyy;
  double dx = 1e-5, h = 1.5e-5, rho0 = 2700, K = 7e10;
  // workpiece block [0, 20 dx] x [0, 10 dx] at density rho, pressure p0; 3 tool layers above it,
  // plus one tool particle far away (no workpiece neighbour)
  Scene(double p0, double rho) {
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 20; ++i) {
        p.add((i + 0.5) * dx, (j + 0.5) * dx, rho0 * dx * dx, rho, Body::Workpiece);
        p.p.back() = p0;
      }
    for (double yl : {10.5, 11.5, 13.5})  // two layers next to the block, one 4 dx (> 2h) above its top row
      for (int i = 0; i < 20; ++i) p.add((i + 0.5) * dx, yl * dx, rho0 * dx * dx, rho0, Body::Tool);
    p.add(10 * dx, 30 * dx, rho0 * dx * dx, rho0, Body::Tool);
    for (std::size_t k = 0; k < p.size(); ++k)
      if (p.body[k] == static_cast<std::uint8_t>(Body::Tool)) p.p[k] = 123.0, p.sxx[k] = 7.0;  // overwritten
    grid = NeighbourGrid(-5 * dx, 25 * dx, -5 * dx, 35 * dx, 2.0 * h);
    grid.build(p.x, p.y);
    const auto& B = p.body;
    nl.build(grid, p.x.data(), p.y.data(), p.size(), 2.0 * h,
             [&B](std::size_t i, std::size_t j) { return B[i] == 2 && B[j] == 2; });
    c.assign(p.size(), 0), vol = c, sexx = c, seyy = c;
  }
  void apply(double ax, double ay) {
    const ParticleStateContext ctx{p, nl, KernelType::CubicSpline, h, K, rho0,
                                   c.data(), vol.data(), sexx.data(), seyy.data()};
    extrapolate_wall_state(ctx, [ax, ay](std::size_t, double& x, double& y) { x = ax, y = ay; }, kFirstWall, p.size() - kFirstWall);
  }
  static constexpr std::size_t kFirstWall = 200;  // the tool particles follow the 20 x 10 block
};

TEST(WallState, UniformPressureBlockGivesTheNeighbourAverage) {
  const double p0 = 2.5e9;
  Scene s(p0, 2700 * (1 + p0 / 7e10));
  s.apply(0.0, 0.0);
  int n_near = 0;
  for (std::size_t i = 200; i < 260; ++i) {
    const double y_wall = s.p.y[i];
    if (y_wall - 10 * s.dx < 2.0 * s.h) {  // has workpiece neighbours within the support
      ++n_near;
      EXPECT_NEAR(s.p.p[i], p0, 1e-12 * p0) << i;
      EXPECT_NEAR(s.p.rho[i], s.rho0 * (1 + p0 / s.K), 1e-12 * s.rho0);  // EOS inverse
      EXPECT_EQ(s.p.sxx[i], 0.0);                                         // S = 0
      EXPECT_NEAR(s.c[i], std::sqrt(s.K / s.p.rho[i]), 1e-12 * s.c[i]);
      EXPECT_NEAR(s.sexx[i], -p0, 1e-12 * p0);
    } else {
      EXPECT_EQ(s.p.p[i], 0.0) << i;  // outside every workpiece support: no neighbour
    }
  }
  EXPECT_EQ(n_near, 40);  // the two layers within 2h of the block
  EXPECT_EQ(s.p.p[260], 0.0);  // the far particle: p = 0, rho = rho0
  EXPECT_EQ(s.p.rho[260], s.rho0);
}

TEST(WallState, AccelerationTermAndNoAdhesion) {
  // a wall accelerating away from the block (+y) unloads it: p_w = p0 - a . sum rho r W / sum W,
  // with r = x_w - x_f pointing +y: the term lowers p_w by rho a <r_y>
  const double p0 = 1e6, a = 1e7;  // [Pa], [m/s^2] (large, to see the term)
  Scene s(p0, 2700);
  s.apply(0.0, a);
  const std::size_t i = 210;  // first tool layer, middle
  double sw = 0, sr = 0;
  for (std::size_t j = 0; j < 200; ++j) {
    const double dx = s.p.x[i] - s.p.x[j], dy = s.p.y[i] - s.p.y[j], r = std::hypot(dx, dy);
    if (r < 2 * s.h) {
      const double w = kernel_W(KernelType::CubicSpline, s.h, r);
      sw += w, sr += 2700 * dy * w;
    }
  }
  const double expect = std::max(0.0, p0 - a * sr / sw);
  EXPECT_NEAR(s.p.p[i], expect, 1e-12 * p0);
  EXPECT_GT(p0 - a * sr / sw, 0.0);
  // a negative block pressure (tension) is not passed on: p_w = 0 (no adhesion)
  Scene t(-5e8, 2700);
  t.apply(0.0, 0.0);
  EXPECT_EQ(t.p.p[i], 0.0);
  EXPECT_EQ(t.p.rho[i], 2700.0);
  EXPECT_DOUBLE_EQ(extrapolated_wall_pressure(1.0, 0.0, 0, 0, 0, 0), 0.0);
}

}  // namespace

// The half-list pair loop keeps each pair in one row only, so the solver gives a wall-state rule the full
// rows of the tool particles (NeighbourList::build_full_rows). Without them the rule saw no workpiece
// neighbour and set p = 0 on every tool particle (the defect found in session 2026-12-17 evening).
TEST(WallState, FullRowsFromTheHalfListHoldEveryNeighbour) {
  Scene s(1e6, 2700);
  const auto& B = s.p.body;
  NeighbourList half, rows;
  half.build(s.grid, s.p.x.data(), s.p.y.data(), s.p.size(), 2.0 * s.h,
             [&B](std::size_t i, std::size_t j) { return j < i || (B[i] == 2 && B[j] == 2); });
  rows.build_full_rows(half, [&B](std::size_t i) { return B[i] == 2; });
  ASSERT_EQ(rows.size(), s.p.size());
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    if (B[i] != 2) {
      EXPECT_EQ(rows.count(i), 0u) << i;
      continue;
    }
    std::vector<std::uint32_t> a(s.nl.list(i), s.nl.list(i) + s.nl.count(i));
    std::vector<std::uint32_t> b(rows.list(i), rows.list(i) + rows.count(i));
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b) << "tool particle " << i;
  }
}

TEST(WallState, SolverGivesTheRuleEveryNeighbourWithEveryPairList) {
  // a workpiece block compressed uniformly (p0 from the EOS) under three static SPH-tool layers: after one
  // step the tool particles next to the block carry about p0, with the half and cluster lists as with the gather
  const double dx = 1e-5, rho0 = 2700, E = 73e9, nu = 0.33, K = E / (3 * (1 - 2 * nu));
  const double p0 = 1e8, rho = rho0 * (1 + p0 / K);
  std::vector<double> near_half, near_full, near_cluster;
  for (const PairList pl : {PairList::Half, PairList::Full, PairList::Cluster}) {
    SolverConfig cfg;
    cfg.pair_list = pl;
    cfg.dt_override = 1e-10;
    Solver solver(cfg, ElasticPlastic{E, nu, rho0, 440e6}, dx, -10 * dx, 30 * dx, -10 * dx, 30 * dx);
    Particles& p = solver.particles();
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 20; ++i) p.add((i + 0.5) * dx, (j + 0.5) * dx, rho0 * dx * dx, rho, Body::Workpiece);
    std::vector<double> X, Y;
    for (double yl : {10.5, 11.5, 12.5})
      for (int i = 0; i < 20; ++i) X.push_back((i + 0.5) * dx), Y.push_back(yl * dx);
    SphTool tool(X, Y, RigidMotion::translation(0.0, 0.0, 0.0), rho0 * dx * dx, rho0, dx, cfg.h_over_dx * dx, p);
    tool.set_wall_state(ToolWallState::Extrapolated);
    solver.add_tool(&tool);
    solver.initialize();
    solver.step();
    auto& out = pl == PairList::Half ? near_half : pl == PairList::Full ? near_full : near_cluster;
    for (std::size_t k = 0; k < 20; ++k) out.push_back(p.p[tool.first_index() + k]);  // the layer next to the block
  }
  ASSERT_EQ(near_half.size(), near_full.size());
  ASSERT_EQ(near_cluster.size(), near_full.size());
  for (std::size_t k = 0; k < near_half.size(); ++k) {
    EXPECT_GT(near_half[k], 0.5 * p0) << k;  // about p0 (the block's edge is unloading); 0 = rule blind
    // the same sums in another order: equal to round-off (1e-12 relative is 10^4 ulp)
    EXPECT_NEAR(near_half[k], near_full[k], 1e-12 * p0) << k;
    EXPECT_NEAR(near_cluster[k], near_full[k], 1e-12 * p0) << k;
  }
}

// 3D with periodic z (issue 33): the extrapolated wall state takes the minimum image of dz, as the list that
// found the neighbours does. A workpiece block 20 x 10 particles in-plane and 10 layers in z (the period,
// the narrowest a grid of 3 dx cells takes) under a pressure linear in y, with the 3 tool layers above it in
// every z layer: each tool particle's pressure is the same in every z layer, equal to that of the middle
// layers (whose supports do not cross the seam), to round-off: 1e-12 relative (sums of ~100 terms in
// another order). Checked: with dz taken as it is (no minimum image) the layers within 2h of the seam see
// fewer neighbours and differ from the middle by up to 2.2e-4 relative (4e5 Pa: 4e8 x the tolerance).
TEST(WallState, PeriodicZTakesTheMinimumImage) {
  const double dx = 1e-5, h = 1.5e-5, rho0 = 2700, K = 7e10, p0 = 1e9;
  const int nz = 10;
  const double lz = nz * dx;
  Particles p;
  for (int k = 0; k < nz; ++k) {
    const double z = -0.5 * lz + (k + 0.5) * dx;
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 20; ++i) {
        p.add((i + 0.5) * dx, (j + 0.5) * dx, z, rho0 * dx * dx * dx, rho0, Body::Workpiece);
        p.p.back() = p0 * (1.0 + (j + 0.5) / 10.0);
      }
  }
  const std::size_t first = p.size();
  for (int k = 0; k < nz; ++k)
    for (double yl : {10.5, 11.5, 12.5})
      for (int i = 0; i < 20; ++i)
        p.add((i + 0.5) * dx, yl * dx, -0.5 * lz + (k + 0.5) * dx, rho0 * dx * dx * dx, rho0, Body::Tool);
  NeighbourGrid grid(-5 * dx, 25 * dx, -5 * dx, 20 * dx, -0.5 * lz, 0.5 * lz, 2.0 * h, /*periodic_z=*/true);
  ASSERT_EQ(grid.period_z(), lz);
  grid.build(p.x, p.y, p.z);
  const auto& B = p.body;
  NeighbourList nl;
  nl.build(grid, p.x.data(), p.y.data(), p.z.data(), p.size(), 2.0 * h,
           [&B](std::size_t i, std::size_t j) { return B[i] == 2 && B[j] == 2; });
  std::vector<double> c(p.size()), vol(p.size()), sexx(p.size()), seyy(p.size()), sezz(p.size());
  const ParticleStateContext ctx{p, nl, KernelType::CubicSpline, h, K, rho0, c.data(), vol.data(),
                                 sexx.data(), seyy.data(), sezz.data(), lz};
  extrapolate_wall_state(ctx, [](std::size_t, double& x, double& y) { x = y = 0.0; }, first, p.size() - first);
  const std::size_t per_layer = 60, middle = first + 4 * per_layer;  // layer 4: |dz| < 2h stays inside
  int loaded = 0;
  for (std::size_t q = 0; q < per_layer; ++q) {
    const double ref = p.p[middle + q];
    if (ref > 0.0) ++loaded;
    for (int k = 0; k < nz; ++k)
      EXPECT_NEAR(p.p[first + k * per_layer + q], ref, 1e-12 * p0) << "layer " << k << ", particle " << q;
  }
  EXPECT_EQ(loaded, 40);  // the two tool layers within 2h of the block's top
}
