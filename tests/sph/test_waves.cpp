// T4 (docs/numerics.md §7.3): elastic wave speeds. A rigid piston of SPH tool particles (SphTool, translation
// with a C1 ramp) pushes the left face of an elastic aluminium block; the arrival time of half the
// piston velocity is measured at two stations along the centreline, and the difference of the two
// arrivals (which cancels the start-up and the ramp) gives the wave speed. XSPH off, AV on.
//  (i) uniaxial strain: a block much wider than the distance travelled; the centreline sees a plane
//      wave until the release from the free corners of the piston face arrives, which is
//      (sqrt(x^2 + (W/2)^2) - x)/c_L after the front, i.e. behind the measured half-amplitude point.
//  (ii) thin bar: free lateral faces, width 10 dx much smaller than the rise length 60 dx, so the
//      front travels at the plane-strain bar speed sqrt(E/((1 - nu^2) rho)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"
#include "sph_test_util.hpp"

using namespace cc::sph;

namespace {

struct WaveResult {
  double t1 = -1, t2 = -1;     // half-amplitude arrival times at the stations [s]
  double stress_plateau = 0;   // -sigma_xx averaged at station 1 after the ramp has passed [Pa]
};

// Mean of the particles of column `col` (lattice index) whose row lies in [r0, r1).
struct Station {
  std::vector<std::size_t> idx;
  double mean(const Field& f) const {
    double s = 0;
    for (auto i : idx) s += f[i];
    return s / static_cast<double>(idx.size());
  }
};

WaveResult run_piston(int nx, int ny, double rise_dx, double c_ref, int col1, int col2, int band,
                      bool gradient_correction) {
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.gradient_correction = gradient_correction;
  cfg.xsph_eps = 0.0;
  cfg.artificial_viscosity = true;
  const double dx = 1e-4, V = 0.5;  // piston speed [m/s]: stress rho c V ~ 8.5 MPa, elastic
  const double h = cfg.h_over_dx * dx;
  Solver s(cfg, mat, dx, -10 * dx, (nx + 10) * dx, -10 * dx, (ny + 10) * dx);
  auto& p = s.particles();
  testutil::add_block(p, nx, ny, dx, 0.0, 0.0, mat.rho0, Body::Workpiece);
  std::vector<double> X, Y;
  testutil::tool_lattice(3, ny, dx, -3 * dx, 0.0, X, Y);
  const double ramp = rise_dx * dx / c_ref;
  SphTool piston(X, Y, RigidMotion::translation(V, 0.0, ramp), mat.rho0 * dx * dx, mat.rho0, dx, h, p);
  s.add_tool(&piston);
  s.initialize();
  Station st1, st2;
  const int r0 = ny / 2 - band, r1 = ny / 2 + band;
  for (int j = r0; j < r1; ++j) {
    st1.idx.push_back(static_cast<std::size_t>(j * nx + col1));
    st2.idx.push_back(static_cast<std::size_t>(j * nx + col2));
  }
  const double D = (col2 - col1) * dx;
  const double t_end = ramp + 1.25 * (col2 + 1) * dx / c_ref + 0.1 * D / c_ref;
  WaveResult res;
  double v1_prev = 0, v2_prev = 0, t_prev = 0;
  double plateau_sum = 0;
  int plateau_n = 0;
  while (s.time() < t_end) {
    s.step();
    const double t = s.time();
    const double v1 = st1.mean(p.vx), v2 = st2.mean(p.vx);
    if (res.t1 < 0 && v1 >= 0.5 * V) res.t1 = t_prev + (0.5 * V - v1_prev) / (v1 - v1_prev) * (t - t_prev);
    if (res.t2 < 0 && v2 >= 0.5 * V) res.t2 = t_prev + (0.5 * V - v2_prev) / (v2 - v2_prev) * (t - t_prev);
    // stress plateau at station 1: from a full rise after its half-amplitude arrival, over 10 dx/c
    if (res.t1 > 0 && t > res.t1 + rise_dx * dx / c_ref && t < res.t1 + (rise_dx + 10) * dx / c_ref) {
      double sig = 0;
      for (auto i : st1.idx) sig += p.p[i] - p.sxx[i];
      plateau_sum += sig / static_cast<double>(st1.idx.size());
      ++plateau_n;
    }
    if (res.t2 > 0 && t > res.t1 + (rise_dx + 10) * dx / c_ref) break;  // both measurements done
    v1_prev = v1;
    v2_prev = v2;
    t_prev = t;
  }
  if (plateau_n > 0) res.stress_plateau = plateau_sum / plateau_n;
  return res;
}

}  // namespace

// (i) P-wave (uniaxial strain): c_L = sqrt((K + 4G/3)/rho0) = 6329 m/s within 3 % (T4), and the
// stress behind the front rho0 c_L V within 3 % (T4 "stress plateau").
TEST(Waves, PWaveSpeedUniaxialStrain) {
  const ElasticPlastic mat;
  const double cL = mat.c_p_wave();
  ASSERT_NEAR(cL, 6329.0, 1.0);
  // block 80 dx long, 120 dx wide; stations at 20 dx and 60 dx; rise over 20 dx; interior: no correction
  const WaveResult r = run_piston(80, 120, 20.0, cL, 20, 60, 5, false);
  ASSERT_GT(r.t1, 0);
  ASSERT_GT(r.t2, r.t1);
  const double c = 40 * 1e-4 / (r.t2 - r.t1);
  std::printf("P-wave: measured %.1f m/s, c_L = %.1f m/s (%.2f %%); stress plateau %.4g Pa, rho c V = %.4g Pa\n", c,
              cL, 100 * (c / cL - 1), r.stress_plateau, mat.rho0 * cL * 0.5);
  EXPECT_NEAR(c / cL, 1.0, 0.03);
  EXPECT_NEAR(r.stress_plateau / (mat.rho0 * cL * 0.5), 1.0, 0.03);
}

// (ii) thin bar (free lateral faces): c_bar = sqrt(E/((1 - nu^2) rho0)) = 5508 m/s within 3 % (T4).
// Bar 16 dx wide, rise 100 dx (Love dispersion (nu/(1-nu))^2 (k r_g)^2/2 ~ 0.3 %). The free faces
// are resolved with the Randles-Libersky gradient correction (docs/numerics.md §3.4): without it the
// truncated kernel makes the outer rows too soft and the bar is slow by an amount ~ dx/W
// (measured -3.0 % at W = 16 dx, -5.1 % at W = 10 dx; -1.9 % with the correction at W = 16 dx).
TEST(Waves, ThinBarSpeed) {
  const ElasticPlastic mat;
  const double cbar = std::sqrt(mat.E / ((1 - mat.nu * mat.nu) * mat.rho0));
  ASSERT_NEAR(cbar, 5508.0, 1.0);
  // bar 300 dx long; stations at 60 dx and 260 dx (the end reflection reaches 260 dx only after the
  // half-amplitude point has passed); velocities averaged over the whole width
  const WaveResult r = run_piston(300, 16, 100.0, cbar, 60, 260, 8, true);
  ASSERT_GT(r.t1, 0);
  ASSERT_GT(r.t2, r.t1);
  const double c = 200 * 1e-4 / (r.t2 - r.t1);
  std::printf("bar wave: measured %.1f m/s, c_bar = %.1f m/s (%.2f %%); c_L = %.1f\n", c, cbar, 100 * (c / cbar - 1),
              mat.c_p_wave());
  EXPECT_NEAR(c / cbar, 1.0, 0.03);
}
