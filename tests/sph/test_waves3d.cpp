// The elastic P-wave in 3D (issue 33, docs/numerics.md §11): the piston test of test_waves.cpp (T4) on a slab
// periodic in z, which is uniaxial strain by construction, beside the same block in 2D. A rigid piston of SPH
// tool particles pushes the left face at 0.5 m/s with a C1 ramp over 10 dx / c_L; the half-amplitude arrival
// of v_x at two stations (10 dx and 30 dx in, rows ny/2 +- 3, every z layer) gives the speed from the
// difference of the arrivals. The block is 40 dx high: the release from its free faces y = 0, H reaches the
// centre (sqrt(x^2 + (H/2)^2) - x) / c_L after the front, 6.1 dx behind it at the far station, behind the
// half-amplitude point (5 dx). Periodic z: 10 layers, the narrowest period the cell grid takes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"

using namespace cc::sph;

namespace {
constexpr double kDx = 1e-4, kV = 0.5;  // spacing [m], piston speed [m/s]
constexpr int kNx = 50, kNy = 40, kNz = 10, kCol1 = 10, kCol2 = 30, kBand = 3;

// The wave speed [m/s] measured on the 2D block (three_d false) or the periodic 3D slab.
double p_wave_speed(bool three_d) {
  const ElasticPlastic mat;
  SolverConfig cfg;
  cfg.xsph_eps = 0.0;
  cfg.periodic_z = three_d;
  const double cL = mat.c_p_wave(), h = cfg.h_over_dx * kDx;
  const double xmin = -10 * kDx, xmax = (kNx + 10) * kDx, ymin = -10 * kDx, ymax = (kNy + 10) * kDx;
  Solver s = three_d ? Solver(cfg, mat, kDx, xmin, xmax, ymin, ymax, 0.0, kNz * kDx)
                     : Solver(cfg, mat, kDx, xmin, xmax, ymin, ymax);
  Particles& p = s.particles();
  const int nz = three_d ? kNz : 1;
  const double m = mat.rho0 * kDx * kDx * (three_d ? kDx : 1.0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        const double x = (i + 0.5) * kDx, y = (j + 0.5) * kDx;
        if (three_d) p.add(x, y, (k + 0.5) * kDx, m, mat.rho0, Body::Workpiece);
        else p.add(x, y, m, mat.rho0, Body::Workpiece);
      }
  std::vector<double> X, Y, Z;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < 3; ++i) {
        X.push_back((i - 2.5) * kDx);
        Y.push_back((j + 0.5) * kDx);
        Z.push_back((k + 0.5) * kDx);
      }
  const double ramp = 10 * kDx / cL;
  const RigidMotion motion = RigidMotion::translation(kV, 0.0, ramp);
  SphTool piston = three_d ? SphTool(X, Y, Z, motion, m, mat.rho0, kDx, h, p) : SphTool(X, Y, motion, m, mat.rho0, kDx, h, p);
  s.add_tool(&piston);
  s.initialize();
  std::vector<std::size_t> st1, st2;
  for (int k = 0; k < nz; ++k)
    for (int j = kNy / 2 - kBand; j < kNy / 2 + kBand; ++j) {
      st1.push_back(static_cast<std::size_t>((k * kNy + j) * kNx + kCol1));
      st2.push_back(static_cast<std::size_t>((k * kNy + j) * kNx + kCol2));
    }
  const auto mean_vx = [&](const std::vector<std::size_t>& st) {
    double v = 0;
    for (auto i : st) v += p.vx[i];
    return v / static_cast<double>(st.size());
  };
  double t1 = -1, t2 = -1, v1p = 0, v2p = 0, tp = 0;
  const double t_end = ramp + 1.5 * (kCol2 + 3) * kDx / cL;
  while (s.time() < t_end && t2 < 0) {
    s.step();
    const double t = s.time(), v1 = mean_vx(st1), v2 = mean_vx(st2);
    if (t1 < 0 && v1 >= 0.5 * kV) t1 = tp + (0.5 * kV - v1p) / (v1 - v1p) * (t - tp);
    if (t2 < 0 && v2 >= 0.5 * kV) t2 = tp + (0.5 * kV - v2p) / (v2 - v2p) * (t - tp);
    v1p = v1;
    v2p = v2;
    tp = t;
  }
  EXPECT_GT(t1, 0.0);
  EXPECT_GT(t2, t1);
  return (kCol2 - kCol1) * kDx / (t2 - t1);
}
}  // namespace

// c_L = sqrt((K + 4G/3) / rho0) = 6329 m/s within 3 % in the periodic slab (T4's tolerance: the dispersion of the
// ramp over 10 dx and the half-amplitude interpolation), and within 1 % of the 2D block's measured speed (the
// same geometry and kernel support in h: a difference is the 3D discretisation's stiffness, docs/width-study.md).
// Measured: 2D 6 148 m/s (-2.9 %), periodic 3D 6 191 m/s (-2.2 %), 3D / 2D = 1.007. Checked: the slab's z faces
// left free (no periodic z) give 4 904 m/s (-22.5 %: the wave is no longer uniaxial strain).
TEST(Waves3D, PeriodicSlabPWaveSpeed) {
  const double cL = ElasticPlastic{}.c_p_wave();
  const double c2 = p_wave_speed(false), c3 = p_wave_speed(true);
  std::printf("P-wave: 2D %.1f m/s (%+.2f %%), periodic 3D %.1f m/s (%+.2f %%), c_L = %.1f m/s; 3D / 2D = %.4f\n", c2,
              100 * (c2 / cL - 1), c3, 100 * (c3 / cL - 1), cL, c3 / c2);
  EXPECT_NEAR(c3 / cL, 1.0, 0.03);
  EXPECT_NEAR(c3 / c2, 1.0, 0.01);
}
