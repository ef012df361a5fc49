// Rotating SPH tool kinematics (docs/numerics.md §5.2; rotational scene): RigidMotion::rotation driven through
// SphTool::move_to for 10^6 steps at the scene's omega dt (omega = 1989 rad/s, dt = 2e-9 s, about
// 4 rad in all). Positions are computed from the reference configuration with the exact pose at each
// time (rigid_motion.hpp), so the radius |x - O| and the velocity omega x r must hold to round-off at
// every step, with no accumulated drift. No solver is needed: only the tool's own particles move.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "sph/particles.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/sph_tool.hpp"

using cc::sph::Body;
using cc::sph::Particles;
using cc::sph::RigidMotion;
using cc::sph::SphTool;

namespace {

constexpr double kOmega = 1989.0;  // [rad/s], rotational scene
constexpr double kDt = 2e-9;       // [s]
constexpr long kSteps = 1000000;
constexpr double kCx = 1.3e-3, kCy = -4.7e-3;  // rotation centre O [m], off the origin on purpose

struct Worst {
  double radius = 0, velocity = 0, position = 0;
};

// A few tool particles around a 5 mm tip radius (the tip region of the rotational scene) plus one
// near the centre; the same 1989 rad/s ramped over `ramp` seconds.
Worst spin(double ramp) {
  const std::vector<double> X = {kCx + 5e-3, kCx + 4.99e-3, kCx - 3.1e-3, kCx + 2e-5, kCx + 3.0e-3};
  const std::vector<double> Y = {kCy + 0.0, kCy + 1e-5, kCy + 3.9e-3, kCy - 1e-5, kCy - 4.0e-3};
  Particles p;
  p.add(0.0, 0.0, 1e-6, 2700.0, Body::Workpiece);  // a non-tool particle first: the tool is not at index 0
  const double dx = 1e-5;
  SphTool tool(X, Y, RigidMotion::rotation(kCx, kCy, kOmega, ramp), 2700.0 * dx * dx, 2700.0, dx, 1.5 * dx, p);
  const std::size_t first = tool.first_index();
  std::vector<double> r0(X.size()), a0(X.size());
  for (std::size_t k = 0; k < X.size(); ++k) {
    r0[k] = std::hypot(X[k] - kCx, Y[k] - kCy);
    a0[k] = std::atan2(Y[k] - kCy, X[k] - kCx);
  }
  Worst w;
  for (long n = 1; n <= kSteps; ++n) {
    const double t = static_cast<double>(n) * kDt;
    tool.move_to(t, p);
    // independent reference: omega(t) = omega s(t), s = (1 - cos(pi t/ramp))/2 on the ramp, then 1;
    // theta(t) = omega int_0^t s = omega (t/2 - ramp/(2 pi) sin(pi t/ramp)) on the ramp, omega (t - ramp/2) after.
    double s = 1.0, theta = kOmega * (t - 0.5 * ramp);
    if (t < ramp) {
      s = 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp));
      theta = kOmega * (0.5 * t - ramp / (2.0 * std::numbers::pi) * std::sin(std::numbers::pi * t / ramp));
    }
    for (std::size_t k = 0; k < X.size(); ++k) {
      const std::size_t i = first + k;
      const double rx = p.x[i] - kCx, ry = p.y[i] - kCy;
      w.radius = std::max(w.radius, std::abs(std::hypot(rx, ry) - r0[k]) / r0[k]);
      // omega x r = omega s (-r_y, r_x)
      const double wx = -kOmega * s * ry, wy = kOmega * s * rx;
      w.velocity = std::max(w.velocity, std::hypot(p.vx[i] - wx, p.vy[i] - wy) / (kOmega * r0[k]));
      if (n % 1000 == 0) {  // exact pose, checked every 1000 steps (the trig of the reference is the cost)
        const double ex = kCx + r0[k] * std::cos(a0[k] + theta), ey = kCy + r0[k] * std::sin(a0[k] + theta);
        w.position = std::max(w.position, std::hypot(p.x[i] - ex, p.y[i] - ey) / r0[k]);
      }
    }
  }
  EXPECT_EQ(p.x[0], 0.0);  // the workpiece particle is untouched
  EXPECT_EQ(p.vx[0], 0.0);
  return w;
}

}  // namespace

// Relative tolerance 1e-12: each step rotates the reference point afresh (cos, sin of an angle of at
// most ~4 rad: error ~1e-16 each), so the radius and the velocity carry a few ulps and nothing grows
// with the step count; an incremental update x += v dt would drift by (omega dt)^2/2 ~ 8e-12 per step
// in the radius. The position against the independently computed exact pose is held to the same 1e-12
// (the angle itself is known only to ~4 rad x 1e-16, so ~1e-15 relative). Measured: 4e-14, from the
// particle 2e-5 m from O, whose coordinates (~5e-3 m) carry ulps of ~1e-18 m = 4e-14 of its radius.
TEST(ToolRotation, RadiusAndVelocityExactOverMillionSteps) {
  for (double ramp : {0.0, 2e-4}) {
    const Worst w = spin(ramp);
    std::printf("ramp %.0e s: worst rel. radius error %.3g, velocity error %.3g (rel. omega r), "
                "position error %.3g (rel. r) over %ld steps (omega dt = %.3g, total angle %.3f rad)\n",
                ramp, w.radius, w.velocity, w.position, kSteps, kOmega * kDt,
                kOmega * (kSteps * kDt - 0.5 * ramp));
    EXPECT_LT(w.radius, 1e-12);
    EXPECT_LT(w.velocity, 1e-12);
    EXPECT_LT(w.position, 1e-12);
  }
}
