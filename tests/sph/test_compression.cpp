// T5 (docs/numerics.md §7.3): plane-strain compression of an elastic - perfectly plastic block between
// frictionless platens. Known answer: |sigma_yy| first yields at sigma_y/sqrt(1 - nu + nu^2) = 498.6 MPa
// and tends to the plateau 2 sigma_y/sqrt(3) = 508.1 MPa as sigma_zz -> sigma_yy/2.
//
// Why SPH tool-particle platens are not frictionless: a wall of SphTool particles is particle-rough and
// grips the block laterally (implicit friction, docs/numerics.md §5.2); in the 12 x 12 block this confines the
// interior (sigma_xx ~ -55 MPa) and |sigma_yy| rises to ~570 MPa ("friction hill"), independent of the
// platen speed (same at 0.25 and 1 m/s: not the artificial viscosity). A frictionless platen
// could be realised by a test-only Tool that prescribes only the vertical velocity of the top and
// bottom particle rows and leaves their horizontal motion free; the block then deforms
// homogeneously in principle, but in a 12 x 12 block the driven rows are surface rows with truncated
// kernels and the interior stress field shows an hourglass-like zig-zag (sigma_xx alternating
// +-300 MPa between rows), so the |sigma_yy| plateau is not yet asserted (open item). What is
// asserted is the friction-independent plane-strain flow condition with SphTool platens:
// sigma_xx - sigma_yy = 2 sigma_y/sqrt(3), which holds whatever the confinement.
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

constexpr int kN = 12;            // block of kN x kN particles
constexpr double kDx = 1e-4;      // [m]
constexpr double kV = 1.0;        // platen speed [m/s] (each side), ~1.6e-4 c_L: quasi-static

// Mean stress of the central 4 x 4 particles.
void interior_stress(const Particles& p, double& sxx, double& syy, double& szz) {
  sxx = syy = szz = 0;
  int c = 0;
  for (int j = kN / 2 - 2; j < kN / 2 + 2; ++j)
    for (int i = kN / 2 - 2; i < kN / 2 + 2; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * kN + i);
      sxx += p.sxx[k] - p.p[k];
      syy += p.syy[k] - p.p[k];
      szz += p.szz[k] - p.p[k];
      ++c;
    }
  sxx /= c;
  syy /= c;
  szz /= c;
}

}  // namespace

// SphTool platens (particle-rough, implicitly frictional): whatever the confinement, the interior
// obeys the plane-strain flow condition sigma_xx - sigma_yy = 2 sigma_y/sqrt(3) within 2 %, and no
// block particle gets closer than 0.5 dx to a platen particle.
TEST(Compression, SphToolPlatensFlowCondition) {
  const ElasticPlastic mat;
  SolverConfig cfg;
  const double H = kN * kDx, h = cfg.h_over_dx * kDx;
  Solver s(cfg, mat, kDx, -3 * H, 4 * H, -3 * H, 4 * H);
  auto& p = s.particles();
  testutil::add_block(p, kN, kN, kDx, 0, 0, mat.rho0, Body::Workpiece);
  std::vector<double> X1, Y1, X2, Y2;
  testutil::tool_lattice(3 * kN, 3, kDx, -kN * kDx, -3 * kDx, X1, Y1);
  testutil::tool_lattice(3 * kN, 3, kDx, -kN * kDx, H, X2, Y2);
  const double ramp = 20 * H / mat.c_p_wave();
  const double m0 = mat.rho0 * kDx * kDx;
  SphTool lo(X1, Y1, RigidMotion::translation(0, kV, ramp), m0, mat.rho0, kDx, h, p);
  SphTool hi(X2, Y2, RigidMotion::translation(0, -kV, ramp), m0, mat.rho0, kDx, h, p);
  s.add_tool(&lo);
  s.add_tool(&hi);
  s.initialize();
  const double plateau = 2 * mat.sigma_y / std::sqrt(3.0);
  double sum = 0, sum_sxx = 0, min_d = 1e9;
  int n = 0;
  while (true) {
    s.step();
    const double eps = 2 * hi.motion().offset_y(s.time()) / -H;
    if (eps > 0.04) break;
    min_d = std::min({min_d, lo.diagnostics().min_distance_m, hi.diagnostics().min_distance_m});
    if (eps < 0.03) continue;
    double sxx, syy, szz;
    interior_stress(p, sxx, syy, szz);
    sum += sxx - syy;
    sum_sxx += sxx;
    ++n;
  }
  ASSERT_GT(n, 100);
  std::printf("SphTool platens: sigma_xx - sigma_yy = %.2f MPa (theory %.2f), confinement sigma_xx = %.2f MPa, "
              "min distance %.3f dx\n", sum / n / 1e6, plateau / 1e6, sum_sxx / n / 1e6, min_d / kDx);
  EXPECT_NEAR(sum / n / plateau, 1.0, 0.02);
  EXPECT_GT(min_d, 0.5 * kDx);
}
