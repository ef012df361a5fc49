// T1 (docs/numerics.md §1.3, §7.3): kernel normalisation and lattice consistency of both 2D kernels, and
// the corrected velocity gradient (docs/numerics.md §2.1, §3.4): exact for a linear field, and its guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/pair_terms.hpp"
#include "sph/solver.hpp"
#include "sph_test_util.hpp"

using namespace cc::sph;

namespace {

struct LatticeSums {
  double sw = 0, gx = 0, gy = 0;           // sum V W, sum V grad_i W
  double nxx = 0, nxy = 0, nyx = 0, nyy = 0;  // N_i = sum V (x_j - x_i) (x) grad_i W_ij
};

// Sums over a perfect square lattice of spacing dx (V = dx^2) around a particle at the origin.
LatticeSums lattice_sums(KernelType k, double h_over_dx) {
  const double dx = 1.0e-3, h = h_over_dx * dx, V = dx * dx;
  const int R = static_cast<int>(std::ceil(2.0 * h_over_dx)) + 1;
  LatticeSums s;
  for (int j = -R; j <= R; ++j)
    for (int i = -R; i <= R; ++i) {
      const double rx = -i * dx, ry = -j * dx;  // r_ij = x_i - x_j with x_i = 0
      const double r = std::hypot(rx, ry);
      s.sw += V * kernel_W(k, h, r);
      if (r == 0.0) continue;
      const double dw = kernel_dWdr(k, h, r) / r;
      const double gx = dw * rx, gy = dw * ry;
      s.gx += V * gx;
      s.gy += V * gy;
      s.nxx += V * (-rx) * gx;
      s.nxy += V * (-rx) * gy;
      s.nyx += V * (-ry) * gx;
      s.nyy += V * (-ry) * gy;
    }
  return s;
}

struct TableRow { double hdx, cubic, wendland; };
// docs/numerics.md §1.3 table: lattice partition of unity sum_j V_j W_ij (interior).
const TableRow kTable[] = {{1.2, 0.9998, 1.018}, {1.3, 0.99995, 1.010}, {1.5, 1.0034, 1.005},
                           {1.7, 1.0017, 1.003}, {2.0, 0.99996, 1.0012}};

}  // namespace

// Partition of unity on the lattice within +-2 % of 1 for both kernels and all h/dx of the table,
// and equal to the tabulated value to its printed precision (5e-4 absolute).
TEST(Kernel, LatticePartitionOfUnityMatchesTable) {
  for (const auto& row : kTable) {
    const double c = lattice_sums(KernelType::CubicSpline, row.hdx).sw;
    const double w = lattice_sums(KernelType::WendlandC2, row.hdx).sw;
    EXPECT_NEAR(c, 1.0, 0.02) << "cubic h/dx = " << row.hdx;
    EXPECT_NEAR(w, 1.0, 0.02) << "wendland h/dx = " << row.hdx;
    EXPECT_NEAR(c, row.cubic, 5e-4) << "cubic h/dx = " << row.hdx;
    EXPECT_NEAR(w, row.wendland, 5e-4) << "wendland h/dx = " << row.hdx;
  }
}

// sum_j V_j grad_i W_ij = 0 on the symmetric lattice: to 1e-12 relative to 1/h (round-off only).
TEST(Kernel, LatticeGradientSumVanishes) {
  for (const auto& row : kTable)
    for (KernelType k : {KernelType::CubicSpline, KernelType::WendlandC2}) {
      const double h = row.hdx * 1.0e-3;
      const LatticeSums s = lattice_sums(k, row.hdx);
      EXPECT_LT(std::hypot(s.gx, s.gy) * h, 1e-12) << to_string(k) << " h/dx = " << row.hdx;
    }
}

// N_i = I on the lattice (docs/numerics.md §2.1 "~ I in the interior"): the diagonal is the lattice quadrature of
// int -x dW/dx dA = 1 and is not exact; measured 0.964 (Wendland, h/dx 1.2) ... 1.011 (cubic, 1.3), so
// within 4 % for h/dx < 1.5 and within 1 % for the production range h/dx >= 1.5. Off-diagonal terms
// vanish by symmetry to round-off.
TEST(Kernel, LatticeMomentMatrixIsIdentity) {
  for (const auto& row : kTable)
    for (KernelType k : {KernelType::CubicSpline, KernelType::WendlandC2}) {
      const LatticeSums s = lattice_sums(k, row.hdx);
      const double tol = row.hdx < 1.5 ? 0.04 : 0.01;
      EXPECT_NEAR(s.nxx, 1.0, tol) << to_string(k) << " h/dx = " << row.hdx;
      EXPECT_NEAR(s.nyy, 1.0, tol) << to_string(k) << " h/dx = " << row.hdx;
      EXPECT_DOUBLE_EQ(s.nxx, s.nyy);  // square-lattice symmetry
      EXPECT_LT(std::abs(s.nxy), 1e-12);
      EXPECT_LT(std::abs(s.nyx), 1e-12);
    }
}

// int W dA = 2 pi int_0^{2h} W(r) r dr = 1 to 1e-6 (composite Gauss-Legendre per unit of q, exact for
// the piecewise polynomials up to round-off). Also dW/dr = derivative of W (central differences, 1e-6).
TEST(Kernel, NormalisationAndDerivative) {
  const double xg[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, wg[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  for (KernelType k : {KernelType::CubicSpline, KernelType::WendlandC2})
    for (double h : {1.0e-5, 1.0, 3.0}) {
      const int nseg = 200;  // 100 segments per unit of q; breakpoints q = 1 and 2 are segment ends
      const double a = 2.0 * h / nseg;
      double I = 0;
      for (int s = 0; s < nseg; ++s)
        for (int g = 0; g < 3; ++g) {
          const double r = a * (s + 0.5 + 0.5 * xg[g]);
          I += 0.5 * a * wg[g] * 2.0 * std::numbers::pi * r * kernel_W(k, h, r);
        }
      EXPECT_NEAR(I, 1.0, 1e-6) << to_string(k) << " h = " << h;
      // compact support: zero at and beyond 2h (at 2h up to the rounding of q = r/h)
      const double w0 = kernel_W(k, h, 0.0);
      EXPECT_LT(std::abs(kernel_W(k, h, 2.0 * h)), 1e-12 * w0);
      EXPECT_LT(std::abs(kernel_dWdr(k, h, 2.0 * h)) * h, 1e-12 * w0);
      EXPECT_EQ(kernel_W(k, h, 2.0 * h * (1 + 1e-12)), 0.0);
      for (double q : {0.3, 0.9, 1.4, 1.8}) {
        const double r = q * h, e = 1e-6 * h;
        const double fd = (kernel_W(k, h, r + e) - kernel_W(k, h, r - e)) / (2 * e);
        EXPECT_NEAR(kernel_dWdr(k, h, r), fd, 1e-6 * std::abs(fd)) << to_string(k) << " q = " << q;
      }
    }
}

// One first step of an nx x ny block (dx = 0.1 mm; AV, artificial stress and XSPH off) with v = A x plus an
// optional kick of one particle's v_y, with the correction on or off; returns drho_i and the deviator
// S_i = dt dS_i after the step (elastic: far below yield), which carry the whole velocity gradient L_i.
namespace {
struct FirstStep {
  Field drho, sxx, syy, sxy;
  double dt = 0;
};
FirstStep first_step(bool corr, int nx, int ny, double a11, double a12, double a21, double a22,
                     std::size_t kick = ~std::size_t{0}, double kick_vy = 0.0) {
  SolverConfig cfg;
  cfg.gradient_correction = corr;
  cfg.artificial_viscosity = false;
  cfg.artificial_stress = false;
  cfg.health_every = 0;
  const double dx = 1e-4;
  const ElasticPlastic mat;
  Solver s(cfg, mat, dx, -1e-3, 3e-3, -1e-3, 3e-3);
  auto& p = s.particles();
  testutil::add_block(p, nx, ny, dx, 0.0, 0.0, mat.rho0, Body::Workpiece);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = a11 * p.x[i] + a12 * p.y[i];
    p.vy[i] = a21 * p.x[i] + a22 * p.y[i];
  }
  if (kick < p.size()) p.vy[kick] += kick_vy;
  s.initialize();
  FirstStep r;
  r.dt = s.dt();
  s.step();
  r.drho = p.drho;
  r.sxx = p.sxx;
  r.syy = p.syy;
  r.sxy = p.sxy;
  return r;
}
}  // namespace

// With the correction on, the velocity gradient of a linear field v = A x is exact wherever the guard applies
// it in full (docs/numerics.md §3.4: lambda_min(N) >= 0.5, the bulk and the flat free edges, whose
// lambda_min is 0.503), observed through the volume-form continuity rate drho_i = -rho_i tr(L_i) of the first
// step. At the four 90-degree corners (lambda_min = 0.24 <= 0.4) the guard keeps the uncorrected gradient:
// their rate equals the uncorrected run's bit for bit (fails with the former guard det N > 0.1, which
// corrected the corners, det N = 0.12: checked). The corners' 8 edge neighbours (lambda_min = 0.48) get the
// blend, closer to exact than uncorrected. Without the correction the surface is off by tens of percent.
// Tolerance 1e-9: the exact result up to the round-off of N^-1 and of the sums (observed ~1e-13).
TEST(Kernel, CorrectedGradientExactForLinearField) {
  const double a11 = 0.3, a12 = -0.7, a21 = 0.4, a22 = 0.5;  // A [1/s]
  const int nx = 12, ny = 9;
  const FirstStep on = first_step(true, nx, ny, a11, a12, a21, a22);
  const FirstStep off = first_step(false, nx, ny, a11, a12, a21, a22);
  // The pair loop saw x_half = (I + dt/2 A) x with unchanged v, so the exact gradient is
  // A (I + dt/2 A)^{-1}; its trace:
  const double dt = on.dt;
  const double b11 = 1 + 0.5 * dt * a11, b12 = 0.5 * dt * a12, b21 = 0.5 * dt * a21, b22 = 1 + 0.5 * dt * a22;
  const double det = b11 * b22 - b12 * b21;
  const double trL = (a11 * b22 - a12 * b21 + (-a21 * b12 + a22 * b11)) / det;
  const double rho0 = ElasticPlastic{}.rho0;
  const auto err = [&](const FirstStep& r, std::size_t k) { return std::abs(r.drho[k] / (-rho0 * trL) - 1.0); };
  double worst_full = 0, worst_off = 0;
  int corners = 0, blended = 0, full = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * nx + i);
      const int ei = std::min(i, nx - 1 - i), ej = std::min(j, ny - 1 - j);  // spacings from the edges
      worst_off = std::max(worst_off, err(off, k));
      if (ei == 0 && ej == 0) {  // corner: no correction
        ++corners;
        EXPECT_EQ(on.drho[k], off.drho[k]) << "corner particle " << k << " must keep the uncorrected gradient";
      } else if ((ei == 0 && ej == 1) || (ei == 1 && ej == 0)) {  // a corner's edge neighbour: the blend
        ++blended;
        EXPECT_LT(err(on, k), err(off, k)) << "particle " << k;
      } else {
        ++full;
        worst_full = std::max(worst_full, err(on, k));
      }
    }
  EXPECT_EQ(corners, 4);
  EXPECT_EQ(blended, 8);
  EXPECT_EQ(full, nx * ny - 12);
  EXPECT_LT(worst_full, 1e-9) << "corrected gradient must be exact for a linear field";
  EXPECT_GT(worst_off, 0.1) << "uncorrected gradient is expected to be truncated at the surface";
}

// A ligament two particles thick, like a chip edge: lambda_min(N) = 0.17-0.32 and det N up to 0.22 on the
// strip, so the former guard det N > 0.1 corrected it and amplified its gradient up to 1 / 0.32 = 3 times. One
// particle is kicked across the strip (dv_y = 1 m/s: a field no gradient estimate reproduces). The guard keeps
// the uncorrected L on every particle of the strip: drho and S equal the uncorrected run's bit for bit, so the
// kick's gradient stays as bounded as without the correction (fails with the former guard: checked).
TEST(Kernel, GuardKeepsTheUncorrectedGradientOnATwoParticleStrip) {
  const int nx = 12, ny = 2;
  const std::size_t kick = 5;  // bottom row, away from the ends
  const FirstStep on = first_step(true, nx, ny, 0.0, 0.0, 0.0, 0.0, kick, 1.0);
  const FirstStep off = first_step(false, nx, ny, 0.0, 0.0, 0.0, 0.0, kick, 1.0);
  double largest = 0;
  for (std::size_t k = 0; k < on.drho.size(); ++k) {
    EXPECT_EQ(on.drho[k], off.drho[k]) << "particle " << k;
    EXPECT_EQ(on.sxx[k], off.sxx[k]) << "particle " << k;
    EXPECT_EQ(on.syy[k], off.syy[k]) << "particle " << k;
    EXPECT_EQ(on.sxy[k], off.sxy[k]) << "particle " << k;
    largest = std::max(largest, std::abs(off.sxy[k]));
  }
  EXPECT_GT(largest, 0.0) << "the kick must shear the strip (else the test compares zeros)";
}

// The guard's pieces (docs/numerics.md §3.4): lambda_min of N's symmetric part, the weight's ramp, and the
// gradient for theta = 1 (L N^-1), theta = 0 (L) and between. EXPECT_EQ where the arithmetic is exact in
// binary for these inputs, else 1e-14 relative (a few roundings).
TEST(Kernel, CorrectionGuardPieces) {
  using pair::Tensor2;
  EXPECT_EQ(pair::correction_matrix_lambda_min(Tensor2{0.5, 0.0, 0.0, 1.0}), 0.5);
  EXPECT_NEAR(pair::correction_matrix_lambda_min(Tensor2{1.0, 0.5, 0.5, 1.0}), 0.5, 1e-14);
  EXPECT_EQ(pair::correction_weight(0.39, 0.4, 0.5), 0.0);
  EXPECT_EQ(pair::correction_weight(0.4, 0.4, 0.5), 0.0);
  EXPECT_NEAR(pair::correction_weight(0.45, 0.4, 0.5), 0.5, 1e-14);
  EXPECT_EQ(pair::correction_weight(0.5, 0.4, 0.5), 1.0);
  EXPECT_EQ(pair::correction_weight(1.0, 0.4, 0.5), 1.0);
  const Tensor2 l{1.0, 2.0, 3.0, 4.0};
  const Tensor2 c = pair::guarded_corrected_gradient(l, Tensor2{0.5, 0.0, 0.0, 1.0}, 0.4, 0.5, 1.0);  // L N^-1
  EXPECT_EQ(c.xx, 2.0);
  EXPECT_EQ(c.xy, 2.0);
  EXPECT_EQ(c.yx, 6.0);
  EXPECT_EQ(c.yy, 4.0);
  const Tensor2 u = pair::guarded_corrected_gradient(l, Tensor2{0.3, 0.0, 0.0, 1.0}, 0.4, 0.5, 1.0);  // L
  EXPECT_EQ(u.xx, 1.0);
  EXPECT_EQ(u.yx, 3.0);
  const Tensor2 b = pair::guarded_corrected_gradient(l, Tensor2{0.45, 0.0, 0.0, 1.0}, 0.4, 0.5, 1.0);  // half way
  EXPECT_NEAR(b.xx, 1.0 + 0.5 * (1.0 / 0.45 - 1.0), 1e-14);
  EXPECT_NEAR(b.xy, 2.0, 1e-14);
}

// The tool guard's ramp (docs/numerics.md §3.4): full correction without tool neighbours, none from the share
// s_off on, linear between, so that L changes continuously as a tool particle enters the support (W = 0 at 2h).
TEST(Kernel, CorrectionToolShareRamp) {
  EXPECT_EQ(pair::tool_share_weight(0.0, 0.1), 1.0);
  EXPECT_EQ(pair::tool_share_weight(-1e-300, 0.1), 1.0);
  EXPECT_NEAR(pair::tool_share_weight(0.025, 0.1), 0.75, 1e-15);
  EXPECT_NEAR(pair::tool_share_weight(0.05, 0.1), 0.5, 1e-15);
  EXPECT_EQ(pair::tool_share_weight(0.1, 0.1), 0.0);
  EXPECT_EQ(pair::tool_share_weight(1.0, 0.1), 0.0);
  // the blend with theta = 0.5 lies half way between L and L N^-1
  const pair::Tensor2 l{1.0, 2.0, 3.0, 4.0}, n{0.5, 0.0, 0.0, 1.0};
  const pair::Tensor2 b = pair::blended_corrected_gradient(l, n, 0.5);
  EXPECT_EQ(b.xx, 1.5);
  EXPECT_EQ(b.yx, 4.5);
  EXPECT_EQ(b.xy, 2.0);
}
