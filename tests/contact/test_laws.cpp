// Contact laws: penalty normal force, approach damping, Coulomb return mapping.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/laws.hpp"

using namespace cc::contact;

namespace {
constexpr double kM = 2.7e-7;    // rho0 dx^2 for dx = 10 um [kg/m]
constexpr double kDt = 7.1e-10;  // CFL step at dx = 10 um [s]
const Vec2 kN{0.6, 0.8};         // unit normal, exact in binary up to round-off
}  // namespace

// f_N = -alpha m g n/dt^2 (docs/numerics.md §6.2); 1e-15 relative: one multiplication chain of round-off.
TEST(PenaltyLaw, FormulaAndNoTension) {
  const double g = -1.3e-9;
  const Vec2 f = penalty_normal_force(0.1, kM, kDt, g, kN);
  const double mag = 0.1 * kM * 1.3e-9 / (kDt * kDt);
  EXPECT_NEAR(f.x, mag * 0.6, 1e-15 * mag);
  EXPECT_NEAR(f.y, mag * 0.8, 1e-15 * mag);
  EXPECT_GT(dot(f, kN), 0.0);  // pushes out of the tool
  EXPECT_NEAR(penalty_stiffness(0.1, kM, kDt), 0.1 * kM / (kDt * kDt), 1e-15 * 0.1 * kM / (kDt * kDt));
  // no force at or beyond contact: exactly zero (no adhesion)
  for (double gap : {0.0, 1e-12, 1.0}) {
    const Vec2 z = penalty_normal_force(0.1, kM, kDt, gap, kN);
    EXPECT_EQ(z.x, 0.0);
    EXPECT_EQ(z.y, 0.0);
  }
  EXPECT_EQ(gap(3e-6, 5e-6), 3e-6 - 5e-6);
}

// f_d = -xi 2 sqrt(k m) v_n n only while approaching (docs/numerics.md §6.2).
TEST(PenaltyLaw, ApproachDampingOnlyWhileApproaching) {
  const double k = penalty_stiffness(0.1, kM, kDt);
  const Vec2 f = approach_damping_force(0.15, k, kM, -2.0, kN);
  const double mag = 0.15 * 2.0 * std::sqrt(k * kM) * 2.0;
  EXPECT_NEAR(norm(f), mag, 1e-15 * mag);
  EXPECT_GT(dot(f, kN), 0.0);
  const Vec2 sep = approach_damping_force(0.15, k, kM, +2.0, kN);  // separating: no adhesion
  EXPECT_EQ(sep.x, 0.0);
  EXPECT_EQ(sep.y, 0.0);
  const Vec2 off = approach_damping_force(0.0, k, kM, -2.0, kN);
  EXPECT_EQ(off.x, 0.0);
  EXPECT_EQ(off.y, 0.0);
}

// The tangential projection is v - (v.n)n, not the component-wise v - v*n of the reference code
// (docs/numerics.md §6.3 pitfall): by hand for v = (1, 1), n = (0.6, 0.8): v.n = 1.4, v_t = (0.16, -0.12).
TEST(CoulombLaw, TangentialProjectionByHand) {
  const Vec2 vt = tangential_part({1.0, 1.0}, kN);
  EXPECT_NEAR(vt.x, 0.16, 1e-15);
  EXPECT_NEAR(vt.y, -0.12, 1e-15);
}

// Stick: the trial force -k_t v_t dt is below mu|f_N| and returned unchanged (1e-15 relative).
TEST(CoulombLaw, StickBelowThreshold) {
  const double kt = penalty_stiffness(0.1, kM, kDt);
  const Vec2 v{1e-3 * 0.8, -1e-3 * 0.6};  // tangential, 1 mm/s
  const double fn = 1.0;                   // |f_N| [N/m]
  const double trial = kt * kDt * 1e-3;    // |f*| = alpha m |v_t|/dt
  const double mu = 2.0 * trial / fn;      // threshold twice the trial force
  const FrictionResult r = coulomb_return_map({0, 0}, v, kN, kt, kDt, mu, fn);
  EXPECT_FALSE(r.slip);
  EXPECT_NEAR(r.force.x, -kt * kDt * v.x, 1e-15 * trial);
  EXPECT_NEAR(r.force.y, -kt * kDt * v.y, 1e-15 * trial);
  // accumulates with the stored force while sticking
  const FrictionResult r2 = coulomb_return_map(r.force, v, kN, kt, kDt, mu, fn);
  EXPECT_FALSE(r2.slip);
  EXPECT_NEAR(norm(r2.force), 2.0 * trial, 1e-12 * trial);
}

// Slip: |f_T| = mu |f_N| to 1e-12 relative, opposite to v_t; normal part of v_rel ignored.
TEST(CoulombLaw, SlipOnCoulombLimit) {
  const double kt = penalty_stiffness(0.1, kM, kDt);
  const double fn = 3.7;
  for (double mu : {0.17, 0.5}) {
    const Vec2 vt{5.0 * 0.8, -5.0 * 0.6};
    const Vec2 v = vt + 2.5 * kN;  // with an approaching/normal component that must not matter
    const FrictionResult r = coulomb_return_map({0.1, 0.2}, v, kN, kt, kDt, mu, -fn);  // sign of fn ignored
    EXPECT_TRUE(r.slip);
    EXPECT_NEAR(norm(r.force), mu * fn, 1e-12 * mu * fn);
    EXPECT_NEAR(dot(r.force, kN), 0.0, 1e-15 * mu * fn);
    EXPECT_NEAR(dot(normalized(r.force), normalized(vt)), -1.0, 1e-12);
  }
}

// mu = 0: exactly zero tangential force, whatever the history and the sliding speed.
TEST(CoulombLaw, ZeroFrictionIsExactlyZero) {
  const FrictionResult r = coulomb_return_map({3.0, -4.0}, {10.0, 1.0}, kN, 1e10, kDt, 0.0, 5.0);
  EXPECT_EQ(r.force.x, 0.0);
  EXPECT_EQ(r.force.y, 0.0);
  EXPECT_FALSE(r.slip);
}

// The stored force is re-projected onto the current tangent (the normal turned since it was
// stored): with v_rel = 0 the result is exactly the tangential part of f_old (below the limit).
TEST(CoulombLaw, ReprojectionOntoCurrentTangent) {
  const double kt = penalty_stiffness(0.1, kM, kDt);
  const Vec2 f_old{0.3, 0.0};  // tangential to the old normal (0, 1)
  const FrictionResult r = coulomb_return_map(f_old, {0, 0}, kN, kt, kDt, 0.5, 10.0);
  EXPECT_FALSE(r.slip);
  const Vec2 expect = f_old - dot(f_old, kN) * kN;  // (0.3 - 0.108, -0.144) = (0.192, -0.144)
  EXPECT_NEAR(r.force.x, 0.192, 1e-15);
  EXPECT_NEAR(r.force.y, -0.144, 1e-15);
  EXPECT_NEAR(r.force.x, expect.x, 1e-16);
  EXPECT_NEAR(dot(r.force, kN), 0.0, 1e-16);
  // and the re-projected force is capped by the (possibly smaller) current limit
  const FrictionResult c = coulomb_return_map(f_old, {0, 0}, kN, kt, kDt, 0.01, 10.0);
  EXPECT_TRUE(c.slip);
  EXPECT_NEAR(norm(c.force), 0.1, 1e-15);
  EXPECT_NEAR(cross(c.force, expect), 0.0, 1e-16);
}

// 3D (issue 33): the friction of the FE tool lies in the tangent plane. Hand-computed case: n = (1, 1, 1)/sqrt 3,
// v_rel = (2, -1, 0.5) m/s, so v.n = 1.5/sqrt 3, (v.n) n = (0.5, 0.5, 0.5) and v_t = (1.5, -1.5, 0). In slip the
// force is mu |f_N| along -v_t/|v_t| = (-1, 1, 0)/sqrt 2 (1e-15 relative: a few roundings of O(1) values);
// in stick it is -k_t dt v_t. A stored force is projected onto the current tangent plane: f_old = (1, 0, 0)
// with n = (1, 0, 0) leaves nothing, with n = (0, 0, 1) all of it. Checked: with the normal part of v_rel
// kept (v instead of v_t), the slip force's x component is off by 23 %.
TEST(CoulombLaw3D, TangentPlaneHandComputed) {
  const double s3 = std::sqrt(3.0);
  const Vec3 n{1.0 / s3, 1.0 / s3, 1.0 / s3};
  const Vec3 v{2.0, -1.0, 0.5};
  const Vec3 vt = tangential_part(v, n);
  EXPECT_NEAR(vt.x, 1.5, 1e-15);
  EXPECT_NEAR(vt.y, -1.5, 1e-15);
  EXPECT_NEAR(vt.z, 0.0, 1e-15);
  const double kt = penalty_stiffness(0.1, kM, kDt), fn = 2.0, mu = 0.17;
  const FrictionResultT<Vec3> slip = coulomb_return_map(Vec3{}, v, n, kt, kDt, mu, fn);
  ASSERT_TRUE(slip.slip);
  const double f = mu * fn / std::sqrt(2.0);
  EXPECT_NEAR(slip.force.x, -f, 1e-15 * mu * fn);
  EXPECT_NEAR(slip.force.y, f, 1e-15 * mu * fn);
  EXPECT_NEAR(slip.force.z, 0.0, 1e-15 * mu * fn);
  // stick: a limit far above the trial force
  const FrictionResultT<Vec3> stick = coulomb_return_map(Vec3{}, v, n, kt, kDt, 1e30, fn);
  ASSERT_FALSE(stick.slip);
  EXPECT_NEAR(stick.force.x, -kt * kDt * 1.5, 1e-15 * kt * kDt * 1.5);
  EXPECT_NEAR(stick.force.y, kt * kDt * 1.5, 1e-15 * kt * kDt * 1.5);
  EXPECT_NEAR(stick.force.z, 0.0, 1e-15 * kt * kDt * 1.5);
  // the stored force re-projected onto the current plane
  const FrictionResultT<Vec3> gone = coulomb_return_map(Vec3{1.0, 0.0, 0.0}, Vec3{}, Vec3{1.0, 0.0, 0.0}, kt, kDt, 0.5, 10.0);
  EXPECT_EQ(norm(gone.force), 0.0);
  const FrictionResultT<Vec3> kept = coulomb_return_map(Vec3{1.0, 0.0, 0.0}, Vec3{}, Vec3{0.0, 0.0, 1.0}, kt, kDt, 0.5, 10.0);
  EXPECT_EQ(kept.force.x, 1.0);
  EXPECT_FALSE(kept.slip);
  // the normal force and the damping point along n in 3D as in 2D
  const Vec3 fpen = penalty_normal_force(0.1, kM, kDt, -1e-6, n);
  EXPECT_NEAR(norm(fpen), penalty_stiffness(0.1, kM, kDt) * 1e-6, 1e-15 * norm(fpen));
  EXPECT_NEAR(dot(normalized(fpen), n), 1.0, 1e-15);
  EXPECT_EQ(norm(approach_damping_force(0.5, kt, kM, +1.0, n)), 0.0) << "no damping while separating";
}
