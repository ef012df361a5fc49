// Oscillating plate, docs/numerics.md §7.3 T6 (Gray, Monaghan & Swift 2001): a thin elastic cantilever plate
// released with the first bending mode's velocity profile oscillates with the first bending period.
// Tests the elastic bending response, the clamp made of Fixed particles, the gradient correction and
// the artificial stress (without it the tensile instability breaks such a plate up).
//
// What the test asserts, and why not "T_EB within 5 % at H/dx = 10" (docs/numerics.md §7.3 T6):
// the SPH period converges at first order in dx/H, and it converges to the continuum period times a
// known, resolution-independent softening by the artificial stress, not to Euler-Bernoulli.
// Measured (issue 2 investigation: this set-up run by a parameterised driver; T = 2 x the first zero
// crossing of the tip displacement; T_EB = 0.2541 s; AV on, artificial stress eps = 0.3, h = 1.3 dx):
//   H/dx                                  6      8      10     12     16     20
//   sandwich clamp, no correction (T6)   1.326  1.270  1.234  1.208  1.177  1.166   T/T_EB
//   root-block clamp, gradient corr.     1.248  1.182  1.147  1.125  1.099  1.084   T/T_EB
// Three contributions, each measured or computed separately:
//  1. The clamp. With the plate material inside the clamp free (the sandwich between wall layers of
//     docs/numerics.md §7.3 T6) even the continuum is not Euler-Bernoulli-clamped: a plane-strain Q9 finite-element
//     modal analysis of the same plate gives T = 1.027/1.031/1.033 T_EB with 4/8/16 elements over H
//     (the root rotates inside the clamp), against 1.0033/1.0041/1.0044 T_EB when every point with
//     x <= 0 is held (2D shear and rotary inertia; a Timoshenko beam with kappa = 5/6 gives 1.009).
//     In SPH the sandwich costs more still (+4.6 %). This test holds the root: the plate particles with
//     x < 0 are Fixed (kTRootOverEB = 1.0044).
//  2. The free-surface kernel deficiency: with n particles over H the outer layers miss neighbours, so
//     grad v and the stress divergence there are too small and the bending stiffness EI is too low
//     by O(dx/H): omega^2 = omega_inf^2 (1 - c/n). With the gradient correction the convergence is
//     in the asymptotic range from n = 6: the extrapolations of omega^2 from the pairs (6, 8), (8, 10),
//     (10, 12), (12, 16), (16, 20) give T_inf = 1.034, 1.031, 1.032, 1.032, 1.030 T_EB. Without the
//     correction it is not yet (1.086, 1.068, 1.057, 1.052 for (6, 8) ... (12, 16)).
//  3. The artificial stress R = -eps sigma_+/rho^2 acts on the tension side of the plate as a stress
//     -beta eps sigma_xx with beta = sum_j V_j f_ij^n x_ij dW/dx / sum_j V_j x_ij dW/dx (the share of
//     the nearest neighbours, f = 1 at r = dx; 0.411 for the cubic spline at h = 1.3 dx). It does not
//     vanish with resolution: EI -> EI (1 - eps beta/2), T -> T / sqrt(1 - eps beta/2): +3.2 % at
//     eps = 0.3. Measured: T_inf(6, 8) = 1.0344 T_EB at eps = 0.3 and 1.0176 T_EB at eps = 0.15, i.e.
//     linear in eps, and extrapolated to eps = 0 it is 1.0008 T_EB, the continuum value within 0.4 %.
//     Applying R to compressive principal stresses as well (a deliberate break) cancels the softening
//     by an equal stiffening of the compressed side: T_inf(6, 8) = 1.005 T_EB, and this test fails.
// So the test runs H/dx = 6 and 8, extrapolates omega^2 linearly in dx/H to dx -> 0 and requires the
// limit within 2 % of T_root (1 - eps beta/2)^(-1/2) = 1.037 T_EB. The measured limits (all pairs
// above) lie 0.2-0.7 % below it (the lattice estimate of beta slightly overstates the softening);
// 2 % covers that and stays below the effects the test must catch: the sandwich clamp (T_inf(6, 8)
// = 1.082, +4.3 %) and a missing gradient correction (1.086, +4.7 %) fail it.
// Runtime 6-8 s (Release, one thread, two plates up to half a period, on the loaded 2-core machine).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <omp.h>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/material.hpp"
#include "sph/solver.hpp"

using namespace cc::sph;

namespace {

constexpr double kL = 0.2, kH = 0.02;  // free length, thickness [m]
constexpr double kVf = 0.01;           // tip velocity / c0 (V_f <= 0.01: linear, docs/numerics.md §7.3 T6)
constexpr double kKL = 1.875;          // first cantilever mode, k L (1.8751...)
constexpr double kHdx = 1.3;           // h/dx (Gray et al.)
constexpr double kAsEps = 0.3;         // artificial stress epsilon (docs/numerics.md §0)
// Continuum period of this plate with the root held (x <= 0 fixed), plane strain, over T_EB:
// Q9 FE modal analysis, 16 elements over H (converged: 1.0033 / 1.0041 / 1.0044 for 4 / 8 / 16).
constexpr double kTRootOverEB = 1.0044;

ElasticPlastic plate_material() {
  ElasticPlastic mat;
  mat.E = 2e6;
  mat.nu = 0.3975;
  mat.rho0 = 1000.0;
  mat.sigma_y = 1e30;  // elastic
  return mat;
}

double t_euler_bernoulli(const ElasticPlastic& mat) {
  const double k = kKL / kL;
  const double omega = std::sqrt(mat.E * kH * kH * std::pow(k, 4) / (12.0 * mat.rho0 * (1.0 - mat.nu * mat.nu)));
  return 2.0 * std::numbers::pi / omega;
}

// Share beta of the nearest neighbours (f_ij = W(r)/W(dx), n = 4) in the lattice sum
// sum_j V_j x_ij dW/dx, i.e. the factor by which the artificial-stress term f^n (R_i + R_j) enters
// the stress divergence relative to sigma (docs/numerics.md §3.2); interior of a square lattice.
double artificial_stress_share(double h_over_dx) {
  const CubicSpline k(h_over_dx);  // dx = 1
  const double wdx = k.W(1.0);
  double all = 0, weighted = 0;
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j) {
      const double r = std::hypot(i, j);
      if (r == 0.0) continue;
      const double term = -double(i) * double(i) * k.dWdr(r) / r;
      const double f = std::pow(k.W(r) / wdx, 4);
      all += term;
      weighted += f * term;
    }
  return weighted / all;
}

struct PlateResult {
  double T = 0;           // 2 x first zero crossing of the tip displacement [s]
  double v_min = 0;       // most negative tip velocity [m/s]
  double v_tip0 = 0;      // initial tip velocity [m/s]
  std::size_t n = 0;
  long steps = 0;
};

// Plate material from x = -L/4 to x = L (x from the clamp), centred on y = 0, n particles over H.
// Clamp: 3 layers of Fixed particles above and below over -L/4 <= x <= 0 (docs/numerics.md §7.3 T6) and, inside
// them, the plate particles with x < 0 are Fixed too (root block; see item 1 above).
// Initial v_y(x) = V_f c0 [M(cos kx - cosh kx) - N(sin kx - sinh kx)]/Q for x > 0, c0 = sqrt(K/rho).
PlateResult run_plate(int n, double t_max) {
  const ElasticPlastic mat = plate_material();
  SolverConfig cfg;
  cfg.h_over_dx = kHdx;
  cfg.xsph_eps = 0.0;
  cfg.artificial_viscosity = true;
  cfg.artificial_stress = true;
  cfg.as_eps = kAsEps;
  cfg.gradient_correction = true;
  const double dx = kH / n;
  const double c0 = std::sqrt(mat.K() / mat.rho0);
  const double k = kKL / kL;
  const double M = std::sin(kKL) + std::sinh(kKL), N = std::cos(kKL) + std::cosh(kKL);
  const double Q = 2.0 * (std::cos(kKL) * std::sinh(kKL) - std::sin(kKL) * std::cosh(kKL));
  const auto profile = [&](double x) {
    return (M * (std::cos(k * x) - std::cosh(k * x)) - N * (std::sin(k * x) - std::sinh(k * x))) / Q;
  };
  Solver s(cfg, mat, dx, -kL / 4 - 10 * dx, 1.3 * kL, -0.5 * kL, 0.5 * kL);
  Particles& p = s.particles();
  const double m = mat.rho0 * dx * dx;
  const int nx = static_cast<int>(std::lround(1.25 * kL / dx));
  const int nclamp = static_cast<int>(std::lround(0.25 * kL / dx));
  std::vector<std::size_t> tip;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = -kL / 4 + (i + 0.5) * dx, y = -kH / 2 + (j + 0.5) * dx;
      const std::size_t q = p.add(x, y, m, mat.rho0, x < 0 ? Body::Fixed : Body::Workpiece);
      if (x > 0) p.vy[q] = kVf * c0 * profile(x);
      if (i == nx - 1) tip.push_back(q);
    }
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < nclamp; ++i) {
      const double x = -kL / 4 + (i + 0.5) * dx;
      p.add(x, kH / 2 + (j + 0.5) * dx, m, mat.rho0, Body::Fixed);
      p.add(x, -kH / 2 - (j + 0.5) * dx, m, mat.rho0, Body::Fixed);
    }
  s.initialize();
  std::vector<double> y_tip0;
  for (std::size_t q : tip) y_tip0.push_back(p.y[q]);
  const auto tip_mean = [&](bool displacement) {
    double a = 0;
    for (std::size_t c = 0; c < tip.size(); ++c) a += displacement ? p.y[tip[c]] - y_tip0[c] : p.vy[tip[c]];
    return a / static_cast<double>(tip.size());
  };
  PlateResult r;
  r.v_tip0 = tip_mean(false);
  double d_prev = 0.0, t_prev = 0.0;
  while (s.time() < t_max) {
    s.step();
    const double d = tip_mean(true), t = s.time();
    r.v_min = std::min(r.v_min, tip_mean(false));
    if (d_prev > 0.0 && d <= 0.0) {  // the tip passes back through y = 0: half a period
      r.T = 2.0 * (t_prev + (t - t_prev) * d_prev / (d_prev - d));
      break;
    }
    d_prev = d;
    t_prev = t;
  }
  r.n = p.size();
  r.steps = s.step_count();
  return r;
}

}  // namespace

TEST(Plate, OscillatingPlatePeriodConvergesToContinuum) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);  // <= 1000 particles: fork/join costs more than it gains on a loaded machine
  const ElasticPlastic mat = plate_material();
  const double T_eb = t_euler_bernoulli(mat);
  EXPECT_NEAR(T_eb, 0.254, 0.001);  // the analytical period of docs/numerics.md §7.3 T6
  const double beta = artificial_stress_share(kHdx);
  EXPECT_NEAR(beta, 0.411, 0.002);  // the lattice value quoted above (cubic spline, h = 1.3 dx)
  const double T_lim = kTRootOverEB * T_eb / std::sqrt(1.0 - 0.5 * kAsEps * beta);
  const int n1 = 6, n2 = 8;
  const PlateResult a = run_plate(n1, 1.0 * T_eb), b = run_plate(n2, 1.0 * T_eb);
  omp_set_num_threads(threads);
  ASSERT_GT(a.T, 0.0) << "H/dx = 6: the tip did not swing back within T_EB";
  ASSERT_GT(b.T, 0.0) << "H/dx = 8: the tip did not swing back within T_EB";
  // omega^2 = omega_inf^2 (1 - c dx/H): linear extrapolation in 1/n
  const double w1 = 1.0 / (a.T * a.T), w2 = 1.0 / (b.T * b.T);
  const double w_inf = (n2 * w2 - n1 * w1) / (n2 - n1);
  ASSERT_GT(w_inf, 0.0);
  const double T_inf = 1.0 / std::sqrt(w_inf);
  const double c = n1 * (1.0 - w1 / w_inf);
  std::printf("plate: T_EB %.5f s; H/dx %d: %zu particles, %ld steps, T/T_EB %.4f; H/dx %d: %zu particles, %ld "
              "steps, T/T_EB %.4f; extrapolated T_inf/T_EB %.4f (first-order coefficient c = %.3f); expected "
              "T_root (1 - eps beta/2)^-1/2 = %.4f T_EB (beta %.4f); min v_tip %.4f m/s (v_tip(0) %.4f)\n",
              T_eb, n1, a.n, a.steps, a.T / T_eb, n2, b.n, b.steps, b.T / T_eb, T_inf / T_eb, c, T_lim / T_eb,
              beta, b.v_min, b.v_tip0);
  EXPECT_GT(a.T, b.T) << "the period must decrease (converge) with resolution";
  EXPECT_NEAR(T_inf / T_lim, 1.0, 0.02) << "extrapolated SPH period vs the continuum period with the "
                                           "artificial-stress softening";
  EXPECT_LT(b.v_min, -0.5 * kVf * std::sqrt(mat.K() / mat.rho0)) << "the plate must swing back, not just creep";
}
