// The SPH tool's contact diagnostics (contacts within 2h, the closest workpiece particle and the
// penetration it gives; sph/sph_tool.cpp, SphTool::contact_scan) over a particle set large enough for
// the scan to run in one range per thread (>= 8 192 particles): on 1 and 2 threads they must equal a
// brute-force loop over every workpiece-tool pair, exactly (a count, a minimum of the same distances,
// and the same clamp to 2h: no tolerance).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "sph/particles.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/sph_tool.hpp"
#include "tests/one_thread.hpp"

using namespace cc::sph;

TEST(SphToolContactScan, RangesPerThreadEqualBruteForce) {
  const double dx = 1e-5, h = 1.5 * dx, rho0 = 2780.0, m = rho0 * dx * dx;
  Particles p;
  // a 100 x 100 workpiece lattice at x > 0, each site moved by a fixed pseudo-random offset (<= 0.2 dx)
  for (int j = 0; j < 100; ++j)
    for (int i = 0; i < 100; ++i) {
      const double ox = 0.2 * dx * std::sin(12.9898 * i + 78.233 * j), oy = 0.2 * dx * std::cos(4.1414 * i + 3.7 * j);
      p.add((i + 0.5) * dx + ox, (j + 0.5) * dx + oy, m, rho0, Body::Workpiece);
    }
  // a tool of 4 columns x 100 rows whose first column (x = 0.1 dx) lies 0.2-0.6 dx from the first
  // workpiece column: contacts, and a penetration (closest < dx / 2)
  std::vector<double> X, Y;
  for (int j = 0; j < 100; ++j)
    for (int k = 0; k < 4; ++k) {
      X.push_back((0.1 - k) * dx);
      Y.push_back((j + 0.5) * dx);
    }
  SphTool tool(X, Y, RigidMotion::translation(0.0, 0.0, 1e-6), m, rho0, dx, h, p);
  ASSERT_GE(p.size(), 8192u) << "below the parallel scan's size";
  tool.move_to(0.0, p);

  long contacts = 0;
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body_of(i) != Body::Workpiece) continue;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < X.size(); ++k) {
      const double ex = p.x[i] - X[k], ey = p.y[i] - Y[k];
      d = std::min(d, std::sqrt(ex * ex + ey * ey));  // as the tool forms it: the same bits
    }
    closest = std::min(closest, d);
    contacts += d < 2.0 * h ? 1 : 0;
  }
  closest = std::min(closest, 2.0 * h);
  ASSERT_GT(contacts, 100);            // more than the first column: a non-trivial set
  ASSERT_LT(closest, 0.5 * dx);        // and a penetration
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    const cc::test::Threads use(threads);
    tool.add_contribution(p, 0.0, 1e-9);
    const ToolDiagnostics d = tool.diagnostics();
    EXPECT_EQ(d.contacts, contacts);
    EXPECT_EQ(d.min_distance_m, closest);
    EXPECT_EQ(d.max_penetration_m, 0.5 * dx - closest);
  }
}
