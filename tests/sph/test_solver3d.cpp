// The solver in 3D (issue 33, docs/numerics.md §11; the cluster and full pair lists, EPP, no tools so far):
// an isolated block conserves momentum to round-off and energy to the integrator's error, a rigid
// translation creates no stress, the result does not depend on the thread count (each on both lists), the
// cluster list gives the full list's rates to round-off, --precision mixed the double rates within float
// round-off, a slab periodic in z is translation invariant in z, and what 3D does not support yet is refused
// with its name. Each test says its tolerance and the mutation checked against it.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/material.hpp"
#include "sph/pair_terms.hpp"
#include "sph/solver.hpp"
#include "one_thread.hpp"

using namespace cc::sph;

namespace {
constexpr double kDx = 1e-4;

SolverConfig config3d(PairList list = PairList::Cluster) {
  SolverConfig cfg;
  cfg.pair_list = list;
  cfg.xsph_eps = 0.0;
  return cfg;
}

// An nx x ny x nz lattice block of workpiece particles, spacing kDx, filling [0, n kDx] in each direction.
void add_block3d(Particles& p, int nx, int ny, int nz, double rho0) {
  const double m = rho0 * kDx * kDx * kDx;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        p.add((i + 0.5) * kDx, (j + 0.5) * kDx, (k + 0.5) * kDx, m, rho0, Body::Workpiece);
}

std::unique_ptr<Solver> block_solver(const SolverConfig& cfg, int nx, int ny, int nz) {
  const ElasticPlastic mat;
  auto s = std::make_unique<Solver>(cfg, mat, kDx, -10 * kDx, (nx + 10) * kDx, -10 * kDx, (ny + 10) * kDx,
                                    -10 * kDx, (nz + 10) * kDx);
  add_block3d(s->particles(), nx, ny, nz, mat.rho0);
  return s;
}

// The tests that hold for every pair list the 3D solver supports run on each (Solver3D/Solver3DList.*/Cluster
// and .../Full).
class Solver3DList : public ::testing::TestWithParam<PairList> {};

// Site (i, j, k) of a lattice jittered by +-0.2 dx, with a random density (+-0.2 %), velocity (+-3 m/s) and all six
// deviatoric components (+-30 MPa); u is uniform on [-1, 1]. The draws are in one fixed order (reproducible).
template <class U, class Rng>
void add_random_particle(Particles& p, int i, int j, int k, Body b, U& u, Rng& rng) {
  const double rho = ElasticPlastic{}.rho0 * (1.0 + 2e-3 * u(rng));
  const double x = (i + 0.5 + 0.2 * u(rng)) * kDx, y = (j + 0.5 + 0.2 * u(rng)) * kDx;
  const std::size_t q = p.add(x, y, (k + 0.5 + 0.2 * u(rng)) * kDx, rho * kDx * kDx * kDx, rho, b);
  p.vx[q] = 3.0 * u(rng);
  p.vy[q] = 3.0 * u(rng);
  p.vz[q] = 3.0 * u(rng);
  p.sxx[q] = 3e7 * u(rng);
  p.syy[q] = 3e7 * u(rng);
  p.szz[q] = -(p.sxx[q] + p.syy[q]);
  p.sxy[q] = 3e7 * u(rng);
  p.sxz[q] = 3e7 * u(rng);
  p.syz[q] = 3e7 * u(rng);
}

void momentum(const Particles& p, double& px, double& py, double& pz) {
  px = py = pz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    px += p.m[i] * p.vx[i];
    py += p.m[i] * p.vy[i];
    pz += p.m[i] * p.vz[i];
  }
}
}  // namespace

// An isolated 8 x 8 x 8 block with a drift and a random velocity field of +-2 m/s (it rings and dissipates
// through the AV): sum m v stays constant to 1e-12 of sum m |v| over 200 steps (antisymmetric pair forces:
// round-off only). Checked: with the j side's S_xz taken as i's in the pair tensor the drift is 0.069.
TEST_P(Solver3DList, IsolatedBlockMomentum) {
  auto s_ptr = block_solver(config3d(GetParam()), 8, 8, 8);
  Solver& s = *s_ptr;
  auto& p = s.particles();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  double scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 1.0 + u(rng);
    p.vy[i] = -0.5 + u(rng);
    p.vz[i] = 0.25 + u(rng);
    scale += p.m[i] * std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  }
  s.initialize();
  ASSERT_EQ(s.dimension(), 3);
  double px0, py0, pz0;
  momentum(p, px0, py0, pz0);
  const double ke0 = s.budgets().kinetic;
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    s.step();
    double px, py, pz;
    momentum(p, px, py, pz);
    worst = std::max(worst, std::sqrt((px - px0) * (px - px0) + (py - py0) * (py - py0) + (pz - pz0) * (pz - pz0)) / scale);
  }
  std::printf("3D isolated: momentum drift %.3g (rel. sum m|v|), KE %.3g -> %.3g J\n", worst, ke0, s.budgets().kinetic);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(s.budgets().kinetic, 0.95 * ke0) << "the test must exercise the AV dissipation path";
  const std::size_t centre = (4 * 8 + 4) * 8 + 4;  // i = j = k = 4 of the 8 x 8 x 8 block
  EXPECT_GT(s.neighbours(centre), 100) << "an interior particle has about 4/3 pi 3^3 neighbours";
}

// The free-free axial mode v_x = 2 cos(pi x / L) m/s of a 16 x 5 x 5 bar (zero mean) with a small lateral
// one, v_z = 0.3 cos(pi z / W), rings for 2 us (about three periods of the bar mode, 2 L / c_bar ~ 0.6 us),
// at the default CFL 0.3 and at 0.15. KE + sum m e is closed to the integrator's error, which falls with dt
// at second order or faster: below 5e-3 at CFL 0.3 (measured 4.1e-3; 7.5e-4 at 0.15), and at least 3 x
// smaller at CFL 0.15 (a term missing from the budget would not fall with dt). The kinetic energy falls
// below 10 % of its start (a quarter period of the bar mode: the elastic response stores it).
// Checked: with v_z left out of the budget's kinetic energy (a 2D sum in 3D) the error is 0.034 at both CFLs.
TEST_P(Solver3DList, IsolatedBarEnergy) {
  double err[2] = {0, 0};
  for (int c = 0; c < 2; ++c) {
    SolverConfig cfg = config3d(GetParam());
    cfg.cfl = c == 0 ? 0.3 : 0.15;
    auto s_ptr = block_solver(cfg, 16, 5, 5);
    Solver& s = *s_ptr;
    auto& p = s.particles();
    const double L = 16 * kDx;
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vx[i] = 2.0 * std::cos(3.141592653589793 * p.x[i] / L);
      p.vz[i] = 0.3 * std::cos(3.141592653589793 * p.z[i] / (5 * kDx));
    }
    s.initialize();
    const double ke0 = s.budgets().kinetic;
    double ke_min = ke0;
    while (s.time() < 2.0e-6) {
      s.step();
      err[c] = std::max(err[c], s.budgets().energy_error());
      ke_min = std::min(ke_min, s.budgets().kinetic);
    }
    std::printf("3D bar, CFL %.2f: energy error %.3g over %ld steps, KE %.3g -> min %.3g J\n", cfg.cfl, err[c],
                s.step_count(), ke0, ke_min);
    EXPECT_LT(ke_min, 0.1 * ke0);
  }
  EXPECT_LT(err[0], 5e-3);
  EXPECT_LT(err[1], err[0] / 3.0) << "the energy error must fall with dt^2 (the integrator's), not stay";
}

// A rigid translation at (3, -2, 1) m/s: every relative velocity is 0, so no stress, no density change and
// no acceleration arise, and each particle moves by v t (to 1e-15 m: 100 half-step drifts, each rounding a
// coordinate of ~1e-3 m at 1e-16 relative).
// Checked: with v_x of j in place of its v_z in the relative velocity, the stress reaches 2.3e7 Pa in 50 steps.
TEST_P(Solver3DList, RigidTranslationCreatesNoStress) {
  auto s_ptr = block_solver(config3d(GetParam()), 6, 6, 6);
  Solver& s = *s_ptr;
  auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 3.0;
    p.vy[i] = -2.0;
    p.vz[i] = 1.0;
  }
  const Field z0 = p.z, x0 = p.x;
  s.initialize();
  for (int k = 0; k < 50; ++k) s.step();
  double smax = 0, dz = 0, dx = 0, rho = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (const double v : {p.sxx[i], p.syy[i], p.szz[i], p.sxy[i], p.sxz[i], p.syz[i]}) smax = std::max(smax, std::abs(v));
    dz = std::max(dz, std::abs(p.z[i] - z0[i] - 1.0 * s.time()));
    dx = std::max(dx, std::abs(p.x[i] - x0[i] - 3.0 * s.time()));
    rho = std::max(rho, std::abs(p.rho[i] / s.material().rho0 - 1.0));
  }
  EXPECT_EQ(smax, 0.0);
  EXPECT_EQ(rho, 0.0);
  EXPECT_LT(dz, 1e-15);
  EXPECT_LT(dx, 1e-15);
  EXPECT_GT(3.0 * s.time(), 1e3 * 1e-15) << "the block must have moved well beyond the tolerance";
}

// Patch test (issue 33, item 5: "a uniform stress stays uniform"): a 12 x 12 x 12 block at rest under a
// uniform stress (pressure 75 MPa from the density, all six deviatoric components 10-40 MPa, below yield) is
// stepped once. The divergence of a uniform field vanishes wherever a particle's support is complete and
// symmetric: every particle at least 2h = 3 dx inside each face keeps v = 0 and its density, its velocity
// after the step below 1e-12 of the fastest particle's (sums of ~100 terms of size |sigma| |grad W| m / rho^2:
// round-off), while the faces are pushed out by the unbalanced stress (so the test sees a non-zero field). The
// stress stays the uniform one in the interior to 1e-12 relative. Checked: with j = i + 1 left out of every 3D
// full-list row (a list that misses one side of a pair) the interior velocity is 0.137 m/s, 4.6e-2 of the
// fastest (measured without it: 2e-15 against 2.87 m/s).
TEST_P(Solver3DList, UniformStressStaysUniformInTheInterior) {
  constexpr int n = 12;
  auto s_ptr = block_solver(config3d(GetParam()), n, n, n);
  Solver& s = *s_ptr;
  auto& p = s.particles();
  const ElasticPlastic mat;
  const double rho = mat.rho0 * (1.0 + 75e6 / mat.K());
  const double S[6] = {40e6, -25e6, -15e6, 10e6, -20e6, 30e6};  // xx, yy, zz, xy, xz, yz [Pa]; trace 0
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.rho[i] = rho;
    p.sxx[i] = S[0], p.syy[i] = S[1], p.szz[i] = S[2], p.sxy[i] = S[3], p.sxz[i] = S[4], p.syz[i] = S[5];
  }
  s.initialize();
  s.step();
  const double inner_lo = 3.0 * kDx, inner_hi = (n - 3.0) * kDx;  // >= 2h (h = 1.5 dx) inside every face
  double vmax = 0, vin = 0, rho_in = 0, s_in = 0;
  int interior = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v = std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
    vmax = std::max(vmax, v);
    bool inside = true;
    for (const double c : {p.x[i], p.y[i], p.z[i]}) inside = inside && c > inner_lo && c < inner_hi;
    if (!inside) continue;
    ++interior;
    vin = std::max(vin, v);
    rho_in = std::max(rho_in, std::abs(p.rho[i] / rho - 1.0));
    const double now[6] = {p.sxx[i], p.syy[i], p.szz[i], p.sxy[i], p.sxz[i], p.syz[i]};
    for (int c = 0; c < 6; ++c) s_in = std::max(s_in, std::abs(now[c] - S[c]) / 40e6);
  }
  std::printf("3D patch: %d interior particles, max |v| %.3g m/s interior, %.3g m/s at the faces; density %.3g, "
              "stress %.3g (relative)\n", interior, vin, vmax, rho_in, s_in);
  EXPECT_EQ(interior, 6 * 6 * 6);
  EXPECT_GT(vmax, 0.0);
  EXPECT_LT(vin, 1e-12 * vmax);
  EXPECT_LT(rho_in, 1e-12);
  EXPECT_LT(s_in, 1e-12);
}

// 1 and 2 threads give the same bits (each particle gathers its own sums in list order, the cluster list's
// lanes added in lane order; the budget blocks are added in block order).
// Checked (cluster list): with the lanes of pair_loop_cluster added starting at lane omp_get_thread_num()
// (an order that depends on the thread) the bytes differ.
TEST_P(Solver3DList, ThreadCountDeterminism) {
  std::vector<double> out[2];
  for (int threads : {1, 2}) {
    const cc::test::Threads use(threads);
    auto s_ptr = block_solver(config3d(GetParam()), 7, 6, 5);
  Solver& s = *s_ptr;
    auto& p = s.particles();
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vx[i] = u(rng);
      p.vy[i] = u(rng);
      p.vz[i] = u(rng);
    }
    s.initialize();
    for (int k = 0; k < 60; ++k) s.step();
    for (std::size_t i = 0; i < p.size(); ++i)
      for (const double v : {p.x[i], p.y[i], p.z[i], p.vz[i], p.sxz[i], p.syz[i], p.rho[i]}) out[threads - 1].push_back(v);
    out[threads - 1].push_back(s.budgets().kinetic);
  }
  ASSERT_EQ(out[0].size(), out[1].size());
  EXPECT_EQ(std::memcmp(out[0].data(), out[1].data(), out[0].size() * sizeof(double)), 0);
}

// What 3D does not support yet is refused by initialize() with its name, and a 2D solver refuses 3D particles.
TEST(Solver3D, RefusesWhatItDoesNotSupport) {
  SolverConfig cfg = config3d();
  cfg.pair_list = PairList::Half;
  auto a_ptr = block_solver(cfg, 3, 3, 3);
  Solver& a = *a_ptr;
  try {
    a.initialize();
    FAIL() << "the half list in 3D must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("half pair list"), std::string::npos) << e.what();
  }
  const ElasticPlastic mat;
  Solver c(config3d(), mat, kDx, 0, 1e-3, 0, 1e-3);
  c.particles().add(1e-4, 1e-4, 1e-4, 1e-8, mat.rho0, Body::Workpiece);
  EXPECT_THROW(c.initialize(), std::invalid_argument);
}

// The gradient correction in 3D (docs/numerics.md §3.4, §11): on a 14^3 block jittered by +-0.2 dx (one
// fixed draw) with the linear velocity field v = A x and no stress, no artificial viscosity, stress or
// XSPH, one step gives S = dt 2G dev(sym A') in the interior (>= 2h + 0.2 dx from every face), where
// A' = A (I + dt/2 A)^-1 is the same field seen at the predictor's positions x + dt/2 A x (the step's
// rates are evaluated there). With the correction the 3D gradient is exact for a linear field: 1e-9 of the
// largest component (round-off of ~110-term sums and a 3 x 3 inverse; measured 6e-16). Without it the
// jittered lattice's gradient is off by far more (the control, > 1e-3; measured 0.109). Checked: with the
// correction's 3D pair sums (N) left out of the cluster lanes the corrected run gives 0.109 and fails.
TEST(Solver3D, GradientCorrectionMakesALinearFieldExact) {
  const double A[3][3] = {{30.0, 50.0, -20.0}, {10.0, -40.0, 60.0}, {-30.0, 20.0, 10.0}};  // [1/s]
  const int n = 14;
  double worst[2] = {0, 0};
  for (const bool corr : {true, false}) {
    SolverConfig cfg = config3d();
    cfg.gradient_correction = corr;
    cfg.artificial_viscosity = false;
    cfg.artificial_stress = false;
    const ElasticPlastic mat;
    Solver s(cfg, mat, kDx, -10 * kDx, (n + 10) * kDx, -10 * kDx, (n + 10) * kDx, -10 * kDx, (n + 10) * kDx);
    Particles& p = s.particles();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double m = mat.rho0 * kDx * kDx * kDx;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double x[3] = {(i + 0.5 + 0.2 * u(rng)) * kDx, (j + 0.5 + 0.2 * u(rng)) * kDx,
                               (k + 0.5 + 0.2 * u(rng)) * kDx};
          const std::size_t q = p.add(x[0], x[1], x[2], m, mat.rho0, Body::Workpiece);
          p.vx[q] = A[0][0] * x[0] + A[0][1] * x[1] + A[0][2] * x[2];
          p.vy[q] = A[1][0] * x[0] + A[1][1] * x[1] + A[1][2] * x[2];
          p.vz[q] = A[2][0] * x[0] + A[2][1] * x[1] + A[2][2] * x[2];
        }
    const Field x0 = p.x, y0 = p.y, z0 = p.z;
    s.initialize();
    s.step();
    const double dt = s.dt(), G = mat.G();
    // A' = A (I + dt/2 A)^-1, by the cofactor inverse of B = I + dt/2 A
    double B[3][3], Bi[3][3], Ap[3][3];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) B[a][b] = (a == b ? 1.0 : 0.0) + 0.5 * dt * A[a][b];
    const double det = B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1]) -
                       B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0]) +
                       B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const int a1 = (b + 1) % 3, a2 = (b + 2) % 3, b1 = (a + 1) % 3, b2 = (a + 2) % 3;
        Bi[a][b] = (B[a1][b1] * B[a2][b2] - B[a1][b2] * B[a2][b1]) / det;
      }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        Ap[a][b] = 0;
        for (int c = 0; c < 3; ++c) Ap[a][b] += A[a][c] * Bi[c][b];
      }
    const double tr = Ap[0][0] + Ap[1][1] + Ap[2][2];
    const double want[6] = {dt * 2 * G * (Ap[0][0] - tr / 3), dt * 2 * G * (Ap[1][1] - tr / 3),
                            dt * 2 * G * (Ap[2][2] - tr / 3), dt * G * (Ap[0][1] + Ap[1][0]),
                            dt * G * (Ap[0][2] + Ap[2][0]),   dt * G * (Ap[1][2] + Ap[2][1])};
    double scale = 0;
    for (const double w : want) scale = std::max(scale, std::abs(w));
    const Field* got[6] = {&p.sxx, &p.syy, &p.szz, &p.sxy, &p.sxz, &p.syz};
    const double lo = (3 * 1.5 + 0.2) * kDx, hi = n * kDx - lo;  // 2h + jitter from every face (h = 1.5 dx)
    int interior = 0;
    for (std::size_t q = 0; q < p.size(); ++q) {
      if (!(x0[q] >= lo && x0[q] <= hi && y0[q] >= lo && y0[q] <= hi && z0[q] >= lo && z0[q] <= hi)) continue;
      ++interior;
      for (int c = 0; c < 6; ++c)
        worst[corr ? 0 : 1] = std::max(worst[corr ? 0 : 1], std::abs((*got[c])[q] - want[c]) / scale);
    }
    ASSERT_GT(interior, 20) << "the test needs interior particles";
  }
  std::printf("3D linear field, interior: |S - S_exact| / |S_exact| %.3g with the correction, %.3g without\n",
              worst[0], worst[1]);
  EXPECT_LT(worst[0], 1e-9);
  EXPECT_GT(worst[1], 1e-3);
}

// The gradient correction's tool share in 3D (Solver::update_tool_share, docs/numerics.md §3.4): a workpiece
// particle at the centre of a 9^3 lattice of tool particles has s = sum_j V_j W_ij over its tool neighbours
// = (the lattice's kernel sum, 1 to a few 1e-3) - V_i W(0) = 1 - dx^3 / (pi h^3) = 0.906 at h = 1.5 dx; to 1 %
// (the lattice sum's deviation from 1). Checked: with the 2D kernel normalisation (kernel_W's default dim)
// s is 1.9e-4 and the test fails.
TEST(Solver3D, ToolShareIsTheToolsKernelSum) {
  SolverConfig cfg = config3d();
  cfg.gradient_correction = true;
  const ElasticPlastic mat;
  const int n = 9;
  Solver s(cfg, mat, kDx, -10 * kDx, (n + 10) * kDx, -10 * kDx, (n + 10) * kDx, -10 * kDx, (n + 10) * kDx);
  Particles& p = s.particles();
  const double m = mat.rho0 * kDx * kDx * kDx;
  std::size_t centre = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const bool c = i == n / 2 && j == n / 2 && k == n / 2;
        const std::size_t q =
            p.add((i + 0.5) * kDx, (j + 0.5) * kDx, (k + 0.5) * kDx, m, mat.rho0, c ? Body::Workpiece : Body::Tool);
        if (c) centre = q;
      }
  s.initialize();
  s.step();
  const double expected = 1.0 - 1.0 / (std::numbers::pi * 1.5 * 1.5 * 1.5);
  EXPECT_NEAR(s.tool_share(centre), expected, 0.01 * expected) << "tool share " << s.tool_share(centre);
}

// Adiabatic heating in 3D (--thermal adiabatic, docs/numerics.md §2.7): a jittered 8^3 block with random
// velocities of +-60 m/s (one face fixed) flows plastically within 60 steps. For EPP each increment heats a
// particle by dT = chi sigma_y d_eps / (rho^{n+1} c), so T - T0 = chi sigma_y eps_p / (rho c) with rho the
// particle's density over its history: within the density's range over the run (each particle's
// |rho/rho0 - 1| here < 3 %; the tolerance 5 %). The heat budget's plastic heat is the change of the heat
// content sum m c T to round-off (1e-9 relative). JC (with damage, its failure strain lowered to about 0.35 %
// so that particles fail within the run) the same budget identity, T never below T_room, and every failed
// particle (D >= 1) carries no deviator (docs/numerics.md §5.2). Checked: without the 3D corrector's dq_plastic the budget identity fails (plastic heat 0).
TEST(Solver3D, AdiabaticHeatingAndJohnsonCook) {
  for (const bool jc : {false, true}) {
    SolverConfig cfg = config3d();
    cfg.thermal = ThermalMode::Adiabatic;
    if (jc) {
      cfg.material = MaterialModel::JohnsonCook;
      cfg.damage = DamageModel::JohnsonCook;
      cfg.jc_damage.D1 = 0.003;  // a failure strain of about 0.35 %, so that particles fail within the run
      cfg.jc_damage.D2 = 0.0;
    }
    const ElasticPlastic mat;
    const int n = 8;
    Solver s(cfg, mat, kDx, -10 * kDx, (n + 10) * kDx, -10 * kDx, (n + 10) * kDx, -10 * kDx, (n + 10) * kDx);
    Particles& p = s.particles();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const std::size_t q = p.add((i + 0.5 + 0.2 * u(rng)) * kDx, (j + 0.5 + 0.2 * u(rng)) * kDx,
                                      (k + 0.5 + 0.2 * u(rng)) * kDx, mat.rho0 * kDx * kDx * kDx, mat.rho0,
                                      i == 0 ? Body::Fixed : Body::Workpiece);
          if (i > 0) {
            p.vx[q] = 60.0 * u(rng);
            p.vy[q] = 60.0 * u(rng);
            p.vz[q] = 60.0 * u(rng);
          }
        }
    s.initialize();
    for (int k = 0; k < 60; ++k) s.step();
    s.update_budgets();
    const Budgets& b = s.budgets();
    ASSERT_GT(b.heat_plastic, 0.0) << (jc ? "JC" : "EPP");
    EXPECT_NEAR(b.heat_content - b.heat_content0, b.heat_plastic, 1e-9 * b.heat_plastic) << (jc ? "JC" : "EPP");
    const double T0 = jc ? cfg.jc.T_room : cfg.heat.T0;
    int plastic = 0, failed = 0;
    double worst = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_GE(p.T[i], T0) << i;
      if (jc) {
        if (p.damage[i] >= 1.0) {
          ++failed;
          for (const double c : {p.sxx[i], p.syy[i], p.szz[i], p.sxy[i], p.sxz[i], p.syz[i]}) EXPECT_EQ(c, 0.0) << i;
        }
        continue;
      }
      if (p.eps_p[i] < 1e-3) continue;
      ++plastic;
      const double want = cfg.heat.chi * mat.sigma_y * p.eps_p[i] / (mat.rho0 * cfg.heat.c_wp);
      worst = std::max(worst, std::abs((p.T[i] - T0) - want) / want);
    }
    if (!jc) {
      EXPECT_GT(plastic, 50) << "the test needs plastic flow";
      EXPECT_LT(worst, 0.05);
      std::printf("3D EPP adiabatic: %d plastic particles, |T - T0 - chi sy eps_p / (rho0 c)| up to %.3g of it\n",
                  plastic, worst);
    } else {
      EXPECT_GT(failed, 10) << "the test needs failed particles";
      double dmax = 0, emax = 0;
      for (std::size_t i = 0; i < p.size(); ++i) dmax = std::max(dmax, p.damage[i]), emax = std::max(emax, p.eps_p[i]);
      std::printf("3D JC: %d failed particles, max damage %.3g, max eps_p %.3g\n", failed, dmax, emax);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Solver3D, Solver3DList, ::testing::Values(PairList::Cluster, PairList::Full),
                         [](const ::testing::TestParamInfo<PairList>& i) {
                           return std::string(i.param == PairList::Cluster ? "Cluster" : "Full");
                         });

// The cluster list (with its bounding-box skip) gives the full list's rates to round-off: one step from a
// jittered 7 x 6 x 5 block (+-0.2 dx, one face of fixed particles) with random velocities (+-3 m/s), densities
// (+-0.2 %) and all six deviatoric components (+-30 MPa, below the yield stress), XSPH and the artificial
// stress on. Both lists evaluate the same pair terms (add_pair_terms) on the same pairs (beyond 2h and
// outside a skipped box the terms are exact zeros); only the order of the ~110 terms of each sum differs
// (the full list's simd partial sums, the cluster lanes' sums added in lane order). Two orders of N terms
// differ by at most 2 (N - 1) 2^-53 sum_j |t_j| = 2.4e-14 sum_j |t_j|; the tolerance is 1e-12 of the largest
// |rate| over the block (the observed difference is printed), i.e. it allows sum_j |t_j| up to 40 times the
// largest rate. The stresses S^n + dt dS/dt after the step: 1e-12 of the largest increment dt |dS/dt| plus
// the rounding of the sum, 4 ulp of the largest |S|; the positions (which carry the XSPH correction) 4 ulp.
// Checked: with the 3D cluster boxes written at the 2D stride (kBoxSize<3> = 4 in sph/solver_pairs.cpp, so
// a box is the neighbour's x and y bounds) the cluster list skips clusters inside the support and a_x, a_z
// differ by 0.3-1 of the largest rate; with Solver::cluster_boxes leaving z_min, z_max at 0 the same.
TEST(Solver3D, ClusterRatesEqualFullRates) {
  struct Out {
    Field ax, ay, az, drho, de, xsx, s[6], s0[6];
  };
  Out out[2];
  const PairList lists[2] = {PairList::Full, PairList::Cluster};
  for (int c = 0; c < 2; ++c) {
    SolverConfig cfg = config3d(lists[c]);
    cfg.xsph_eps = 0.5;
    const ElasticPlastic mat;
    const int nx = 7, ny = 6, nz = 5;
    Solver s(cfg, mat, kDx, -10 * kDx, (nx + 10) * kDx, -10 * kDx, (ny + 10) * kDx, -10 * kDx, (nz + 10) * kDx);
    Particles& p = s.particles();
    std::mt19937_64 rng(33);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          add_random_particle(p, i, j, k, i == 0 ? Body::Fixed : Body::Workpiece, u, rng);
    Out& o = out[c];
    const Field* st[6] = {&p.sxx, &p.syy, &p.szz, &p.sxy, &p.sxz, &p.syz};
    for (int k = 0; k < 6; ++k) o.s0[k] = *st[k];
    s.initialize();
    s.step();
    o.ax = p.ax;
    o.ay = p.ay;
    o.az = p.az;
    o.drho = p.drho;
    o.de = p.de;
    o.xsx = p.x;  // the positions carry the XSPH correction of the step
    for (int k = 0; k < 6; ++k) o.s[k] = *st[k];
    if (c == 1) {
      EXPECT_GT(s.cluster_skip_fraction(), 0.0) << "the test must exercise the box skip";
    }
  }
  const auto worst = [](const Field& a, const Field& b, double& scale) {
    double d = 0;
    scale = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      d = std::max(d, std::abs(a[i] - b[i]));
      scale = std::max(scale, std::abs(a[i]));
    }
    return d;
  };
  const char* names[5] = {"ax", "ay", "az", "drho", "de"};
  const Field* fa[5] = {&out[0].ax, &out[0].ay, &out[0].az, &out[0].drho, &out[0].de};
  const Field* fb[5] = {&out[1].ax, &out[1].ay, &out[1].az, &out[1].drho, &out[1].de};
  for (int k = 0; k < 5; ++k) {
    double scale = 0;
    const double d = worst(*fa[k], *fb[k], scale);
    std::printf("3D cluster vs full: %-4s max |diff| %.3g of the largest |rate| %.3g\n", names[k], d / scale, scale);
    ASSERT_GT(scale, 0.0) << names[k];
    EXPECT_LE(d, 1e-12 * scale) << names[k];
  }
  double scale = 0;
  const double dxs = worst(out[0].xsx, out[1].xsx, scale);
  EXPECT_LE(dxs, 4 * std::ldexp(1.0, -52) * scale) << "positions after the step (XSPH)";
  for (int k = 0; k < 6; ++k) {
    double smax = 0, inc = 0;
    const double d = worst(out[0].s[k], out[1].s[k], smax);
    for (std::size_t i = 0; i < out[0].s[k].size(); ++i) inc = std::max(inc, std::abs(out[0].s[k][i] - out[0].s0[k][i]));
    std::printf("3D cluster vs full: S component %d max |diff| %.3g Pa (largest increment %.3g Pa, |S| <= %.3g Pa)\n",
                k, d, inc, smax);
    ASSERT_GT(inc, 0.0) << "stress component " << k;
    EXPECT_LE(d, 1e-12 * inc + 4 * std::ldexp(1.0, -52) * smax) << "stress component " << k;
  }
}

namespace {
// An nx x ny x nz lattice of workpiece particles at ((i + 0.5) dx, (j + 0.5) dx, (k + 0.995) dx) (the top layer
// 0.005 dx below z = nz dx) under the uniform plane-strain motion v_x = e (x - xc) + g (y - yc),
// v_y = -e (y - yc), e = 2e4 /s, g = 1e4 /s, with a uniform drift v_z = 10 m/s and a uniform plane-strain
// deviatoric stress (S_xx, S_yy, S_zz, S_xy) = (20, -8, -12, 5) MPa; periodic in z with period nz dx if
// `periodic` (the domain's z range [0, nz dx)), else a free slab.
std::unique_ptr<Solver> plane_strain_slab(int nx, int ny, int nz, bool periodic) {
  SolverConfig cfg = config3d(PairList::Cluster);
  cfg.xsph_eps = 0.5;
  cfg.periodic_z = periodic;
  const ElasticPlastic mat;
  auto s = std::make_unique<Solver>(cfg, mat, kDx, -10 * kDx, (nx + 10) * kDx, -10 * kDx, (ny + 10) * kDx,
                                    periodic ? 0.0 : -10 * kDx, periodic ? nz * kDx : (nz + 10) * kDx);
  Particles& p = s->particles();
  const double m = mat.rho0 * kDx * kDx * kDx, xc = 0.5 * nx * kDx, yc = 0.5 * ny * kDx;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = (i + 0.5) * kDx, y = (j + 0.5) * kDx;
        const std::size_t q = p.add(x, y, (k + 0.995) * kDx, m, mat.rho0, Body::Workpiece);
        p.vx[q] = 2e4 * (x - xc) + 1e4 * (y - yc);
        p.vy[q] = -2e4 * (y - yc);
        p.vz[q] = 10.0;
        p.sxx[q] = 2e7;
        p.syy[q] = -8e6;
        p.szz[q] = -1.2e7;
        p.sxy[q] = 5e6;
      }
  return s;
}
}  // namespace

// Periodic z (SolverConfig::periodic_z): a slab periodic in z under a uniform plane-strain motion and stress
// (plane_strain_slab, 8 x 8 x 10, Lz = 10 dx: 3 layers of cells of the list radius 3.3 dx) is translation
// invariant in z: after 12 steps (the top layer has crossed z = Lz, so the grid has mapped it to its image
// at the bottom) the rates a_x, a_y, drho/dt, de/dt of the particles (i, j, k) are those of (i, j, 0) for
// every layer k, and a_z and the stresses S_xz, S_yz vanish, to round-off: the sums of a layer and of layer 0
// are the same terms in another order (their neighbours' images come in another candidate order) with dz
// rounded at another |z|, which the test ClusterRatesEqualFullRates bounds by 1e-12 of the largest |rate|
// (observed: up to 2e-13 after 12 steps, as the state's own round-off adds up; a_z 3e-14 of |a|). And after
// one step the periodic slab's rates equal those of the middle layer (k = 9, 9 dx from either face, beyond
// the support) of a free slab 19 layers thick, to the same tolerance (observed 1e-15 - 3e-15): the images
// are the free slab's neighbours.
// Checked: with the minimum image left out of the pair terms (dz = z_i - z_j in position_difference,
// sph/solver_pairs.cpp) the rates differ by 0.17 - 1 of the largest rate, and a_z reaches 0.16 of |a|; with
// the grid's layers not wrapped (NeighbourGrid::for_each_candidate) or the minimum image left out of the
// list's distance (NeighbourList::distance2) the list misses the pairs across z = 0 = Lz and the test fails.
TEST(Solver3D, PeriodicZIsTranslationInvariant) {
  const int nx = 8, ny = 8, nz = 10;
  auto per = plane_strain_slab(nx, ny, nz, true);
  Particles& p = per->particles();
  per->initialize();
  // one step: against the free slab's middle layer
  per->step();
  {
    const int nzw = 19, km = 9;
    auto wide = plane_strain_slab(nx, ny, nzw, false);
    wide->initialize();
    wide->step();
    const Particles& w = wide->particles();
    const Field* a[4] = {&p.ax, &p.ay, &p.drho, &p.de};
    const Field* b[4] = {&w.ax, &w.ay, &w.drho, &w.de};
    for (int f = 0; f < 4; ++f) {
      double scale = 0, d = 0;
      for (std::size_t i = 0; i < a[f]->size(); ++i) scale = std::max(scale, std::abs((*a[f])[i]));
      ASSERT_GT(scale, 0.0) << "field " << f;
      for (int k = 0; k < nz; ++k)
        for (int q = 0; q < nx * ny; ++q)
          d = std::max(d, std::abs((*a[f])[static_cast<std::size_t>(k * nx * ny + q)] -
                                   (*b[f])[static_cast<std::size_t>(km * nx * ny + q)]));
      std::printf("periodic z vs the free slab's middle: field %d max |diff| %.3g of the largest |rate| %.3g\n", f,
                  d / scale, scale);
      EXPECT_LE(d, 1e-12 * scale) << "field " << f;
    }
  }
  for (int s = 1; s < 12; ++s) per->step();
  double zmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) zmax = std::max(zmax, p.z[i]);
  ASSERT_GT(zmax, nz * kDx) << "the top layer must have crossed z = Lz";
  const Field* a[4] = {&p.ax, &p.ay, &p.drho, &p.de};
  for (int f = 0; f < 4; ++f) {
    double scale = 0, d = 0;
    for (std::size_t i = 0; i < a[f]->size(); ++i) scale = std::max(scale, std::abs((*a[f])[i]));
    ASSERT_GT(scale, 0.0) << "field " << f;
    for (int k = 1; k < nz; ++k)
      for (int q = 0; q < nx * ny; ++q)
        d = std::max(d, std::abs((*a[f])[static_cast<std::size_t>(k * nx * ny + q)] - (*a[f])[static_cast<std::size_t>(q)]));
    std::printf("periodic z, layers vs layer 0: field %d max |diff| %.3g of the largest |rate| %.3g\n", f, d / scale,
                scale);
    EXPECT_LE(d, 1e-12 * scale) << "field " << f;
  }
  double amax = 0, az = 0, smax = 0, sz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    amax = std::max({amax, std::abs(p.ax[i]), std::abs(p.ay[i])});
    az = std::max(az, std::abs(p.az[i]));
    smax = std::max({smax, std::abs(p.sxx[i]), std::abs(p.syy[i]), std::abs(p.sxy[i])});
    sz = std::max({sz, std::abs(p.sxz[i]), std::abs(p.syz[i])});
  }
  std::printf("periodic z: |a_z| <= %.3g of |a|, |S_xz|, |S_yz| <= %.3g of |S|\n", az / amax, sz / smax);
  EXPECT_LE(az, 1e-12 * amax);
  EXPECT_LE(sz, 1e-12 * smax);
  const ElasticPlastic mat;
  SolverConfig cfg = config3d();
  cfg.periodic_z = true;
  try {
    Solver narrow(cfg, mat, kDx, 0, 1e-3, 0, 1e-3, 0, 9 * kDx);  // 9 dx < 3 x 3.3 dx
    FAIL() << "a period below 3 (2h + skin h) must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("periodic z"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Solver(cfg, mat, kDx, 0, 1e-3, 0, 1e-3), std::invalid_argument) << "periodic z is 3D only";
}

namespace {
// --precision mixed in 3D: a jittered 7 x 6 x 5 workpiece block (+-0.2 dx) with random velocities (+-3 m/s),
// densities (+-0.2 %) and all six deviatoric components (+-30 MPa).
void set_up_mixed3d(Solver& s) {
  const ElasticPlastic mat;
  Particles& p = s.particles();
  std::mt19937_64 rng(35);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 7; ++i)
        add_random_particle(p, i, j, k, Body::Workpiece, u, rng);
}

// The rates a_x, a_y, a_z, drho/dt, de/dt, the XSPH x and y corrections and the stress rates xx, yy, xy, zz
// (those the solver's state_arrays() names) after one step of dt = 1e-13 s (the pair loop sees the initial
// state to 1e-7 relative).
constexpr int kRates3 = 11;
void one_step3d(SolverConfig cfg, std::vector<double> (&out)[kRates3]) {
  const ElasticPlastic mat;
  cfg.xsph_eps = 0.5;
  cfg.dt_override = 1e-13;
  cfg.health_every = 1000000;
  Solver s(cfg, mat, kDx, -10 * kDx, 17 * kDx, -10 * kDx, 16 * kDx, -10 * kDx, 15 * kDx);
  set_up_mixed3d(s);
  s.initialize();
  s.step();
  const Particles& p = s.particles();
  out[0].assign(p.ax.begin(), p.ax.end());
  out[1].assign(p.ay.begin(), p.ay.end());
  out[2].assign(p.az.begin(), p.az.end());
  out[3].assign(p.drho.begin(), p.drho.end());
  out[4].assign(p.de.begin(), p.de.end());
  const char* names[6] = {"xsph_x", "xsph_y", "dsxx", "dsyy", "dsxy", "dszz"};
  for (auto& [name, f] : s.state_arrays())
    for (int k = 0; k < 6; ++k)
      if (std::string(name) == names[k]) out[5 + k].assign(f->begin(), f->end());
}

// The scale S of each rate per particle (the bound of tests/sph/test_precision.cpp in 3D): the sum over
// neighbours of the magnitudes of every product that enters the term, without cancellation, from the
// initial state in double; the stress rates from the magnitudes |L|_ab = sum_j V_j |dv_a| |g_b| through the
// 3D Jaumann rate with every term taken in magnitude (the rate is double; only L carries float round-off).
void magnitudes3d(SolverConfig cfg, std::vector<double> (&S)[kRates3]) {
  cfg.xsph_eps = 0.5;  // as one_step3d
  const ElasticPlastic mat;
  Solver s(cfg, mat, kDx, -10 * kDx, 17 * kDx, -10 * kDx, 16 * kDx, -10 * kDx, 15 * kDx);
  set_up_mixed3d(s);
  const Particles& p = s.particles();
  const std::size_t n = p.size();
  const double h = cfg.h_over_dx * kDx, K = mat.K(), G = mat.G();
  const double wdx = kernel_W(cfg.kernel, h, kDx, 3), eta2h2 = cfg.av_eta * cfg.av_eta * h * h;
  std::vector<pair::Sym3> sig(n), art(n);
  std::vector<double> c(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double pr = pressure_linear(K, mat.rho0, p.rho[i]);
    sig[i] = {p.sxx[i] - pr, p.syy[i] - pr, p.szz[i] - pr, p.sxy[i], p.sxz[i], p.syz[i]};
    art[i] = pair::artificial_stress_tensor(cfg.as_eps, p.rho[i], sig[i]);
    c[i] = std::sqrt(K / p.rho[i]);
  }
  for (auto& v : S) v.assign(n, 0.0);
  const auto abs_sym = [](const pair::Sym3& a) {
    return pair::Sym3{std::abs(a.xx), std::abs(a.yy), std::abs(a.zz), std::abs(a.xy), std::abs(a.xz), std::abs(a.yz)};
  };
  for (std::size_t i = 0; i < n; ++i) {
    double L[3][3] = {};  // sums of |V_j dv_a g_b|
    const pair::Sym3 si = abs_sym(sig[i]), ri = abs_sym(art[i]);
    for (std::size_t j = 0; j < n; ++j) {
      const double d[3] = {p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]};
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (j == i || r >= 2.0 * h) continue;
      const double F = std::abs(kernel_dWdr(cfg.kernel, h, r, 3)) / r;
      const double g[3] = {std::abs(F * d[0]), std::abs(F * d[1]), std::abs(F * d[2])};
      const double dv[3] = {std::abs(p.vx[j] - p.vx[i]), std::abs(p.vy[j] - p.vy[i]), std::abs(p.vz[j] - p.vz[i])};
      const double inv_rr = 1.0 / (p.rho[i] * p.rho[j]), w = kernel_W(cfg.kernel, h, r, 3);
      const double fas = std::pow(w / wdx, cfg.as_n);
      const double mu = h * (dv[0] * std::abs(d[0]) + dv[1] * std::abs(d[1]) + dv[2] * std::abs(d[2])) / (r * r + eta2h2);
      const double pi = (cfg.av_alpha * 0.5 * (c[i] + c[j]) * mu + cfg.av_beta * mu * mu) / (0.5 * (p.rho[i] + p.rho[j]));
      const pair::Sym3 sj = abs_sym(sig[j]), rj = abs_sym(art[j]);
      const auto comp = [&](double a, double b, double ra, double rb, double visc) {
        return (a + b) * inv_rr + fas * (ra + rb) + visc;
      };
      const double A[3][3] = {
          {comp(si.xx, sj.xx, ri.xx, rj.xx, pi), comp(si.xy, sj.xy, ri.xy, rj.xy, 0), comp(si.xz, sj.xz, ri.xz, rj.xz, 0)},
          {0, comp(si.yy, sj.yy, ri.yy, rj.yy, pi), comp(si.yz, sj.yz, ri.yz, rj.yz, 0)},
          {0, 0, comp(si.zz, sj.zz, ri.zz, rj.zz, pi)}};
      const auto a = [&](int r_, int c_) { return r_ <= c_ ? A[r_][c_] : A[c_][r_]; };
      double f[3], work = 0;
      for (int r_ = 0; r_ < 3; ++r_) f[r_] = a(r_, 0) * g[0] + a(r_, 1) * g[1] + a(r_, 2) * g[2];
      const double mj = p.m[j], vj = mj / p.rho[j];
      for (int q = 0; q < 3; ++q) {
        S[q][i] += mj * f[q];
        work += dv[q] * f[q];
        for (int b = 0; b < 3; ++b) L[q][b] += vj * dv[q] * g[b];
      }
      S[4][i] += 0.5 * mj * work;  // conjugate share 1/2 between workpiece particles
      S[5][i] += cfg.xsph_eps * mj * w / (0.5 * (p.rho[i] + p.rho[j])) * dv[0];
      S[6][i] += cfg.xsph_eps * mj * w / (0.5 * (p.rho[i] + p.rho[j])) * dv[1];
      if (cfg.continuity == ContinuityForm::Mass) S[3][i] += mj * (dv[0] * g[0] + dv[1] * g[1] + dv[2] * g[2]);
    }
    const double tr = L[0][0] + L[1][1] + L[2][2];
    if (cfg.continuity == ContinuityForm::Volume) S[3][i] = p.rho[i] * tr;
    const auto W = [&](int a_, int b_) { return 0.5 * (L[a_][b_] + L[b_][a_]); };  // bounds |D_ab| and |W_ab|
    const double Sxx = std::abs(p.sxx[i]), Syy = std::abs(p.syy[i]);
    const double Sxy = std::abs(p.sxy[i]), Sxz = std::abs(p.sxz[i]), Syz = std::abs(p.syz[i]);
    S[7][i] = 2.0 * G * (L[0][0] + tr / 3.0) + 2.0 * (W(0, 1) * Sxy + W(0, 2) * Sxz);
    S[8][i] = 2.0 * G * (L[1][1] + tr / 3.0) + 2.0 * (W(1, 2) * Syz + W(0, 1) * Sxy);
    S[9][i] = 2.0 * G * W(0, 1) + W(0, 1) * (Syy + Sxx) + W(0, 2) * Syz + W(1, 2) * Sxz;
    S[10][i] = 2.0 * G * (L[2][2] + tr / 3.0) + 2.0 * (W(0, 2) * Sxz + W(1, 2) * Syz);
  }
}
}  // namespace

// --precision mixed in 3D (docs/numerics.md §10, §11): the float pair terms of the 3D gathers differ from
// double by their round-off only, |mixed - double| <= k u S with u = 2^-24, k = 64 and S the sum of the
// magnitudes of each term's products (magnitudes3d; the bound of tests/sph/test_precision.cpp, whose
// header derives k: about 30 roundings from an input to a term, the 3D dot products add one), on the
// cluster and full lists and both continuity forms. The worst ratio is printed. (S_xz, S_yz and the XSPH
// z correction are not in state_arrays(); they come from the same L and the same add_pair_terms.)
// Checked: with the float kernel gradient factor W'/r rounded to bfloat16 (its low 16 bits masked) in the 3D
// pair_core, the worst ratios of a_x, a_y, a_z, drho/dt, de/dt and the stress rates are 1.8e4 - 4.4e4 (the
// XSPH corrections, which do not use W'/r, stay at 3 - 4). The unmutated worst ratios are 0.95 - 1.6
// (XSPH up to 4).
TEST(Solver3D, MixedRatesEqualDoubleWithinFloatRoundOff) {
  const cc::test::OneThread one;
  const double kU = 0x1p-24, kK = 64.0;
  const char* names[kRates3] = {"ax", "ay", "az", "drho", "de", "xsph_x", "xsph_y", "dsxx", "dsyy", "dsxy", "dszz"};
  for (const PairList list : {PairList::Cluster, PairList::Full})
    for (const ContinuityForm form : {ContinuityForm::Volume, ContinuityForm::Mass}) {
      SCOPED_TRACE(std::string(list == PairList::Cluster ? "cluster" : "full") + " list, " +
                   (form == ContinuityForm::Volume ? "volume" : "mass") + " form");
      SolverConfig cfg = config3d(list);
      cfg.continuity = form;
      std::vector<double> d[kRates3], f[kRates3], S[kRates3];
      one_step3d(cfg, d);
      cfg.precision = Precision::Mixed;
      one_step3d(cfg, f);
      magnitudes3d(cfg, S);
      bool differs = false;
      for (int q = 0; q < kRates3; ++q) {
        ASSERT_EQ(d[q].size(), f[q].size()) << names[q];
        ASSERT_EQ(d[q].size(), S[q].size()) << names[q];
        double w = 0;
        for (std::size_t i = 0; i < d[q].size(); ++i) w = std::max(w, std::abs(d[q][i] - f[q][i]) / (kU * S[q][i]));
        std::printf("  3D %s %s %-6s worst |mixed - double| / (u S) = %.3g (bound k = %g)\n",
                    list == PairList::Cluster ? "cluster" : "full", form == ContinuityForm::Volume ? "volume" : "mass",
                    names[q], w, kK);
        EXPECT_LE(w, kK) << names[q];
        differs |= w > 0.0;
      }
      EXPECT_TRUE(differs) << "mixed gave the double bits: the float instantiation did not run";
    }
}
