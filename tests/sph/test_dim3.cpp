// The SPH terms in 3D (issue 33, docs/numerics.md §11): kernel normalisation, the corrected gradient of a
// linear field, the Jaumann rate's objectivity and its plane-strain reduction, the radial return, the
// artificial stress tensor and the smallest eigenvalue of N, and the pair terms' conservation of momentum
// and energy. Each states its tolerance and why, and the mutation that was checked to fail it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/material.hpp"
#include "sph/material_jc.hpp"
#include "sph/pair_terms.hpp"
#include "sph/small_tensor.hpp"

using namespace cc::sph;

namespace {

using M3 = std::array<std::array<double, 3>, 3>;

// Rotation by angle a about the unit axis n (Rodrigues' formula).
M3 rotation(std::array<double, 3> n, double a) {
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (double& c : n) c /= l;
  const double c = std::cos(a), s = std::sin(a), t = 1.0 - c;
  return {{{c + t * n[0] * n[0], t * n[0] * n[1] - s * n[2], t * n[0] * n[2] + s * n[1]},
           {t * n[0] * n[1] + s * n[2], c + t * n[1] * n[1], t * n[1] * n[2] - s * n[0]},
           {t * n[0] * n[2] - s * n[1], t * n[1] * n[2] + s * n[0], c + t * n[2] * n[2]}}};
}
M3 from_sym(const Sym3T<double>& s) {
  return {{{s.xx, s.xy, s.xz}, {s.xy, s.yy, s.yz}, {s.xz, s.yz, s.zz}}};
}
M3 from_dev(const Deviator<3>& s) {
  return {{{s.xx, s.xy, s.xz}, {s.xy, s.yy, s.yz}, {s.xz, s.yz, s.zz}}};
}
// Q A Q^T
M3 rotate(const M3& q, const M3& a) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) r[i][j] += q[i][k] * a[k][l] * q[j][l];
  return r;
}
double max_abs_diff(const M3& a, const M3& b) {
  double d = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d = std::max(d, std::abs(a[i][j] - b[i][j]));
  return d;
}
double max_abs(const M3& a) {
  double d = 0;
  for (const auto& r : a)
    for (const double x : r) d = std::max(d, std::abs(x));
  return d;
}

// Composite Simpson rule of f over [0, b] with n (even) intervals.
template <class F>
double simpson(F&& f, double b, int n) {
  const double hh = b / n;
  double s = f(0.0) + f(b);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4.0 : 2.0) * f(k * hh);
  return s * hh / 3.0;
}

}  // namespace

// Both kernels integrate to 1 in 3D (4 pi int r^2 W dr) and still in 2D (2 pi int r W dr). Tolerance 1e-10:
// Simpson's error on 4000 intervals of piecewise polynomials (the cubic spline's kinks at q = 1 and 2 fall
// on nodes) is far below it. (With the 2D sigma in 3D the integral would be 10 h / 7 = 1.9e-4.)
TEST(Kernel3D, IntegratesToOne) {
  const double h = 1.3e-4;
  for (const KernelType k : {KernelType::CubicSpline, KernelType::WendlandC2}) {
    const double i3 = simpson([&](double r) { return 4.0 * std::numbers::pi * r * r * kernel_W(k, h, r, 3); }, 2.0 * h, 4000);
    const double i2 = simpson([&](double r) { return 2.0 * std::numbers::pi * r * kernel_W(k, h, r, 2); }, 2.0 * h, 4000);
    EXPECT_NEAR(i3, 1.0, 1e-10) << to_string(k);
    EXPECT_NEAR(i2, 1.0, 1e-10) << to_string(k);
    // dW/dr is the derivative of W (central difference at dr = 1e-5 h: truncation ~ 1e-9, round-off ~ 1e-10 relative)
    for (const double q : {0.3, 0.9, 1.4, 1.8}) {
      const double r = q * h, dr = 1e-5 * h;
      const double fd = (kernel_W(k, h, r + dr, 3) - kernel_W(k, h, r - dr, 3)) / (2.0 * dr);
      EXPECT_NEAR(kernel_dWdr(k, h, r, 3), fd, 1e-7 * std::abs(fd)) << to_string(k) << " q = " << q;
    }
  }
}

// On a jittered cubic lattice (jitter 0.2 dx, h/dx = 1.5) the corrected gradient L N^-1 of a linear velocity
// field v = A x + b is A itself (the correction makes first-order fields exact: docs/numerics.md §2.1), to
// round-off: tolerance 1e-10 |A| (about 30 terms of size |A| 2h and an N^-1 of condition < 3). The plain L is
// not exact there (more than 1e-3 |A| off), so the test sees the correction. Checked: with one cofactor of
// the 3D inverse of sign flipped (sph/small_tensor.hpp) the corrected error is 0.011, 85 000 x the tolerance.
TEST(CorrectedGradient3D, ExactForLinearField) {
  const double dx = 1e-5, h = 1.5 * dx;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double A[3][3] = {{0.3, -1.1, 0.4}, {0.7, 0.2, -0.5}, {-0.9, 0.6, 1.3}};
  const auto vel = [&](const double* x, int a) { return A[a][0] * x[0] + A[a][1] * x[1] + A[a][2] * x[2] + 2.0 * a; };
  std::vector<std::array<double, 3>> pos;
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j)
      for (int k = -4; k <= 4; ++k)
        pos.push_back({(i + 0.2 * u(rng)) * dx, (j + 0.2 * u(rng)) * dx, (k + 0.2 * u(rng)) * dx});
  const std::array<double, 3> xi = pos[pos.size() / 2];  // the centre particle
  const double vi[3] = {vel(xi.data(), 0), vel(xi.data(), 1), vel(xi.data(), 2)};
  const CubicSplineT<double, 3> kern(h);
  Tensor3T<double> L{}, N{};
  int nb = 0;
  for (const auto& xj : pos) {
    const Vec3T<double> r{xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    const double r2 = dot(r, r);
    if (r2 == 0.0 || r2 >= 4.0 * h * h) continue;
    ++nb;
    const double f = pair::kernel_gradient_factor(kern, std::sqrt(r2), 1.0);
    const Vec3T<double> g{f * r.x, f * r.y, f * r.z};
    const double V = dx * dx * dx;
    const Vec3T<double> dv{vel(xj.data(), 0) - vi[0], vel(xj.data(), 1) - vi[1], vel(xj.data(), 2) - vi[2]};
    add_to(L, weighted_outer(V, dv, g));
    add_to(N, weighted_outer(V, Vec3T<double>{-r.x, -r.y, -r.z}, g));
  }
  EXPECT_GT(nb, 90) << "a 3D support at h/dx = 1.5 holds about 4/3 pi 3^3 = 113 particles";
  EXPECT_GT(pair::correction_matrix_lambda_min(N), 0.5) << "an interior particle's N is well conditioned";
  const Tensor3T<double> c = pair::blended_corrected_gradient(L, N, 1.0);
  const double got[9] = {c.xx, c.xy, c.xz, c.yx, c.yy, c.yz, c.zx, c.zy, c.zz};
  const double raw[9] = {L.xx, L.xy, L.xz, L.yx, L.yy, L.yz, L.zx, L.zy, L.zz};
  double err = 0, err_raw = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      err = std::max(err, std::abs(got[3 * a + b] - A[a][b]));
      err_raw = std::max(err_raw, std::abs(raw[3 * a + b] - A[a][b]));
    }
  EXPECT_LT(err, 1e-10 * 1.3);
  EXPECT_GT(err_raw, 1e-3 * 1.3);
  // theta = 0 returns L itself, theta = 1/2 halfway
  const Tensor3T<double> l0 = pair::blended_corrected_gradient(L, N, 0.0);
  EXPECT_EQ(l0.xz, L.xz);
  const Tensor3T<double> lh = pair::blended_corrected_gradient(L, N, 0.5);
  EXPECT_NEAR(lh.zy, 0.5 * (L.zy + c.zy), 1e-14);
}

// A rigid rotation (L skew) creates no deviatoric stress and rotates an existing one with the body: the
// Jaumann rate integrated by RK4 over a rotation of 1.2 rad equals Q S0 Q^T, Q = exp(W t), to 1e-9 |S0|
// (RK4's error at 2 000 steps of 6e-4 rad is ~1e-13; the tolerance leaves room for round-off). Checked:
// with the sign of W S - S W flipped, the difference is 1.05 max |S0|.
TEST(Jaumann3D, RigidRotationIsObjective) {
  const double G = 27.4e9;
  const std::array<double, 3> axis{0.3, -0.8, 0.5};
  const double omega = 1.2e4, t_end = 1e-4;  // [rad/s], [s]: 1.2 rad
  const double l = std::sqrt(0.09 + 0.64 + 0.25);
  const double wx = omega * axis[0] / l, wy = omega * axis[1] / l, wz = omega * axis[2] / l;
  // L = skew(w): L v = w x v
  const Tensor3T<double> L{0.0, -wz, wy, wz, 0.0, -wx, -wy, wx, 0.0};
  const Deviator<3> zero{0, 0, 0, 0, 0, 0};
  const Deviator<3> r0 = jaumann_rate<3>(G, L, zero);
  for (const double v : {r0.xx, r0.yy, r0.zz, r0.xy, r0.xz, r0.yz}) EXPECT_EQ(v, 0.0) << "no stress from a rotation";
  Deviator<3> s{120e6, -40e6, -80e6, 55e6, -25e6, 35e6};
  const M3 s0 = from_dev(s);
  const int n = 2000;
  const double dt = t_end / n;
  const auto f = [&](const Deviator<3>& a) { return jaumann_rate<3>(G, L, a); };
  const auto axpy = [](const Deviator<3>& a, double c, const Deviator<3>& b) {
    return Deviator<3>{a.xx + c * b.xx, a.yy + c * b.yy, a.zz + c * b.zz, a.xy + c * b.xy, a.xz + c * b.xz, a.yz + c * b.yz};
  };
  for (int k = 0; k < n; ++k) {
    const Deviator<3> k1 = f(s), k2 = f(axpy(s, 0.5 * dt, k1)), k3 = f(axpy(s, 0.5 * dt, k2)), k4 = f(axpy(s, dt, k3));
    s = axpy(axpy(axpy(axpy(s, dt / 6.0, k1), dt / 3.0, k2), dt / 3.0, k3), dt / 6.0, k4);
  }
  const M3 exact = rotate(rotation(axis, omega * t_end), s0);
  EXPECT_LT(max_abs_diff(from_dev(s), exact), 1e-9 * max_abs(s0));
  EXPECT_NEAR(von_mises<3>(s), von_mises<3>(Deviator<3>{120e6, -40e6, -80e6, 55e6, -25e6, 35e6}), 1e-9 * 200e6);
}

// Plane strain is the 3D rate with L_az = L_za = 0 and S_xz = S_yz = 0: the 3D expression gives the 2D one
// bit for bit on random inputs (its extra terms are exact zeros; 2 (a b) and (2 a) b round alike). And the
// deviatoric part only: a pure dilatation has no rate, a pure shear D_xz = g has S'_xz = 2 G g (exact).
TEST(Jaumann3D, ReducesToPlaneStrain) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double G = 27.4e9;
  for (int trial = 0; trial < 1000; ++trial) {
    const double lxx = 1e5 * u(rng), lxy = 1e5 * u(rng), lyx = 1e5 * u(rng), lyy = 1e5 * u(rng);
    const double sxx = 3e8 * u(rng), syy = 3e8 * u(rng), sxy = 3e8 * u(rng), szz = -(sxx + syy);
    const Deviator<2> r2 = jaumann_rate<2>(G, Tensor2T<double>{lxx, lxy, lyx, lyy}, Deviator<2>{sxx, syy, sxy, szz});
    const Deviator<3> r3 = jaumann_rate<3>(G, Tensor3T<double>{lxx, lxy, 0.0, lyx, lyy, 0.0, 0.0, 0.0, 0.0},
                                           Deviator<3>{sxx, syy, szz, sxy, 0.0, 0.0});
    ASSERT_EQ(r3.xx, r2.xx);
    ASSERT_EQ(r3.yy, r2.yy);
    ASSERT_EQ(r3.xy, r2.xy);
    ASSERT_EQ(r3.zz, r2.zz);
    ASSERT_EQ(r3.xz, 0.0);
    ASSERT_EQ(r3.yz, 0.0);
    ASSERT_EQ(von_mises<3>(Deviator<3>{sxx, syy, szz, sxy, 0.0, 0.0}), von_mises<2>(Deviator<2>{sxx, syy, sxy, szz}));
  }
  const Deviator<3> zero{0, 0, 0, 0, 0, 0};
  const Deviator<3> dil = jaumann_rate<3>(G, Tensor3T<double>{2.0, 0, 0, 0, 2.0, 0, 0, 0, 2.0}, zero);
  for (const double v : {dil.xx, dil.yy, dil.zz}) EXPECT_NEAR(v, 0.0, 1e-15 * G);
  const Deviator<3> sh = jaumann_rate<3>(G, Tensor3T<double>{0, 0, 1.0, 0, 0, 0, 1.0, 0, 0}, zero);  // D_xz = 1
  EXPECT_EQ(sh.xz, 2.0 * G);
  EXPECT_EQ(sh.xx, 0.0);
  EXPECT_EQ(sh.yz, 0.0);
}

// The 3D radial return lands on the yield surface (1e-12 relative: one scaling), keeps the direction of S
// (each component scaled by the same factor), returns (seq - sy) / (3G), and leaves an elastic state bit
// for bit. Checked: leaving S_yz unscaled puts the returned state 4.5 % outside the surface.
TEST(RadialReturn3D, ReturnsToTheYieldSurface) {
  const double G = 27.4e9, sy = 440e6;
  Deviator<3> s{500e6, -200e6, -300e6, 150e6, -120e6, 90e6};
  const Deviator<3> trial = s;
  const double seq = von_mises<3>(s);
  ASSERT_GT(seq, sy);
  const double d = radial_return_perfect<3>(G, sy, s);
  EXPECT_NEAR(von_mises<3>(s), sy, 1e-12 * sy);
  EXPECT_NEAR(d, (seq - sy) / (3.0 * G), 1e-15);
  const double f = sy / seq;
  for (const auto m : {&Deviator<3>::xx, &Deviator<3>::yy, &Deviator<3>::zz, &Deviator<3>::xy, &Deviator<3>::xz,
                       &Deviator<3>::yz})
    EXPECT_NEAR(s.*m, f * (trial.*m), 1e-12 * seq);
  Deviator<3> e{100e6, -50e6, -50e6, 40e6, 30e6, -20e6};
  const Deviator<3> e0 = e;
  EXPECT_EQ(radial_return_perfect<3>(G, sy, e), 0.0);
  EXPECT_EQ(e.yz, e0.yz);
  EXPECT_EQ(e.xx, e0.xx);
  // pure shear S_yz = tau: von Mises = sqrt(3) tau
  EXPECT_NEAR(von_mises<3>(Deviator<3>{0, 0, 0, 0, 0, 100e6}), std::sqrt(3.0) * 100e6, 1e-6);
}

// The fixed-sweep Jacobi rotations (sph/small_tensor.hpp, kJacobiSweeps) on the hard cases: 6 000 randomly
// rotated tensors whose eigenvalues are two or three nearly equal (gaps 0.1 down to 1e-12 of their size),
// one near zero, or random. Each eigenvalue matches the one it was built with to 1e-13 of the largest
// (a few rotations of round-off), the eigenvectors are orthonormal to 1e-13, and sum_k s_k e_k e_k^T gives
// the tensor back to 1e-13 of its largest entry. Checked: with 3 sweeps instead of 5 the eigenvalues are off
// by up to 5.3e-10 of the largest and the tensor rebuilt from them by 1.7e-5, so the test fails.
TEST(SymmetricEigen3D, FixedSweepsResolveClusteredEigenvalues) {
  std::mt19937_64 gen(33);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double gaps[6] = {1e-1, 1e-2, 1e-4, 1e-6, 1e-8, 1e-12};
  double worst_s = 0, worst_orth = 0, worst_back = 0;
  for (int n = 0; n < 6000; ++n) {
    double s[3] = {3e8 * normal(gen), 3e8 * normal(gen), 3e8 * normal(gen)};
    const double gap = gaps[(n / 4) % 6];
    if (n % 4 == 1) s[1] = s[0] * (1 + gap);
    if (n % 4 == 2) s[1] = s[0] * (1 + gap), s[2] = s[0] * (1 - gap);
    if (n % 4 == 3) s[2] *= gap;
    const M3 q = rotation({normal(gen), normal(gen), normal(gen)}, 3.0 * normal(gen));
    M3 d{};
    for (int k = 0; k < 3; ++k) d[k][k] = s[k];
    const M3 a = rotate(q, d);
    const SymmetricEigen3 e = symmetric_eigen({a[0][0], a[1][1], a[2][2], a[0][1], a[0][2], a[1][2]});
    std::sort(s, s + 3, [](double x, double y) { return x > y; });
    const double scale = std::max({std::abs(s[0]), std::abs(s[1]), std::abs(s[2])});
    M3 back{};
    for (int k = 0; k < 3; ++k) {
      worst_s = std::max(worst_s, std::abs(e.s[k] - s[k]) / scale);
      for (int l = 0; l < 3; ++l) {
        double dot = 0;
        for (int c = 0; c < 3; ++c) dot += e.e[k][c] * e.e[l][c];
        worst_orth = std::max(worst_orth, std::abs(dot - (k == l ? 1.0 : 0.0)));
      }
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) back[r][c] += e.s[k] * e.e[k][r] * e.e[k][c];
    }
    worst_back = std::max(worst_back, max_abs_diff(back, a) / max_abs(a));
  }
  EXPECT_LT(worst_s, 1e-13);
  EXPECT_LT(worst_orth, 1e-13);
  EXPECT_LT(worst_back, 1e-13);
  RecordProperty("worst_eigenvalue_error", std::to_string(worst_s));
}

// The Jacobi eigenpairs reproduce a rotated diagonal tensor (1e-13 relative: a few rotations of round-off),
// the artificial stress tensor is Q diag(r_k) Q^T with r_k = -eps s_k / rho^2 for s_k > 0, else 0 (Gray,
// Monaghan & Swift 2001), and in the plane (xz = yz = zz = 0) it equals the 2D closed form (1e-12 relative:
// two algorithms). lambda_min of N is the smallest eigenvalue of its symmetric part. Checked: with the
// eigenvectors taken as rows instead of columns the 3D tensor is off by 1.04 of its size.
TEST(ArtificialStress3D, SpectralFormAndPlaneLimit) {
  const M3 q = rotation({0.2, 0.9, -0.4}, 0.77);
  const double s[3] = {300e6, -150e6, 80e6};
  M3 d{};
  for (int k = 0; k < 3; ++k) d[k][k] = s[k];
  const M3 sig = rotate(q, d);
  const Sym3T<double> sigma{sig[0][0], sig[1][1], sig[2][2], sig[0][1], sig[0][2], sig[1][2]};
  const SymmetricEigen3 e = symmetric_eigen(sigma);
  EXPECT_NEAR(e.s[0], 300e6, 1e-13 * 300e6);
  EXPECT_NEAR(e.s[1], 80e6, 1e-13 * 300e6);
  EXPECT_NEAR(e.s[2], -150e6, 1e-13 * 300e6);
  const double eps = 0.3, rho = 2700.0;
  M3 rd{};
  for (int k = 0; k < 3; ++k) rd[k][k] = s[k] > 0 ? -eps * s[k] / (rho * rho) : 0.0;
  const M3 expected = rotate(q, rd);
  const M3 got = from_sym(pair::artificial_stress_tensor(eps, rho, sigma));
  EXPECT_LT(max_abs_diff(got, expected), 1e-12 * max_abs(expected));
  // the plane limit against the 2D closed form
  const double sxx = 250e6, syy = -90e6, sxy = 130e6;
  double rxx, ryy, rxy;
  pair::artificial_stress_tensor(eps, rho, sxx, syy, sxy, rxx, ryy, rxy);
  const Sym3T<double> r3 = pair::artificial_stress_tensor(eps, rho, Sym3T<double>{sxx, syy, 0.0, sxy, 0.0, 0.0});
  const double scale = std::abs(rxx) + std::abs(ryy) + std::abs(rxy);
  EXPECT_NEAR(r3.xx, rxx, 1e-12 * scale);
  EXPECT_NEAR(r3.yy, ryy, 1e-12 * scale);
  EXPECT_NEAR(r3.xy, rxy, 1e-12 * scale);
  EXPECT_NEAR(r3.zz, 0.0, 1e-12 * scale);
  // lambda_min of a rotated diag(1, 0.7, 0.3) plus a skew part (which does not count)
  M3 nd{};
  nd[0][0] = 1.0; nd[1][1] = 0.7; nd[2][2] = 0.3;
  const M3 ns = rotate(rotation({1.0, 1.0, 0.2}, 0.5), nd);
  const Tensor3T<double> N{ns[0][0], ns[0][1] + 0.2, ns[0][2] - 0.1, ns[1][0] - 0.2, ns[1][1],
                           ns[1][2] + 0.05, ns[2][0] + 0.1, ns[2][1] - 0.05, ns[2][2]};
  EXPECT_NEAR(pair::correction_matrix_lambda_min(N), 0.3, 1e-13);
}

// The 3D pair terms conserve momentum and energy: over a random cloud with random stresses and velocities,
// sum_i m_i a_i = 0 and sum_i m_i (de_i + v_i . a_i) = 0 (the conjugate energy shares of
// pair::conjugate_energy_share), to round-off: 1e-12 of sum |m a| (about 10^4 pair terms each summed once per
// side). Checked: with sigma_i counted twice in A_ij's xx (sig_i + sig_i) momentum is off by 0.016 of
// sum |m a| (1.6e10 x the tolerance) and energy too.
TEST(PairTerms3D, ConserveMomentumAndEnergy) {
  const int n = 150;
  const double dx = 1e-5, h = 1.5 * dx;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct P {
    Vec3T<double> x, v;
    double m, rho, c;
    Sym3T<double> sig, r;
  };
  std::vector<P> ps;
  for (int i = 0; i < n; ++i) {
    P p;
    p.x = {6 * dx * u(rng), 6 * dx * u(rng), 6 * dx * u(rng)};
    p.v = {10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5)};
    p.rho = 2700.0 * (1.0 + 0.02 * (u(rng) - 0.5));
    p.m = 2700.0 * dx * dx * dx;
    p.c = 5000.0;
    p.sig = {1e8 * (u(rng) - 0.5), 1e8 * (u(rng) - 0.5), 1e8 * (u(rng) - 0.5), 1e8 * (u(rng) - 0.5),
             1e8 * (u(rng) - 0.5), 1e8 * (u(rng) - 0.5)};
    p.r = pair::artificial_stress_tensor(0.3, p.rho, p.sig);
    ps.push_back(p);
  }
  const CubicSplineT<double, 3> kern(h);
  const double wdx = kern.W(dx), eta2h2 = 0.01 * h * h;
  double px = 0, py = 0, pz = 0, e = 0, scale = 0;
  for (int i = 0; i < n; ++i) {
    Vec3T<double> a{0, 0, 0};
    double de = 0;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const P &pi = ps[i], &pj = ps[j];
      const Vec3T<double> r{pi.x.x - pj.x.x, pi.x.y - pj.x.y, pi.x.z - pj.x.z};
      const double r2 = dot(r, r);
      if (r2 >= 4.0 * h * h) continue;
      const double rr = std::sqrt(r2);
      const double F = pair::kernel_gradient_factor(kern, rr, 1.0);
      const Vec3T<double> g{F * r.x, F * r.y, F * r.z};
      const Vec3T<double> dv{pj.v.x - pi.v.x, pj.v.y - pi.v.y, pj.v.z - pi.v.z};
      const double inv_rr = 1.0 / (pi.rho * pj.rho);
      const double f_as = pair::artificial_stress_weight<true>(kern.W(rr) / wdx, 4.0);
      const double vr = -dot(dv, r);
      const double visc = pair::artificial_viscosity(vr, r2, h, eta2h2, 1.0, 1.0, 0.5 * (pi.c + pj.c), 0.5 * (pi.rho + pj.rho));
      const Sym3T<double> A = pair::momentum_pair_tensor(pi.sig, pj.sig, inv_rr, f_as, pi.r, pj.r, visc);
      const Vec3T<double> f = pair::pair_force(A, g);
      a.x += pj.m * f.x;
      a.y += pj.m * f.y;
      a.z += pj.m * f.z;
      de += pair::conjugate_energy_share(1.0, 1.0) * pj.m * pair::pair_work(dv, f);
    }
    const P& p = ps[i];
    px += p.m * a.x;
    py += p.m * a.y;
    pz += p.m * a.z;
    e += p.m * (de + dot(p.v, a));
    scale += p.m * (std::abs(a.x) + std::abs(a.y) + std::abs(a.z));
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(std::abs(px), 1e-12 * scale);
  EXPECT_LT(std::abs(py), 1e-12 * scale);
  EXPECT_LT(std::abs(pz), 1e-12 * scale);
  EXPECT_LT(std::abs(e), 1e-12 * scale * 10.0) << "energy: the same terms times |v| <= 5 m/s (x 2 for the share)";
}

// The Johnson-Cook return in 3D (sph/material_jc.hpp): the same Newton iteration on sigma_eq, the six
// components scaled onto the flow stress of the converged state. A 3D trial state with all shear components
// lands on sigma_y(eps_p + d, d/dt, T) with the consistency f(d) = sigma_eq_tr - 3G d - sigma_y = 0 to the
// stopping rule (1e-8 sigma_y) and on the surface to 1e-13 (one scaling); a plane-strain state gives the 2D
// return bit for bit. Checked: leaving S_xz unscaled puts the 3D state 11.5 % outside the surface.
TEST(RadialReturn3D, JohnsonCook) {
  const JohnsonCookParams jc;
  const double G = 27.4e9, dt = 2e-9, eps0 = 0.1, T = 400.0;
  Deviator<3> s{600e6, -250e6, -350e6, 200e6, -150e6, 120e6};
  const double seq = von_mises<3>(s);
  const JcReturn r = radial_return_jc<3>(jc, G, dt, eps0, T, s);
  ASSERT_GT(r.d_eps, 0.0);
  const double sy = jc.flow_stress(eps0 + r.d_eps, r.d_eps / dt, T);
  EXPECT_LT(std::abs(seq - 3.0 * G * r.d_eps - sy), 1e-8 * sy);
  EXPECT_NEAR(von_mises<3>(s), sy, 1e-13 * sy);
  // plane strain: the 3D template with S_xz = S_yz = 0 against the 2D return on components
  double a = 600e6, b = -250e6, c = 200e6, z = -350e6;
  const JcReturn r2 = radial_return_jc(jc, G, dt, eps0, T, a, b, c, z);
  Deviator<3> p{600e6, -250e6, -350e6, 200e6, 0.0, 0.0};
  const JcReturn r3 = radial_return_jc<3>(jc, G, dt, eps0, T, p);
  EXPECT_EQ(r3.d_eps, r2.d_eps);
  EXPECT_EQ(p.xx, a);
  EXPECT_EQ(p.yy, b);
  EXPECT_EQ(p.xy, c);
  EXPECT_EQ(p.zz, z);
  EXPECT_EQ(p.xz, 0.0);
}
