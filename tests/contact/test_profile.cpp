// Tool profile polygon: geometric invariants, rounded edge, input validation, lattice fill.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include "contact/distance2d.hpp"
#include "contact/polygon.hpp"
#include "contact/tool_profile.hpp"

using namespace cc::contact;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Runs f, expects std::invalid_argument whose message contains `field`.
void expect_invalid(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming '" << field << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
        << "message '" << e.what() << "' does not name '" << field << "'";
  }
}

ToolProfileParams params(double rake, double clearance, double r) {
  ToolProfileParams p;
  p.rake_deg = rake;
  p.clearance_deg = clearance;
  p.edge_radius = r;
  p.rake_length = 4e-4;
  p.flank_length = 3e-4;
  return p;
}

// Invariants every valid profile must satisfy.
void check_invariants(const ToolProfile& t) {
  const Polygon2& poly = t.polygon();
  const double L = t.size();
  EXPECT_GT(poly.area(), 0.0);  // CCW
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec2 n = poly.edge_normal(k);
    const Vec2 e = poly.edge_vector(k);
    // unit and perpendicular to the edge: 1e-15 = a few ulps of values of order 1
    EXPECT_NEAR(norm(n), 1.0, 1e-15);
    EXPECT_NEAR(dot(n, e) / poly.edge_length(k), 0.0, 1e-15);
    // outward: a point 1e-6 L off the edge midpoint along +n is outside, along -n inside
    // (1e-6 L is far above round-off and well inside the feature size of every edge)
    const Vec2 mid = poly.edge_start(k) + 0.5 * e;
    EXPECT_GT(signed_distance(poly, mid + (1e-6 * L) * n).distance, 0.0) << "edge " << k;
    EXPECT_LT(signed_distance(poly, mid - (1e-6 * L) * n).distance, 0.0) << "edge " << k;
    // pseudo-normal = normalize(n_{k-1} + n_k), unit, bisecting the two normals (1e-15: round-off)
    const Vec2 vn = poly.vertex_normal(k);
    const Vec2 s = poly.edge_normal(poly.prev(k)) + n;
    EXPECT_NEAR(norm(vn), 1.0, 1e-15);
    EXPECT_NEAR(cross(vn, s), 0.0, 1e-15);
    EXPECT_GT(dot(vn, s), 0.0);
    EXPECT_NEAR(dot(vn, n), dot(vn, poly.edge_normal(poly.prev(k))), 1e-15);
  }
  // rake face data agree with the rake edge (1e-15: round-off of sin/cos)
  const Vec2 re = poly.edge_vector(t.rake_edge());
  EXPECT_NEAR(cross(t.rake_direction(), re), 0.0, 1e-15 * norm(re));
  EXPECT_GT(dot(t.rake_direction(), re), 0.0);
  EXPECT_NEAR(t.rake_normal().x, poly.edge_normal(t.rake_edge()).x, 1e-15);
  EXPECT_NEAR(t.rake_normal().y, poly.edge_normal(t.rake_edge()).y, 1e-15);
  EXPECT_NEAR(t.flank_normal().x, poly.edge_normal(t.flank_edge()).x, 1e-15);
  EXPECT_NEAR(t.flank_normal().y, poly.edge_normal(t.flank_edge()).y, 1e-15);
}

}  // namespace

TEST(ToolProfile, SharpDefaultGeometry) {
  const ToolProfile t(params(17.5, 7.0, 0.0));
  ASSERT_EQ(t.edge_count(), 4u);  // flank, rake, top, back
  check_invariants(t);
  const Vec2 tip = t.vertices()[1];
  EXPECT_EQ(tip.x, 0.0);
  EXPECT_EQ(tip.y, 0.0);
  // wedge angle = angle between the faces at the tip = 90 - 17.5 - 7 = 65.5 deg (1e-12 deg: acos
  // round-off near 65 deg is ~1e-14 rad)
  EXPECT_DOUBLE_EQ(t.wedge_angle_deg(), 65.5);
  const double wedge = std::acos(dot(t.rake_direction(), t.flank_direction())) / kDeg;
  EXPECT_NEAR(wedge, 65.5, 1e-12);
  // faces per the definition: rake end at 4e-4 (-sin a, cos a), flank end at 3e-4 (-cos g, sin g)
  EXPECT_NEAR(t.vertices()[2].x, -4e-4 * std::sin(17.5 * kDeg), 1e-19);
  EXPECT_NEAR(t.vertices()[2].y, 4e-4 * std::cos(17.5 * kDeg), 1e-19);
  EXPECT_NEAR(t.vertices()[0].x, -3e-4 * std::cos(7.0 * kDeg), 1e-19);
  EXPECT_NEAR(t.vertices()[0].y, 3e-4 * std::sin(7.0 * kDeg), 1e-19);
  // hand-computed shoelace area of the quadrilateral F, O, R, T (relative 1e-12: round-off)
  const Vec2 F = t.vertices()[0], R = t.vertices()[2], T = t.vertices()[3];
  const double area = 0.5 * (cross(R, T) + cross(T, F));  // terms with O = (0,0) vanish
  EXPECT_NEAR(t.polygon().area(), area, 1e-12 * area);
  EXPECT_EQ(t.bbox_min().y, 0.0);  // the sharp tip is the lowest point
  EXPECT_EQ(t.top_edge(), 2);
}

TEST(ToolProfile, NegativeRakeAndTriangleClosure) {
  check_invariants(ToolProfile(params(-20.0, 10.0, 0.0)));
  // rake end behind the flank end: no top edge, a single back edge closes the triangle
  ToolProfileParams p = params(50.0, 5.0, 0.0);
  p.rake_length = 4e-4;
  p.flank_length = 1e-4;
  const ToolProfile t(p);
  EXPECT_EQ(t.edge_count(), 3u);
  EXPECT_EQ(t.top_edge(), -1);
  check_invariants(t);
}

TEST(ToolProfile, RoundedEdge) {
  const double r = 2e-5;
  const ToolProfile sharp(params(17.5, 7.0, 0.0));
  const ToolProfile t(params(17.5, 7.0, r));
  check_invariants(t);
  const double beta = 65.5 * kDeg;
  const std::size_t nseg = t.arc_segments();
  // sweep pi - beta = 114.5 deg in segments of at most 10 deg -> 12 segments
  EXPECT_EQ(nseg, 12u);
  // arc vertices 1..nseg+1 lie on the circle of radius r about the centre (1e-15 relative)
  const Vec2 c = t.edge_centre();
  EXPECT_NEAR(norm(c), r / std::sin(0.5 * beta), 1e-18);
  for (std::size_t j = 1; j <= nseg + 1; ++j)
    EXPECT_NEAR(norm(t.vertices()[j] - c), r, 1e-15 * r) << "arc vertex " << j;
  // the arc is tangent to both faces: centre - tangent point is along the face normal
  const Vec2 pf = t.vertices()[1], pr = t.vertices()[nseg + 1];
  EXPECT_NEAR(cross(c - pf, t.flank_normal()), 0.0, 1e-15 * r);
  EXPECT_NEAR(cross(c - pr, t.rake_normal()), 0.0, 1e-15 * r);
  // each arc segment spans at most 10 deg (+ round-off)
  for (std::size_t j = 1; j <= nseg; ++j) {
    const double ang = std::acos(dot(normalized(t.vertices()[j] - c), normalized(t.vertices()[j + 1] - c)));
    EXPECT_LE(ang, 10.0 * kDeg + 1e-12);
  }
  // area removed by the discretised rounding, by hand: kite r^2 cot(beta/2) minus the inscribed
  // polygonal sector n r^2 sin(theta)/2, theta = (pi - beta)/n (1e-9 relative: differences of
  // areas of order 1e-7 m^2 computed to ~1e-20)
  const double theta = (std::numbers::pi - beta) / static_cast<double>(nseg);
  const double removed = r * r / std::tan(0.5 * beta) - 0.5 * static_cast<double>(nseg) * r * r * std::sin(theta);
  EXPECT_NEAR(sharp.polygon().area() - t.polygon().area(), removed, 1e-9 * removed);
  // the sharp-tip reference stays at the origin, so the rounded edge lies above y = 0
  EXPECT_GT(t.bbox_min().y, 0.0);
  EXPECT_GE(t.bbox_min().y, c.y - r - 1e-18);
}

TEST(ToolProfile, InvalidInputsNameTheField) {
  expect_invalid([] { ToolProfile t(params(90.0, 7.0, 0.0)); }, "rake_deg");
  expect_invalid([] { ToolProfile t(params(-45.0, 7.0, 0.0)); }, "rake_deg");
  expect_invalid([] { ToolProfile t(params(10.0, 0.0, 0.0)); }, "clearance_deg");
  expect_invalid([] { ToolProfile t(params(10.0, 46.0, 0.0)); }, "clearance_deg");
  expect_invalid([] { ToolProfile t(params(59.0, 27.0, 0.0)); }, "wedge");
  expect_invalid([] { ToolProfile t(params(10.0, 7.0, -1e-6)); }, "edge_radius");
  expect_invalid([] { ToolProfile t(params(10.0, 7.0, 1e-3)); }, "edge_radius");
  expect_invalid([] { ToolProfile t(params(10.0, 7.0, std::nan(""))); }, "edge_radius");
  expect_invalid([] {
    ToolProfileParams p = params(10.0, 7.0, 0.0);
    p.rake_length = 0.0;
    ToolProfile t(p);
  }, "rake_length");
  expect_invalid([] {
    ToolProfileParams p = params(10.0, 7.0, 0.0);
    p.flank_length = -1.0;
    ToolProfile t(p);
  }, "flank_length");
  expect_invalid([] {
    ToolProfileParams p = params(10.0, 7.0, 1e-5);
    p.arc_max_angle_deg = 0.0;
    ToolProfile t(p);
  }, "arc_max_angle_deg");
  // valid limits just inside the ranges construct fine
  EXPECT_NO_THROW(ToolProfile(params(59.0, 1.0, 0.0)));
  EXPECT_NO_THROW(ToolProfile(params(-44.0, 29.0, 0.0)));
}

TEST(Polygon2, RejectsClockwiseAndDegenerate) {
  expect_invalid([] { Polygon2 p({{0, 0}, {0, 1}, {1, 1}, {1, 0}}); }, "counter-clockwise");
  expect_invalid([] { Polygon2 p({{0, 0}, {1, 0}}); }, "at least 3");
  expect_invalid([] { Polygon2 p({{0, 0}, {1, 0}, {1, 0}, {0, 1}}); }, "zero length");
}
