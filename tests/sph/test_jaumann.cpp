// T2, T3 and the return map (docs/numerics.md §2.5, §2.6, §7.3): single material point tests of the Jaumann
// stress rate and of the von Mises radial return, integrated outside the particle loop.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sph/material.hpp"

using namespace cc::sph;

namespace {

struct S4 { double xx, yy, xy, zz; };

S4 rate(double G, const double L[4], const S4& s) {
  const StressRate r = jaumann_rate(G, L[0], L[1], L[2], L[3], s.xx, s.yy, s.xy);
  return {r.xx, r.yy, r.xy, r.zz};
}
S4 axpy(const S4& s, double a, const S4& d) {
  return {s.xx + a * d.xx, s.yy + a * d.yy, s.xy + a * d.xy, s.zz + a * d.zz};
}

// Explicit midpoint (RK2) step for a constant velocity gradient L = {Lxx, Lxy, Lyx, Lyy}.
S4 rk2_step(double G, const double L[4], const S4& s, double dt) {
  const S4 mid = axpy(s, 0.5 * dt, rate(G, L, s));
  return axpy(s, dt, rate(G, L, mid));
}

// The solver's single-evaluation predictor-corrector (docs/numerics.md §4.2(b)): lagged rate f_prev.
S4 pc_step(double G, const double L[4], const S4& s, double dt, S4& f_prev) {
  const S4 half = axpy(s, 0.5 * dt, f_prev);
  f_prev = rate(G, L, half);
  return axpy(s, dt, f_prev);
}

constexpr double kG = 27.44e9;

}  // namespace

// Simple shear v_x = gammadot y to gamma = 2 pi against Dienes (1979): Sxx = -Syy = G(1 - cos g),
// Sxy = G sin g, Szz = 0; 1e-6 relative to G with gammadot dt = 1e-4 (docs/numerics.md §2.5), both with RK2
// and with the solver's predictor-corrector.
TEST(Jaumann, SimpleShearMatchesDienes) {
  const long n = 62832;  // gammadot dt = 2 pi / n = 1.00000e-4
  const double gd = 1.0e3, dt = 2.0 * std::numbers::pi / (gd * n);  // gammadot [1/s]
  const double L[4] = {0.0, gd, 0.0, 0.0};  // Lxy = dvx/dy
  for (int scheme = 0; scheme < 2; ++scheme) {
    S4 s{0, 0, 0, 0}, f{0, 0, 0, 0};
    double worst = 0;
    for (long k = 1; k <= n; ++k) {
      s = scheme == 0 ? rk2_step(kG, L, s, dt) : pc_step(kG, L, s, dt, f);
      const double g = gd * dt * k;
      worst = std::max({worst, std::abs(s.xx - kG * (1 - std::cos(g))), std::abs(s.yy + kG * (1 - std::cos(g))),
                        std::abs(s.xy - kG * std::sin(g)), std::abs(s.zz)});
      ASSERT_LT(std::abs(s.xx + s.yy + s.zz), 1e-9 * kG) << "deviatoric trace";
    }
    EXPECT_LT(worst / kG, 1e-6) << (scheme == 0 ? "RK2" : "predictor-corrector");
    // after gamma = 2 pi the state is back at zero (Dienes' closed orbit)
    EXPECT_LT(std::hypot(s.xx, s.xy) / kG, 1e-6);
  }
}

// Objectivity (T3): a pre-stressed point under rigid rotation L = [[0, -w], [w, 0]] keeps sigma_eq to
// < 1e-6 per revolution and its components are those of R(theta) S R(theta)^T; D = 0 so no stress is
// generated. Rotation angle per step w dt = 2.5e-4 (RK2 phase error 2 pi (2 w dt)^2/6 per turn ~ 1e-7;
// the deviator turns at twice the body rate).
TEST(Jaumann, RigidRotationIsObjective) {
  const long n = 25132;  // steps per revolution, divisible by 4
  const double w = 2.0e3, dt = 2.0 * std::numbers::pi / (w * n);
  const double L[4] = {0.0, -w, w, 0.0};
  const S4 s0{120e6, -40e6, 75e6, -80e6};
  const double seq0 = von_mises(s0.xx, s0.yy, s0.xy, s0.zz);
  S4 s = s0;
  double worst_eq = 0, worst_c = 0;
  for (long k = 1; k <= n; ++k) {
    s = rk2_step(kG, L, s, dt);
    const double th = w * dt * k, c = std::cos(th), sn = std::sin(th);
    // R S R^T with R = [[c, -s], [s, c]]
    const double exx = c * c * s0.xx - 2 * c * sn * s0.xy + sn * sn * s0.yy;
    const double eyy = sn * sn * s0.xx + 2 * c * sn * s0.xy + c * c * s0.yy;
    const double exy = c * sn * (s0.xx - s0.yy) + (c * c - sn * sn) * s0.xy;
    worst_c = std::max({worst_c, std::abs(s.xx - exx), std::abs(s.yy - eyy), std::abs(s.xy - exy),
                        std::abs(s.zz - s0.zz)});
    worst_eq = std::max(worst_eq, std::abs(von_mises(s.xx, s.yy, s.xy, s.zz) - seq0));
  }
  EXPECT_LT(worst_eq / seq0, 1e-6) << "sigma_eq drift over one revolution";
  EXPECT_LT(worst_c / seq0, 1e-6) << "components must rotate with the body";
  // a quarter turn swaps Sxx and Syy and flips Sxy: check the sign convention of W at theta = pi/2
  S4 q = s0;
  for (long k = 0; k < n / 4; ++k) q = rk2_step(kG, L, q, dt);
  EXPECT_NEAR(q.xx, s0.yy, 1e-6 * seq0);
  EXPECT_NEAR(q.yy, s0.xx, 1e-6 * seq0);
  EXPECT_NEAR(q.xy, -s0.xy, 1e-6 * seq0);
}

// Deviatoric part of the rate: pure stretching gives 2G dev(D) with Dzz = 0 (plane strain): Szz rate
// = -2G trD/3 and the trace of the rate is 0.
TEST(Jaumann, DeviatoricPlaneStrainRate) {
  const StressRate r = jaumann_rate(kG, 2.0, 0.0, 0.0, -0.5, 0, 0, 0);
  const double tr = 1.5;
  EXPECT_DOUBLE_EQ(r.xx, 2 * kG * (2.0 - tr / 3));
  EXPECT_DOUBLE_EQ(r.yy, 2 * kG * (-0.5 - tr / 3));
  EXPECT_DOUBLE_EQ(r.zz, -2 * kG * tr / 3);
  EXPECT_NEAR(r.xx + r.yy + r.zz, 0.0, 1e-6 * kG);
  const StressRate sh = jaumann_rate(kG, 0.0, 1.0, 1.0, 0.0, 0, 0, 0);  // pure shear D: Dxy = 1
  EXPECT_DOUBLE_EQ(sh.xy, 2 * kG);
}

// Radial return: the returned state lies on the yield surface (1e-12), d_eps = (seq - sy)/(3G)
// exactly, the deviator stays traceless, the direction is kept; an elastic state is untouched.
TEST(RadialReturn, LandsOnYieldSurface) {
  const double sy = 440e6;
  double sxx = 600e6, syy = -250e6, sxy = 310e6, szz = -350e6;
  const double seq = von_mises(sxx, syy, sxy, szz);
  ASSERT_GT(seq, sy);
  const double ratio_xy = sxy / sxx;
  const double d = radial_return_perfect(kG, sy, sxx, syy, sxy, szz);
  EXPECT_NEAR(von_mises(sxx, syy, sxy, szz), sy, 1e-12 * sy);
  EXPECT_NEAR(d, (seq - sy) / (3 * kG), 1e-15);
  EXPECT_NEAR(sxx + syy + szz, 0.0, 1e-12 * sy);
  EXPECT_NEAR(sxy / sxx, ratio_xy, 1e-14);
  double a = 100e6, b = -60e6, c = 50e6, z = -40e6;
  EXPECT_EQ(radial_return_perfect(kG, sy, a, b, c, z), 0.0);
  EXPECT_EQ(a, 100e6);
  EXPECT_EQ(c, 50e6);
}

// The factor 2 on Sxy^2 in ||S||: a pure shear state yields exactly at tau = sigma_y/sqrt(3)
// (von Mises), not at sigma_y/sqrt(1.5) (what the factor 1 would give).
TEST(RadialReturn, PureShearYieldsAtTauS) {
  const double sy = 440e6, tau_s = sy / std::sqrt(3.0);
  EXPECT_NEAR(von_mises(0, 0, tau_s, 0), sy, 1e-6);
  double a = 0, b = 0, c = tau_s * (1 - 1e-9), z = 0;
  EXPECT_EQ(radial_return_perfect(kG, sy, a, b, c, z), 0.0) << "below tau_s: elastic";
  c = tau_s * 1.1;
  const double d = radial_return_perfect(kG, sy, a, b, c, z);
  EXPECT_GT(d, 0.0) << "above tau_s: plastic";
  EXPECT_NEAR(c, tau_s, 1e-9 * tau_s) << "returned to tau_s";
  EXPECT_NEAR(d, 0.1 * std::sqrt(3.0) * tau_s / (3 * kG), 1e-15);
}
