// Exact 2D signed distance (hand-computed cases) and the FCL proximity path against it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <cstdio>
#include <algorithm>

#include "contact/distance2d.hpp"
#include "contact/fcl_mesh.hpp"
#include "contact/polygon.hpp"
#include "contact/tool_profile.hpp"

using namespace cc::contact;

namespace {

const Polygon2& unit_square() {
  static const Polygon2 sq({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  return sq;
}

ToolProfile tool(double r) {
  ToolProfileParams p;
  p.rake_deg = 17.5;
  p.clearance_deg = 7.0;
  p.edge_radius = r;
  p.rake_length = 4e-4;
  p.flank_length = 3e-4;
  return ToolProfile(p);
}

}  // namespace

// Hand-computed cases on the unit square: values are exact in binary or sqrt(2), so 1e-15.
TEST(SignedDistance2D, UnitSquareByHand) {
  const Polygon2& sq = unit_square();
  SignedDistance s = signed_distance(sq, {0.5, 0.25});
  EXPECT_NEAR(s.distance, -0.25, 1e-15);
  EXPECT_EQ(s.edge, 0u);
  EXPECT_NEAR(s.nearest.x, 0.5, 1e-15);
  EXPECT_NEAR(s.nearest.y, 0.0, 1e-15);
  EXPECT_FALSE(s.at_vertex);

  s = signed_distance(sq, {0.5, -0.5});
  EXPECT_NEAR(s.distance, 0.5, 1e-15);
  EXPECT_EQ(s.normal.y, -1.0);

  s = signed_distance(sq, {1.25, 0.5});  // right of edge 1
  EXPECT_NEAR(s.distance, 0.25, 1e-15);
  EXPECT_EQ(s.edge, 1u);

  s = signed_distance(sq, {2.0, 2.0});  // corner region of vertex 2: pseudo-normal (1,1)/sqrt2
  EXPECT_NEAR(s.distance, std::sqrt(2.0), 1e-15);
  EXPECT_TRUE(s.at_vertex);
  EXPECT_NEAR(s.normal.x, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(s.normal.y, std::sqrt(0.5), 1e-15);

  s = signed_distance(sq, {-1.0, -1.0});  // vertex 0
  EXPECT_NEAR(s.distance, std::sqrt(2.0), 1e-15);
  EXPECT_TRUE(s.at_vertex);

  s = signed_distance(sq, {0.5, 0.5});  // centre: depth 0.5 to every edge, first edge wins
  EXPECT_NEAR(s.distance, -0.5, 1e-15);
  EXPECT_EQ(s.edge, 0u);
}

// A concave corner: an inside point whose nearest point is the reflex vertex (1,1) of an L.
TEST(SignedDistance2D, ConcaveCornerUsesPseudoNormal) {
  const Polygon2 L({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  SignedDistance s = signed_distance(L, {0.8, 0.8});
  EXPECT_NEAR(s.distance, -std::sqrt(0.08), 1e-15);  // |(0.2, 0.2)|, inside
  EXPECT_TRUE(s.at_vertex);
  EXPECT_NEAR(s.nearest.x, 1.0, 1e-15);
  EXPECT_NEAR(s.nearest.y, 1.0, 1e-15);
  s = signed_distance(L, {1.5, 1.5});  // outside, in the notch: distance 0.5 to two edges
  EXPECT_NEAR(s.distance, 0.5, 1e-15);
}

// At the sharp tip (wedge 65.5 deg, normals more than 90 deg apart) a point whose nearest point is
// the tip but which lies on the inner side of the flank face's plane: the flank normal would give
// the wrong sign, the pseudo-normal gives +d (docs/numerics.md §6.4 item 4).
TEST(SignedDistance2D, SharpTipSignFromPseudoNormal) {
  const ToolProfile t = tool(0.0);
  const Vec2 nr = t.rake_normal(), nf = t.flank_normal();
  // direction 1 deg from the rake normal towards the flank normal: inside the tip's normal cone
  const double a = std::numbers::pi / 180.0;
  const Vec2 dir = normalized(rotate(nr, std::cos(-a), std::sin(-a)));
  ASSERT_GT(cross(dir, nr), 0.0);  // rotated towards nf (clockwise)
  const Vec2 q = 1e-5 * dir;
  ASSERT_LT(dot(nf, q), 0.0);  // the flank-face normal alone would call this point inside
  const SignedDistance s = signed_distance(t.polygon(), q);
  EXPECT_TRUE(s.at_vertex);
  EXPECT_NEAR(s.distance, 1e-5, 1e-20);
  EXPECT_EQ(s.nearest.x, 0.0);
  EXPECT_EQ(s.nearest.y, 0.0);
}

namespace {

// >= 10 000 random points around a rotated, translated tool: FCL vs the exact oracle.
void compare_fcl_with_oracle(double edge_radius, unsigned seed) {
  const ToolProfile t = tool(edge_radius);
  const Polygon2& poly = t.polygon();
  const double L = t.size();
  FclProfileMesh mesh(poly);
  const Pose2 pose = Pose2::make(30.0 * std::numbers::pi / 180.0, Vec2{1.3e-3, -0.4e-3});
  mesh.set_pose(pose);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec2 lo = poly.bbox_min(), hi = poly.bbox_max();
  const Vec2 span = hi - lo;
  int n = 0, sign_mismatch = 0, edge_mismatch = 0, inside = 0, near_vertex = 0;
  double max_err = 0.0;
  for (int i = 0; i < 12000; ++i) {
    Vec2 q;
    if (i % 2 == 0) {  // uniform in the bbox inflated by 20 %
      q = {lo.x - 0.2 * span.x + 1.4 * span.x * u01(rng), lo.y - 0.2 * span.y + 1.4 * span.y * u01(rng)};
    } else {  // close to the boundary: a random boundary point plus an offset up to 1e-3 L,
              // half of them on the tip region (edge radius arc or sharp tip)
      const std::size_t k = (i % 4 == 1) ? static_cast<std::size_t>(u01(rng) * poly.size()) % poly.size()
                                         : std::min<std::size_t>(t.rake_edge(), static_cast<std::size_t>(u01(rng) * (t.rake_edge() + 1)));
      const Vec2 b = poly.edge_start(k) + u01(rng) * poly.edge_vector(k);
      const double ang = 2.0 * std::numbers::pi * u01(rng);
      q = b + (1e-3 * L * u01(rng)) * Vec2{std::cos(ang), std::sin(ang)};
    }
    const Vec2 w = pose.to_world(q);
    const SignedDistance ex = signed_distance(poly, pose.to_local(w));
    const SignedDistance fc = mesh.query(w);
    ++n;
    if (ex.distance < 0) ++inside;
    if (ex.at_vertex) ++near_vertex;
    if ((ex.distance < 0) != (fc.distance < 0)) ++sign_mismatch;
    max_err = std::max(max_err, std::abs(fc.distance - ex.distance));
    // the edge may differ only at a vertex tie, where both nearest points coincide
    if (fc.edge != ex.edge && !(ex.at_vertex && fc.at_vertex && norm(fc.nearest - ex.nearest) < 1e-12 * L))
      ++edge_mismatch;
  }
  ::testing::Test::RecordProperty("max_abs_error_over_L", std::to_string(max_err / L));
  std::printf("r = %g: %d points (%d inside, %d nearest at a vertex), max |d_fcl - d_2d| = %.3g L, "
              "fallbacks %ld\n", edge_radius, n, inside, near_vertex, max_err / L, mesh.fallbacks());
  EXPECT_GE(n, 10000);
  EXPECT_GT(inside, 1000);      // both sides are exercised
  EXPECT_GT(near_vertex, 100);  // vertex regions are exercised
  EXPECT_EQ(sign_mismatch, 0);
  EXPECT_EQ(edge_mismatch, 0);
  // 1e-12 L: FCL's point-triangle distance is exact to round-off (docs/numerics.md §6.4 item 3)
  EXPECT_LT(max_err, 1e-12 * L);
  // a point probe never overlaps the mesh, so no query should need the fallback here
  EXPECT_EQ(mesh.fallbacks(), 0);
}

}  // namespace

TEST(FclProfileMesh, MatchesOracleSharpTool) { compare_fcl_with_oracle(0.0, 12345u); }
TEST(FclProfileMesh, MatchesOracleRoundedTool) { compare_fcl_with_oracle(2e-5, 777u); }

TEST(FclProfileMesh, SelfTestPasses) {
  const ToolProfile t = tool(2e-5);
  FclProfileMesh mesh(t.polygon());  // the constructor runs the self-test
  mesh.set_pose(Pose2::make(-1.1, Vec2{-2e-3, 5e-4}));
  EXPECT_NO_THROW(mesh.self_test());
  EXPECT_EQ(mesh.triangle_count(), 2 * t.edge_count());
}

// The guard: each corrupted raw FCL answer must be replaced by the exact answer and counted.
TEST(FclProfileMesh, GuardCatchesCorruptedResults) {
  const ToolProfile t = tool(0.0);
  const Polygon2& poly = t.polygon();
  FclProfileMesh mesh(poly);
  const Pose2 pose = Pose2::make(0.5, Vec2{1e-3, 2e-4});
  mesh.set_pose(pose);
  const Vec2 q = poly.edge_start(1) + 0.4 * poly.edge_vector(1) + 3e-6 * poly.edge_normal(1);
  const Vec2 w = pose.to_world(q);
  const FclRawResult good = mesh.raw_query(w);
  const SignedDistance exact = signed_distance(poly, q);

  // an uncorrupted answer passes without a fallback
  SignedDistance s = mesh.resolve(q, good);
  EXPECT_FALSE(s.fallback);
  EXPECT_EQ(mesh.fallbacks(), 0);

  auto expect_caught = [&](FclRawResult bad, const char* what) {
    const long before = mesh.fallbacks();
    const SignedDistance r = mesh.resolve(q, bad);
    EXPECT_TRUE(r.fallback) << what;
    EXPECT_EQ(mesh.fallbacks(), before + 1) << what;
    EXPECT_EQ(r.distance, exact.distance) << what;  // the exact routine answered: bitwise equal
    EXPECT_EQ(r.edge, exact.edge) << what;
  };
  FclRawResult b = good;
  b.min_distance = std::numeric_limits<double>::quiet_NaN();
  expect_caught(b, "NaN distance");
  b = good;
  b.min_distance = 6.9e-310 - 1e-300;  // negative garbage
  expect_caught(b, "negative distance");
  b = good;
  b.triangle = static_cast<long>(mesh.triangle_count());
  expect_caught(b, "triangle out of range");
  b = good;
  b.nearest = pose.to_world(good.nearest);  // as if FCL had answered in world coordinates
  expect_caught(b, "world-frame nearest point");
  b = good;
  b.min_distance += 1e-6;  // distance inconsistent with the nearest point
  expect_caught(b, "inconsistent distance");
  b = good;
  b.triangle = 2 * 3;  // names the back edge although the point is on the rake edge
  expect_caught(b, "wrong edge");
  // self-consistent but not the nearest feature: the far end of the back edge, with its true
  // distance. The bound d <= min |q - extreme vertex| catches it.
  b = good;
  b.triangle = 2 * 3;
  b.nearest = poly.edge_start(3);
  b.min_distance = norm(q - b.nearest) - mesh.probe_radius();
  expect_caught(b, "non-minimal feature");
  EXPECT_EQ(mesh.fallbacks(), 7);
}

// 3D (issue 33): the prism across the tool's width. 6 000 random points at random z in [-0.9 W, 0.9 W] around
// the rotated, translated tool: FCL's 3D answer is the exact 2D signed distance of (x, y) (1e-12 L, as in 2D:
// the nearest point of a side face is at the point's own z), the sign and edge agree, FCL's nearest point
// lies at that z (else the guard would have counted a fallback: none), and a point beyond the half-width
// is refused. Checked: with the probe placed at z = 0 whatever the point's z, every off-plane query falls
// back (the guard sees the nearest point at the wrong z).
TEST(FclProfileMesh, Prism3DMatchesPlaneDistance) {
  const ToolProfile t = tool(2e-5);
  const Polygon2& poly = t.polygon();
  const double L = t.size(), W = 2.0e-3;
  FclProfileMesh mesh(poly, 0.0, W);
  EXPECT_EQ(mesh.half_width(), W);
  const Pose2 pose = Pose2::make(-20.0 * std::numbers::pi / 180.0, Vec2{0.7e-3, 0.3e-3});
  mesh.set_pose(pose);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec2 lo = poly.bbox_min(), hi = poly.bbox_max(), span = hi - lo;
  double max_err = 0.0;
  int sign_mismatch = 0, edge_mismatch = 0, inside = 0;
  for (int i = 0; i < 6000; ++i) {
    Vec2 q;
    if (i % 2 == 0) {
      q = {lo.x - 0.2 * span.x + 1.4 * span.x * u01(rng), lo.y - 0.2 * span.y + 1.4 * span.y * u01(rng)};
    } else {
      const std::size_t k = static_cast<std::size_t>(u01(rng) * poly.size()) % poly.size();
      const double ang = 2.0 * std::numbers::pi * u01(rng);
      q = poly.edge_start(k) + u01(rng) * poly.edge_vector(k) + (1e-3 * L * u01(rng)) * Vec2{std::cos(ang), std::sin(ang)};
    }
    const double z = (2.0 * u01(rng) - 1.0) * 0.9 * W;
    const Vec2 w = pose.to_world(q);
    const SignedDistance ex = signed_distance(poly, pose.to_local(w));
    const SignedDistance fc = mesh.query(w, z);
    if (ex.distance < 0) ++inside;
    if ((ex.distance < 0) != (fc.distance < 0)) ++sign_mismatch;
    if (fc.edge != ex.edge && !(ex.at_vertex && fc.at_vertex && norm(fc.nearest - ex.nearest) < 1e-12 * L))
      ++edge_mismatch;
    max_err = std::max(max_err, std::abs(fc.distance - ex.distance));
  }
  EXPECT_GT(inside, 500);
  EXPECT_EQ(sign_mismatch, 0);
  EXPECT_EQ(edge_mismatch, 0);
  EXPECT_LT(max_err, 1e-12 * L);
  EXPECT_EQ(mesh.fallbacks(), 0);
  EXPECT_THROW(mesh.query(pose.to_world(Vec2{0.0, 0.0}), 1.01 * W), std::domain_error);
  EXPECT_NO_THROW(mesh.query(pose.to_world(Vec2{0.0, 0.0}), -W));
}
