// Heat conduction (issue 17; sph/thermal.hpp, docs/numerics.md §2.8): the Cleary-Monaghan SPH Laplacian in the
// pair loops, the SPH tool's own conduction, the integration of T, and what --thermal off leaves out.
// The blocks below are at rest with zero stress and rho = rho0, so their mechanics stays exactly static
// (p = 0, no velocity, no artificial stress) and only the temperature evolves; a step longer than the
// mechanical CFL step (dt_override) is then safe and only the conduction limit matters.
#include <gtest/gtest.h>

#include "tests/one_thread.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "sph/material_jc.hpp"
#include "sph/solver.hpp"
#include "sph/thermal.hpp"

using namespace cc::sph;

namespace {

using cc::test::OneThread;

SolverConfig conduction_config(PairList pl = PairList::Half) {
  SolverConfig cfg;
  cfg.thermal = ThermalMode::Conduction;
  cfg.xsph_eps = 0.0;
  cfg.pair_list = pl;
  return cfg;
}

double heat_content(const Solver& s) { return s.budgets().heat_content; }

}  // namespace

// The pair term is antisymmetric bit for bit: Q_ji computed from j's side is exactly -Q_ij, because the
// product V_i V_j k (T_i - T_j) F r^2/(r^2 + eta^2) changes only the sign of T_i - T_j when i and j swap
// (and the loops give j minus the very number they add to i). Checked on random values.
TEST(Conduction, PairTermIsAntisymmetric) {
  double s = 0.1234;
  for (int k = 0; k < 1000; ++k) {
    auto rnd = [&s] { s = std::fmod(s * 9301.0 + 0.49297, 1.0); return s; };
    const double vi = 1e-10 * (0.5 + rnd()), vj = 1e-10 * (0.5 + rnd()), kij = 50 + 200 * rnd();
    const double Ti = 300 + 500 * rnd(), Tj = 300 + 500 * rnd(), F = -1e12 * rnd(), r2 = 1e-10 * rnd();
    const double qij = pair::conduction_heat_flow(vi, vj, kij, Ti, Tj, F, r2, 1e-12);
    const double qji = pair::conduction_heat_flow(vj, vi, kij, Tj, Ti, F, r2, 1e-12);
    EXPECT_EQ(qij, -qji) << k;
    EXPECT_LE(qij * (Ti - Tj), 0.0);  // heat flows from hot to cold
  }
  EXPECT_DOUBLE_EQ(pair::pair_conductivity(121.0, 121.0), 242.0);  // 2k for one material
}

// An isolated block with a hot spot: conduction only moves heat, so sum m c T stays constant. The update
// T^{n+1} = T^n + dt qdot / (m c) conserves it exactly up to round-off when sum qdot = 0 pair by pair;
// 1e-10 relative over 10^4 steps allows ~1e-14 per step. The hot spot must also have spread (its peak rise
// halved), so that a Laplacian that moves no heat fails. All three pair loops.
TEST(Conduction, IsolatedBlockConservesHeat) {
  OneThread one;
  for (const PairList pl : {PairList::Half, PairList::Full, PairList::Cluster}) {
    const double dx = 1e-5;
    const ElasticPlastic mat;
    Solver s(conduction_config(pl), mat, dx, -5 * dx, 25 * dx, -5 * dx, 25 * dx);
    Particles& p = s.particles();
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) p.add((i + 0.5) * dx, (j + 0.5) * dx, mat.rho0 * dx * dx, mat.rho0, Body::Workpiece);
    p.T.assign(p.size(), 300.0);
    for (int j = 8; j < 12; ++j)
      for (int i = 8; i < 12; ++i) p.T[static_cast<std::size_t>(20 * j + i)] = 800.0;
    s.initialize();
    const double H0 = heat_content(s);
    for (int n = 0; n < 10000; ++n) s.step();
    s.update_budgets();
    const double H1 = heat_content(s);
    const double peak = *std::max_element(p.T.begin(), p.T.end());
    std::printf("%s list: H drift %.3e relative, peak rise %.1f K (was 500 K), t = %.3g s\n",
                pl == PairList::Half ? "half" : pl == PairList::Full ? "full" : "cluster", std::abs(H1 - H0) / H0, peak - 300.0, s.time());
    EXPECT_LT(std::abs(H1 - H0) / H0, 1e-10);
    EXPECT_LT(peak - 300.0, 250.0);
    EXPECT_LT(s.budgets().heat_error(), 1e-10);  // the solver's own budget (nothing made: relative to H0)
  }
}

namespace {

// 1D transient conduction into a semi-infinite block after a step of its surface temperature:
// T(x, t) = T0 + (Ts - T0) erfc(x / (2 sqrt(alpha t))), alpha = k/(rho c). The block x in (0, 1.6 mm) is
// 2.4 mm high (free top and bottom: the probe rows sit 1.2 mm from them, far beyond the diffusion length
// 0.25 mm). The surface x = 0 is a Dirichlet boundary by 4 columns of ghost particles at x < 0 that mirror the
// block: T(-x) = 2 Ts - T(x) after every step, with no lagged rate (the predictor keeps them). (Holding the
// ghosts at Ts instead puts the effective surface about dx/2 inside the block: measured 6.5 % and 3.3 % of
// Ts - T0 at the two resolutions, a first-order error of the test's boundary, not of the Laplacian.)
// Returns the largest |T_sph - T_exact| / (Ts - T0) at the columns nearest to 3 depths, averaged over the
// 4 central rows (and in 3D over the layers). dim 3: the same block as a slab periodic in z (10 layers).
double erfc_error(double dx, int dim = 2) {
  OneThread one;
  const ElasticPlastic mat;
  SolverConfig cfg = conduction_config(dim == 3 ? PairList::Cluster : PairList::Half);
  cfg.periodic_z = dim == 3;  // 3D: a slab periodic in z, 10 layers (the field stays z-uniform, the problem 1D)
  const double k = cfg.heat.k_wp, c = cfg.heat.c_wp, alpha = k / (mat.rho0 * c);
  const double t_end = 0.0625e-6 / alpha;  // 2 sqrt(alpha t) = 0.5 mm
  const double h = cfg.h_over_dx * dx;
  const int steps = static_cast<int>(std::ceil(t_end / conduction_dt_limit(mat.rho0, c, k, h)));
  cfg.dt_override = t_end / steps;
  const int nx = static_cast<int>(std::lround(1.6e-3 / dx)), ny = static_cast<int>(std::lround(2.4e-3 / dx));
  const int nz = dim == 3 ? 10 : 1;
  const auto solver = [&] {
    if (dim == 2) return std::make_unique<Solver>(cfg, mat, dx, -8 * dx, (nx + 4) * dx, -4 * dx, (ny + 4) * dx);
    return std::make_unique<Solver>(cfg, mat, dx, -8 * dx, (nx + 4) * dx, -4 * dx, (ny + 4) * dx, 0.0, nz * dx);
  }();
  Solver& s = *solver;
  Particles& p = s.particles();
  const double m = dim == 3 ? mat.rho0 * dx * dx * dx : mat.rho0 * dx * dx;
  // particle of column i (-4 ... nx - 1; i < 0 the ghosts), row j, layer l
  const auto index = [&](int i, int j, int l) { return static_cast<std::size_t>((l * ny + j) * (nx + 4) + i + 4); };
  for (int l = 0; l < nz; ++l)
    for (int j = 0; j < ny; ++j)
      for (int i = -4; i < nx; ++i) {
        const Body b = i < 0 ? Body::Fixed : Body::Workpiece;
        if (dim == 3) p.add((i + 0.5) * dx, (j + 0.5) * dx, (l + 0.5) * dx, m, mat.rho0, b);
        else p.add((i + 0.5) * dx, (j + 0.5) * dx, m, mat.rho0, b);
      }
  const double T0 = 300.0, Ts = 500.0;
  p.T.assign(p.size(), T0);
  const auto hold = [&] {  // ghost column -1-k mirrors block column k (same row and layer)
    for (int l = 0; l < nz; ++l)
      for (int j = 0; j < ny; ++j)
        for (int q = 0; q < 4; ++q) {
          p.T[index(-1 - q, j, l)] = 2.0 * Ts - p.T[index(q, j, l)];
          p.qdot[index(-1 - q, j, l)] = 0.0;
        }
  };
  s.initialize();
  hold();
  for (int n = 0; n < steps; ++n) {
    s.step();
    hold();
  }
  double worst = 0;
  for (const double depth : {0.1e-3, 0.25e-3, 0.5e-3}) {
    const int col = static_cast<int>(std::lround(depth / dx - 0.5));
    const double x = (col + 0.5) * dx;
    double sum = 0;
    int cnt = 0;
    for (int l = 0; l < nz; ++l)
      for (int j = ny / 2 - 2; j < ny / 2 + 2; ++j) sum += p.T[index(col, j, l)], ++cnt;
    const double T_sph = sum / cnt;
    const double T_exact = T0 + (Ts - T0) * std::erfc(x / (2.0 * std::sqrt(alpha * s.time())));
    const double err = std::abs(T_sph - T_exact) / (Ts - T0);
    std::printf("%dD, dx %.3g mm, x = %.4f mm: T_sph %.3f K, erfc %.3f K, error %.3f %% of Ts - T0\n", dim, dx * 1e3,
                x * 1e3, T_sph, T_exact, 100 * err);
    worst = std::max(worst, err);
  }
  return worst;
}

}  // namespace

// Within 2 % of the temperature step at both resolutions, and the error falls with dx. (Relative to the step
// Ts - T0, not to the local rise, which tends to 0 at depth.)
TEST(Conduction, SemiInfiniteBlockFollowsErfc) {
  const double coarse = erfc_error(5e-5), fine = erfc_error(2.5e-5);
  EXPECT_LT(coarse, 0.02);
  EXPECT_LT(fine, 0.02);
  EXPECT_LT(fine, coarse);
}

// Two blocks in series: a workpiece block (k 121 W/(m K)) and SPH-tool particles (the tool's k 50 W/(m K) and
// rho c), with Dirichlet ends Th at x = 0 and Tc at x = L1 + L2 (4 ghost columns each, mirrored as in the erfc
// test). In steady state the heat flow across the workpiece-tool interface is (Th - Tc) / (L1/k1 + L2/k2) per
// unit area. It is measured as the sum of qdot over the tool particles (their internal pairs cancel), i.e. what
// the SPH tool reports as heat_into_tool, per row in the rows at least 2h from the free top and bottom (there
// the kernel is cut and the SPH conductance is lower: the whole-width value is printed too).
TEST(Conduction, TwoBlocksMatchTheSeriesResistance) {
  OneThread one;
  const double dx = 1e-4;
  const ElasticPlastic mat;
  SolverConfig cfg = conduction_config();
  const ThermalParams& th = cfg.heat;
  const double h = cfg.h_over_dx * dx;
  cfg.dt_override = std::min(conduction_dt_limit(mat.rho0, th.c_wp, th.k_wp, h),
                             conduction_dt_limit(th.rho_tool, th.c_tool, th.k_tool, h));
  const int n1 = 12, n2 = 12, ny = 16, nc = n1 + n2 + 8;
  Solver s(cfg, mat, dx, -8 * dx, (n1 + n2 + 8) * dx, -4 * dx, (ny + 4) * dx);
  Particles& p = s.particles();
  const double m = mat.rho0 * dx * dx;
  for (int j = 0; j < ny; ++j)
    for (int i = -4; i < n1 + n2 + 4; ++i)
      p.add((i + 0.5) * dx, (j + 0.5) * dx, m, mat.rho0,
            i < 0 ? Body::Fixed : (i < n1 ? Body::Workpiece : Body::Tool));
  ASSERT_EQ(p.size(), static_cast<std::size_t>(ny * nc));
  const double Th = 600.0, Tc = 300.0;
  p.T.assign(p.size(), Tc);
  const auto at = [&](int j, int i) { return static_cast<std::size_t>(j * nc + i + 4); };  // row j, column i
  const auto hold = [&] {  // ghosts mirror the block next to them; no lagged rate (the predictor keeps them)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < 4; ++k) {
        p.T[at(j, -1 - k)] = 2.0 * Th - p.T[at(j, k)];
        p.qdot[at(j, -1 - k)] = 0.0;
        p.T[at(j, n1 + n2 + k)] = 2.0 * Tc - p.T[at(j, n1 + n2 - 1 - k)];
        p.qdot[at(j, n1 + n2 + k)] = 0.0;
      }
  };
  s.initialize();
  hold();
  const double L1 = n1 * dx, L2 = n2 * dx, W = ny * dx;
  const double q_series = (Th - Tc) * W / (L1 / th.k_wp + L2 / th.k_tool);  // whole width W [W/m]
  const double t_steady = 6.0 * L2 * L2 * th.rho_tool * th.c_tool / th.k_tool;  // 6 diffusion times of the slower block
  const int j0 = 3, j1 = ny - 3;  // rows whose centre lies >= 2h = 3 dx inside the free surfaces
  double q = 0, q_prev = 0, q_all = 0;
  while (s.time() < t_steady) {
    s.step();
    q_prev = q;
    q = q_all = 0;
    for (int j = 0; j < ny; ++j)
      for (int i = n1; i < n1 + n2 + 4; ++i) {
        q_all += p.qdot[at(j, i)];
        if (j >= j0 && j < j1) q += p.qdot[at(j, i)];
      }
    q *= static_cast<double>(ny) / (j1 - j0);  // per-row flow of the bulk rows, for the whole width
    hold();
  }
  std::printf("interface heat flow %.4f W/m (bulk rows; whole width %.4f W/m), series resistance %.4f W/m "
              "(%.2f %%; whole width %.2f %%), last change %.2e\n", q, q_all, q_series, 100 * (q / q_series - 1),
              100 * (q_all / q_series - 1), std::abs(q - q_prev) / q);
  // 1 % (tighter than the 5 % asked): measured -0.4 %; the arithmetic mean 2 k_wp on the interface pairs instead of
  // the Cleary-Monaghan one gives +2.2 % (checked by that mutation), so 5 % would not see a wrong interface law
  EXPECT_NEAR(q, q_series, 0.01 * q_series);
  EXPECT_LT(std::abs(q - q_prev), 1e-4 * q);  // steady
}

// Pay for what you use: with --thermal off an EPP run allocates no temperature, heat-flow or thermal work
// arrays (Particles::T and qdot stay empty) and its memory is that of the mechanics alone; conduction adds at
// least T, qdot, T^n, 1/(m c) and the plastic heat (5 doubles per particle).
TEST(Conduction, ThermalOffAllocatesNothing) {
  const double dx = 1e-5;
  const ElasticPlastic mat;
  std::size_t bytes[2];
  for (int mode = 0; mode < 2; ++mode) {
    SolverConfig cfg;
    cfg.thermal = mode == 0 ? ThermalMode::Off : ThermalMode::Conduction;
    Solver s(cfg, mat, dx, -5 * dx, 25 * dx, -5 * dx, 25 * dx);
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i)
        s.particles().add((i + 0.5) * dx, (j + 0.5) * dx, mat.rho0 * dx * dx, mat.rho0, Body::Workpiece);
    s.initialize();
    s.step();
    if (mode == 0) {
      EXPECT_TRUE(s.particles().T.empty());
      EXPECT_TRUE(s.particles().qdot.empty());
      EXPECT_EQ(s.budgets().heat_content, 0.0);
    } else {
      EXPECT_EQ(s.particles().T.size(), 400u);
      EXPECT_EQ(s.particles().qdot.size(), 400u);
    }
    bytes[mode] = s.memory_bytes();
  }
  EXPECT_GE(bytes[1], bytes[0] + 5 * 400 * sizeof(double));
}

// Johnson-Cook at and above the melting temperature: T* = 1, so the flow stress is 0; the return removes the
// whole deviator (S = 0 exactly), the strain increment is sigma_eq_tr / (3G), nothing is NaN, and the melted
// particle does no plastic work, so it stops heating itself (docs/numerics.md §2.8).
TEST(Conduction, JohnsonCookAtTheMeltingPointCarriesNoDeviator) {
  const JohnsonCookParams jc;
  const double G = 27e9;
  for (const double T : {jc.T_melt, jc.T_melt + 200.0}) {
    double sxx = 2e8, syy = -1e8, sxy = 5e7, szz = -1e8;
    const double seq = std::sqrt(1.5 * (sxx * sxx + syy * syy + szz * szz + 2 * sxy * sxy));
    const JcReturn r = radial_return_jc(jc, G, 1e-9, 0.5, T, sxx, syy, sxy, szz);
    EXPECT_EQ(r.sigma_y, 0.0);
    EXPECT_EQ(sxx, 0.0);
    EXPECT_EQ(syy, 0.0);
    EXPECT_EQ(sxy, 0.0);
    EXPECT_EQ(szz, 0.0);
    EXPECT_NEAR(r.d_eps, seq / (3 * G), 1e-12 * seq / G);
    EXPECT_EQ(plastic_heating(jc.chi, r.sigma_y, r.d_eps, 2700.0, jc.c_p), 0.0);
  }
}

// Conduction in 3D (docs/numerics.md §11): erfc_error's problem (the block of SemiInfiniteBlockFollowsErfc at
// dx = 50 um: the same probes, time and mirrored ghost columns) on a slab periodic in z (10 layers, so the
// field stays z-uniform and the problem 1D), cluster list. Within 2 % of the step, the 2D test's tolerance
// (measured 0.15 %; the 2D block at this dx 0.29 %). Checked: with the 3D corrector skipping the conduction
// step (as before this test: T^{n+1} kept the half step's T) the error is 16.9 % of the step and the test fails.
TEST(Conduction3D, PeriodicSlabFollowsErfc) {
  const double e3 = erfc_error(5e-5, 3);
  std::printf("erfc at dx 0.05 mm, 3D periodic slab: %.3f %% of the step\n", 100 * e3);
  EXPECT_LT(e3, 0.02);
}
