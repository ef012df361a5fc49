// --precision mixed (issue 35, docs/numerics.md §10): the pair terms in float, their sums in double. On a
// fixed particle configuration the mixed rates must equal the double ones within a bound derived from
// float round-off, for every pair list and both continuity forms.
//
// The bound. Each pair term t_j (m_j A_ij grad W_ij, V_j (v_j - v_i) (x) grad W_ij, ...) is a chain of float
// operations on inputs rounded to float, each rounding with relative error at most u = 2^-24; the
// double sums add about 2^-53 per term, nothing at this scale. So |sum t~_j - sum t_j| <= k u S, where S
// is the sum over neighbours of the magnitudes of every product that enters the term, each taken
// without cancellation (|sigma_i| + |sigma_j| rather than |sigma_i + sigma_j|, |dv_x g_x| + |dv_y g_y|
// rather than |dv . g|, the artificial viscosity with |v_ij . r_ij| replaced by |dv_x dx| + |dv_y dy|),
// computed here in double from the same state. k = 64: the longest chain from an input to a term is
// about 30 roundings (r_ij 1, r^2 2, r 1, the kernel polynomial and W'/r about 8, 1/(rho_i rho_j) 2,
// the viscosity 6, the pair tensor 3, the force 2, the term 2, the input roundings), and each enters at
// most with a factor 2 (a square); k = 64 is that count rounded up to a power of two. The observed
// worst ratio |mixed - double| / (u S) is printed (about 1-4 when this test was written).
//
// Mutation check (made by hand when this test was written, issue 35; the worst ratios against k = 64):
// the float kernel gradient factor W'/r rounded to bfloat16 (its low 16 bits masked) in pair_core fails
// ax, ay, drho/dt, de/dt and the stress rates (2e4 - 6e4); the artificial viscosity dropped in the float
// instantiation only fails ax, ay and de/dt (8e5 - 9e5); V_j rounded to bfloat16 fails ax, ay, de/dt, the
// stress rates and the volume-form drho/dt (4e4 - 7e4). The unmutated worst ratios are 1.6 - 5.3.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/material.hpp"
#include "sph/pair_terms.hpp"
#include "sph/solver.hpp"

using namespace cc::sph;

namespace {

constexpr double kU = 0x1p-24;  // unit round-off of float
constexpr double kK = 64.0;     // the bound's factor k (see the header)

// A 14 x 14 aluminium block on a jittered lattice (+-0.15 dx, fixed seed) with a smooth non-trivial
// velocity field (|v| up to about 5 m/s), density and stress fields (|S| up to 150 MPa) plus noise.
void set_up(Solver& s, double dx) {
  const ElasticPlastic mat;
  Particles& p = s.particles();
  std::mt19937_64 rng(35);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 14;
  const double L = n * dx, k = 2.0 * 3.14159265358979 / L;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = (i + 0.5 + 0.15 * u(rng)) * dx, y = (j + 0.5 + 0.15 * u(rng)) * dx;
      const double rho = mat.rho0 * (1.0 + 2e-3 * u(rng));
      p.add(x, y, rho * dx * dx, rho, Body::Workpiece);
      const std::size_t q = p.size() - 1;
      p.vx[q] = 4.0 * std::sin(k * y) + 0.5 * u(rng);
      p.vy[q] = 3.0 * std::cos(k * x) + 0.5 * u(rng);
      p.sxx[q] = 1.5e8 * std::sin(k * x) * std::cos(k * y) + 1e7 * u(rng);
      p.syy[q] = -1.0e8 * std::cos(k * x) + 1e7 * u(rng);
      p.sxy[q] = 5e7 * std::sin(k * (x + y)) + 1e7 * u(rng);
      p.szz[q] = -(p.sxx[q] + p.syy[q]);
    }
}

struct Rates {
  std::vector<double> ax, ay, drho, de, xsx, xsy, dsxx, dsyy, dsxy;
};

// One step of a tiny dt (the pair loop sees the initial state to 1e-7 relative) and the rates it left.
Rates one_step(SolverConfig cfg, double dx) {
  const ElasticPlastic mat;
  cfg.xsph_eps = 0.5;
  cfg.dt_override = 1e-13;
  cfg.health_every = 1000000;
  const double m = 30 * dx;
  Solver s(cfg, mat, dx, -m, m, -m, m);
  set_up(s, dx);
  s.initialize();
  s.step();
  Rates r;
  const Particles& p = s.particles();
  r.ax.assign(p.ax.begin(), p.ax.end());
  r.ay.assign(p.ay.begin(), p.ay.end());
  r.drho.assign(p.drho.begin(), p.drho.end());
  r.de.assign(p.de.begin(), p.de.end());
  for (auto& [name, f] : s.state_arrays()) {
    const std::string nm = name;
    if (nm == "xsph_x") r.xsx.assign(f->begin(), f->end());
    if (nm == "xsph_y") r.xsy.assign(f->begin(), f->end());
    if (nm == "dsxx") r.dsxx.assign(f->begin(), f->end());
    if (nm == "dsyy") r.dsyy.assign(f->begin(), f->end());
    if (nm == "dsxy") r.dsxy.assign(f->begin(), f->end());
  }
  return r;
}

// The scale S of each rate per particle (see the header), from the initial state in double.
Rates magnitudes(const SolverConfig& cfg0, double dx) {
  SolverConfig cfg = cfg0;
  cfg.xsph_eps = 0.5;
  const ElasticPlastic mat;
  const double m = 30 * dx;
  Solver s(cfg, mat, dx, -m, m, -m, m);
  set_up(s, dx);
  const Particles& p = s.particles();
  const std::size_t n = p.size();
  const double h = cfg.h_over_dx * dx, K = mat.K(), G = mat.G();
  const double wdx = kernel_W(cfg.kernel, h, dx), eta2h2 = cfg.av_eta * cfg.av_eta * h * h;
  std::vector<double> sxx(n), syy(n), rxx(n), ryy(n), rxy(n), c(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double pr = pressure_linear(K, mat.rho0, p.rho[i]);
    sxx[i] = p.sxx[i] - pr;
    syy[i] = p.syy[i] - pr;
    pair::artificial_stress_tensor(cfg.as_eps, p.rho[i], sxx[i], syy[i], p.sxy[i], rxx[i], ryy[i], rxy[i]);
    c[i] = std::sqrt(K / p.rho[i]);
  }
  Rates S{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), std::vector<double>(n, 0.0),
          std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), std::vector<double>(n, 0.0),
          std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  for (std::size_t i = 0; i < n; ++i) {
    double lxx = 0, lxy = 0, lyx = 0, lyy = 0;  // sums of |V_j dv_a g_b|
    for (std::size_t j = 0; j < n; ++j) {
      const double dxx = p.x[i] - p.x[j], dyy = p.y[i] - p.y[j], r = std::hypot(dxx, dyy);
      if (j == i || r >= 2.0 * h) continue;
      const double F = std::abs(kernel_dWdr(cfg.kernel, h, r)) / r, gx = std::abs(F * dxx), gy = std::abs(F * dyy);
      const double dvx = std::abs(p.vx[j] - p.vx[i]), dvy = std::abs(p.vy[j] - p.vy[i]);
      const double inv_rr = 1.0 / (p.rho[i] * p.rho[j]), w = kernel_W(cfg.kernel, h, r);
      const double fas = std::pow(w / wdx, cfg.as_n);
      const double mu = h * (dvx * std::abs(dxx) + dvy * std::abs(dyy)) / (r * r + eta2h2);
      const double pi = (cfg.av_alpha * 0.5 * (c[i] + c[j]) * mu + cfg.av_beta * mu * mu) / (0.5 * (p.rho[i] + p.rho[j]));
      const double axx = (std::abs(sxx[i]) + std::abs(sxx[j])) * inv_rr + fas * (std::abs(rxx[i]) + std::abs(rxx[j])) + pi;
      const double ayy = (std::abs(syy[i]) + std::abs(syy[j])) * inv_rr + fas * (std::abs(ryy[i]) + std::abs(ryy[j])) + pi;
      const double axy = (std::abs(p.sxy[i]) + std::abs(p.sxy[j])) * inv_rr + fas * (std::abs(rxy[i]) + std::abs(rxy[j]));
      const double fx = axx * gx + axy * gy, fy = axy * gx + ayy * gy, mj = p.m[j], vj = mj / p.rho[j];
      S.ax[i] += mj * fx;
      S.ay[i] += mj * fy;
      S.de[i] += 0.5 * mj * (dvx * fx + dvy * fy);  // conjugate share 1/2 between workpiece particles
      S.xsx[i] += cfg.xsph_eps * mj * w / (0.5 * (p.rho[i] + p.rho[j])) * dvx;
      S.xsy[i] += cfg.xsph_eps * mj * w / (0.5 * (p.rho[i] + p.rho[j])) * dvy;
      lxx += vj * dvx * gx;
      lxy += vj * dvx * gy;
      lyx += vj * dvy * gx;
      lyy += vj * dvy * gy;
      if (cfg.continuity == ContinuityForm::Mass) S.drho[i] += mj * (dvx * gx + dvy * gy);
    }
    if (cfg.continuity == ContinuityForm::Volume) S.drho[i] = p.rho[i] * (lxx + lyy);
    const double sx = std::abs(p.sxx[i]), sy = std::abs(p.syy[i]), sxy = std::abs(p.sxy[i]);
    S.dsxx[i] = 2.0 * G * (lxx + (lxx + lyy) / 3.0) + sxy * (lxy + lyx);
    S.dsyy[i] = 2.0 * G * (lyy + (lxx + lyy) / 3.0) + sxy * (lxy + lyx);
    S.dsxy[i] = G * (lxy + lyx) + 0.5 * (sx + sy) * (lxy + lyx);
  }
  return S;
}

// max over particles of |a - b| / (u S); S > 0 everywhere (every particle has neighbours)
double worst_ratio(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& S) {
  double w = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) w = std::max(w, std::abs(a[i] - b[i]) / (kU * S[i]));
  return w;
}

}  // namespace

TEST(Precision, MixedRatesEqualDoubleWithinFloatRoundOff) {
  // Reason: the float pair terms (--precision mixed) differ from double by their round-off only; a
  // wrong, dropped or half-precision term exceeds the bound (see the header: how the bound and the
  // mutation check were made).
  omp_set_num_threads(1);
  const double dx = 1e-5;
  for (const PairList list : {PairList::Cluster, PairList::Full, PairList::Half})
    for (const ContinuityForm form : {ContinuityForm::Volume, ContinuityForm::Mass}) {
      SCOPED_TRACE("pair list " + std::to_string(static_cast<int>(list)) + ", continuity " +
                   std::to_string(static_cast<int>(form)));
      SolverConfig cfg;
      cfg.pair_list = list;
      cfg.continuity = form;
      const Rates d = one_step(cfg, dx);
      cfg.precision = Precision::Mixed;
      const Rates f = one_step(cfg, dx);
      const Rates S = magnitudes(cfg, dx);
      const struct {
        const char* name;
        const std::vector<double>*a, *b, *s;
      } rows[] = {{"ax", &d.ax, &f.ax, &S.ax},       {"ay", &d.ay, &f.ay, &S.ay},
                  {"drho", &d.drho, &f.drho, &S.drho}, {"de", &d.de, &f.de, &S.de},
                  {"xsph_x", &d.xsx, &f.xsx, &S.xsx}, {"xsph_y", &d.xsy, &f.xsy, &S.xsy},
                  {"dsxx", &d.dsxx, &f.dsxx, &S.dsxx}, {"dsyy", &d.dsyy, &f.dsyy, &S.dsyy},
                  {"dsxy", &d.dsxy, &f.dsxy, &S.dsxy}};
      bool differs = false;
      for (const auto& r : rows) {
        ASSERT_EQ(r.a->size(), r.b->size());
        const double w = worst_ratio(*r.a, *r.b, *r.s);
        std::printf("  list %d form %d %-7s worst |mixed - double| / (u S) = %.3g (bound k = %g)\n",
                    static_cast<int>(list), static_cast<int>(form), r.name, w, kK);
        EXPECT_LE(w, kK) << r.name;
        differs |= w > 0.0;
      }
      EXPECT_TRUE(differs) << "mixed gave the double bits: the float instantiation did not run";
    }
}

TEST(Precision, MixedIsIndependentOfTheThreadCount) {
  // Reason: every particle writes only its own sums in mixed too, so 1 and 2 threads give the same bits
  // (the scene-level check is tests/determinism, the *_mixed cases).
  const double dx = 1e-5;
  for (const PairList list : {PairList::Cluster, PairList::Half}) {
    SolverConfig cfg;
    cfg.pair_list = list;
    cfg.precision = Precision::Mixed;
    omp_set_num_threads(1);
    const Rates a = one_step(cfg, dx);
    omp_set_num_threads(2);
    const Rates b = one_step(cfg, dx);
    EXPECT_EQ(a.ax, b.ax);
    EXPECT_EQ(a.ay, b.ay);
    EXPECT_EQ(a.drho, b.drho);
    EXPECT_EQ(a.de, b.de);
    EXPECT_EQ(a.dsxy, b.dsxy);
  }
}
