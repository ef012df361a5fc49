// Chip metrics on synthetic particle sets with known answers (rake angle 17.5 deg, dx = 10 um).
// Bands are laid on a lattice aligned with the rake face: columns at s = (i + 1/2) dx, layers at
// d = d0 + (j + 1/2) dx. Where the construction gives the answer exactly, the tolerance is 1e-9 dx
// (round-off of the rotation only). Where the original surface cuts the band obliquely, the first
// chip column lies within one column spacing of the continuous crossing, so the tolerance is dx.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "drivers/chip_metrics.hpp"
#include "sph/particles.hpp"

using namespace cc::drivers;
using cc::sph::Body;
using cc::sph::Particles;

namespace {

constexpr double dx = 10e-6;
constexpr double kExact = 1e-9 * dx;
const double alpha = 17.5 * std::numbers::pi / 180.0;

// Adds a band of columns i0..i1-1 (s = (i + 1/2) dx) and `layers` layers starting at normal offset
// d0 (d = d0 + (j + 1/2) dx), in the frame `f`.
void add_band(Particles& P, const ChipFrame& f, int i0, int i1, int layers, double d0,
              Body b = Body::Workpiece) {
  for (int i = i0; i < i1; ++i) {
    for (int j = 0; j < layers; ++j) {
      const double s = (i + 0.5) * dx, d = d0 + (j + 0.5) * dx;
      P.add(f.tip_x + s * f.r_x + d * f.n_x, f.tip_y + s * f.r_y + d * f.n_y, 2.7e-7, 2700.0, b);
    }
  }
}

}  // namespace

TEST(ChipMetrics, OrthogonalFrameOrientation) {
  const ChipFrame f = orthogonal_chip_frame(1.0, 2.0, alpha, 3.0, dx);
  EXPECT_DOUBLE_EQ(f.r_x, -std::sin(alpha));  // positive rake leans back (-x) as it rises
  EXPECT_DOUBLE_EQ(f.r_y, std::cos(alpha));
  EXPECT_DOUBLE_EQ(f.n_x, std::cos(alpha));   // the rake face faces the cutting direction +x
  EXPECT_DOUBLE_EQ(f.n_y, std::sin(alpha));
  EXPECT_NEAR(f.r_x * f.n_x + f.r_y * f.n_y, 0.0, 1e-15);
  EXPECT_EQ(f.tip_x, 1.0);
  EXPECT_EQ(f.tip_y, 2.0);
  EXPECT_EQ(f.y_surface, 3.0);
  EXPECT_EQ(f.dx, dx);
}

TEST(ChipMetrics, StraightBandOnRakeFace) {
  // 60 columns x 12 layers touching the rake face, entirely above the original surface:
  // t_c = 12 dx, L_c = 60 dx, contact = last column centre = 59.5 dx, all exact.
  const ChipFrame f = orthogonal_chip_frame(0.0, 0.0, alpha, -10 * dx, dx);
  Particles P;
  add_band(P, f, 0, 60, 12, 0.0);
  const auto m = compute_chip_metrics(P, f);
  EXPECT_EQ(m.n_chip_particles, 720u);
  EXPECT_NEAR(m.thickness_m, 12 * dx, kExact);
  EXPECT_NEAR(m.length_m, 60 * dx, kExact);
  EXPECT_NEAR(m.contact_length_m, 59.5 * dx, kExact);
  EXPECT_EQ(m.n_bins, 30u);
  EXPECT_EQ(m.n_bins_used, 28u);
  EXPECT_NEAR(m.s_min_m, 0.5 * dx, kExact);
  EXPECT_NEAR(m.s_max_m, 59.5 * dx, kExact);
}

TEST(ChipMetrics, ContactEndsWhereChipLiftsOff) {
  // Columns 0..24 touch the rake face (d from dx/2); columns 25..59 are lifted by 3 dx (d from
  // 3.5 dx > 1.5 dx). Contact = centre of column 24 = 24.5 dx (exact). The one bin that mixes both
  // parts is outvoted by the median: t_c stays 12 dx.
  const ChipFrame f = orthogonal_chip_frame(0.0, 0.0, alpha, -10 * dx, dx);
  Particles P;
  add_band(P, f, 0, 25, 12, 0.0);
  add_band(P, f, 25, 60, 12, 3 * dx);
  const auto m = compute_chip_metrics(P, f);
  EXPECT_NEAR(m.contact_length_m, 24.5 * dx, kExact);
  EXPECT_NEAR(m.thickness_m, 12 * dx, kExact);
  EXPECT_NEAR(m.length_m, 60 * dx, kExact);
}

TEST(ChipMetrics, RootAndFreeEndBinsDoNotEnterTheThickness) {
  // A bulge in the first bin (root) and a curl in the last bin (free end), each 30 dx thick, leave
  // the median of the 2dx bins untouched: t_c = 8 dx exactly.
  const ChipFrame f = orthogonal_chip_frame(0.0, 0.0, alpha, -10 * dx, dx);
  Particles P;
  add_band(P, f, 0, 40, 8, 0.0);
  add_band(P, f, 0, 2, 30, 0.0);    // root bin: columns 0, 1
  add_band(P, f, 38, 40, 30, 0.0);  // free-end bin: columns 38, 39
  const auto m = compute_chip_metrics(P, f);
  EXPECT_NEAR(m.thickness_m, 8 * dx, kExact);
  EXPECT_EQ(m.n_bins_used, 18u);
}

TEST(ChipMetrics, OrthogonalSceneWithWorkpieceToolAndStrayParticles) {
  // Workpiece lattice below the original surface y = 0 (top row centres at -dx/2), tool tip at
  // depth f = 20 dx, a 12-layer chip band on the rake face up to s = 100 dx that lifts off beyond
  // column 49, SPH tool particles behind the rake face, fixed particles, an entry burr behind the
  // tool and a far fragment. Only the band above y = dx/2 counts.
  const double y_surface = 0.0, depth = 20 * dx;
  const ChipFrame f = orthogonal_chip_frame(0.0, y_surface - depth, alpha, y_surface, dx);
  Particles P;
  for (int i = -100; i < 100; ++i) {
    for (int j = 0; j < 60; ++j) {
      const double x = (i + 0.5) * dx, y = -(j + 0.5) * dx;
      // behind the tool the machined surface is at the tip height
      if (x < 0.0 && y > f.tip_y) continue;
      P.add(x, y, 2.7e-7, 2700.0, j >= 57 ? Body::Fixed : Body::Workpiece);
    }
  }
  add_band(P, f, 0, 50, 12, 0.0);
  add_band(P, f, 50, 100, 12, 4 * dx);
  add_band(P, f, 0, 120, 3, -3 * dx, Body::Tool);
  P.add(-80 * dx, 2 * dx, 2.7e-7, 2700.0, Body::Workpiece);   // entry burr: behind the rake face
  P.add(400 * dx, 300 * dx, 2.7e-7, 2700.0, Body::Workpiece);  // fragment far from the tip

  ChipMetricOptions window;
  window.max_distance_m = 200 * dx;
  const auto m = compute_chip_metrics(P, f, window);

  // Expected: columns whose top-layer particle (d = 15.5 dx beyond column 49, 11.5 dx before) is
  // above y_surface + dx/2. Continuous crossing of the band top with that line:
  //   tip_y + s cos(alpha) + d_top sin(alpha) = y_surface + dx/2.
  const double d_top = 11.5 * dx;  // the crossing happens in the touching part (s < 50 dx)
  const double s_cross = (y_surface + 0.5 * dx - f.tip_y - d_top * std::sin(alpha)) / std::cos(alpha);
  ASSERT_LT(s_cross, 50 * dx);
  const double length_expected = 99.5 * dx - s_cross + dx;
  EXPECT_NEAR(m.length_m, length_expected, dx);
  EXPECT_NEAR(m.s_max_m, 99.5 * dx, kExact);
  EXPECT_NEAR(m.thickness_m, 12 * dx, dx);  // oblique surface cut: only root-side bins are partial
  EXPECT_NEAR(m.contact_length_m, 49.5 * dx, kExact);

  // Without the window the far fragment becomes a chip particle (and stretches the length).
  const auto all = compute_chip_metrics(P, f);
  EXPECT_EQ(all.n_chip_particles, m.n_chip_particles + 1);
  // Count check: every band particle above the line, nothing else.
  std::size_t n_expected = 0;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 12; ++j) {
      const double s = (i + 0.5) * dx, d = (i < 50 ? 0.0 : 4 * dx) + (j + 0.5) * dx;
      if (f.tip_y + s * f.r_y + d * f.n_y > y_surface + 0.5 * dx) ++n_expected;
    }
  }
  EXPECT_EQ(m.n_chip_particles, n_expected);
}

TEST(ChipMetrics, DegenerateInputs) {
  const ChipFrame f = orthogonal_chip_frame(0.0, 0.0, alpha, 0.0, dx);
  Particles none;
  none.add(0.0, -dx, 1.0, 2700.0, Body::Workpiece);  // below the surface
  const auto m0 = compute_chip_metrics(none, f);
  EXPECT_EQ(m0.n_chip_particles, 0u);
  EXPECT_TRUE(std::isnan(m0.thickness_m));
  EXPECT_EQ(m0.length_m, 0.0);
  EXPECT_EQ(m0.contact_length_m, 0.0);

  // Two bins only: no bin is left between root and free end -> thickness NaN, length defined.
  Particles tiny;
  add_band(tiny, f, 4, 8, 3, 0.0);
  const auto m1 = compute_chip_metrics(tiny, f);
  EXPECT_EQ(m1.n_bins, 2u);
  EXPECT_TRUE(std::isnan(m1.thickness_m));
  EXPECT_NEAR(m1.length_m, 4 * dx, kExact);

  ChipFrame bad = f;
  bad.r_x *= 2.0;
  EXPECT_THROW(compute_chip_metrics(tiny, bad), std::invalid_argument);
  bad = f;
  bad.n_x = f.r_x;
  bad.n_y = f.r_y;  // not orthogonal
  EXPECT_THROW(compute_chip_metrics(tiny, bad), std::invalid_argument);
  bad = f;
  bad.dx = 0.0;
  EXPECT_THROW(compute_chip_metrics(tiny, bad), std::invalid_argument);
  const std::vector<double> x(3, 0.0), y(2, 0.0);
  const std::vector<std::uint8_t> b(3, 0);
  EXPECT_THROW(compute_chip_metrics(x, y, b, f), std::invalid_argument);
}

TEST(ChipMetrics, StandOffAndContactRelativeToTheContactSurface) {
  // A chip held 2 dx off the rake face (as SPH.NO.F with rule A1 does; particle centres from
  // d = 2.5 dx): stand-off 3 dx from the outer tool layer (d = -dx/2). Columns 0..29 held there,
  // 30..59 lifted a further 2 dx (gap 5 dx, inside the 6 dx reach). Before issue 15 the contact length was 0 (nothing within
  // d <= 1.5 dx); now it ends where the chip leaves its own contact surface: 29.5 dx (exact).
  const ChipFrame f = orthogonal_chip_frame(0.0, 0.0, alpha, -10 * dx, dx);
  Particles P;
  add_band(P, f, 0, 30, 12, 2 * dx);
  add_band(P, f, 30, 60, 12, 4 * dx);
  ChipMetricOptions o;
  o.rake_length_m = 60 * dx;
  const auto m = compute_chip_metrics(P, f, o);
  EXPECT_NEAR(m.contact_standoff_m, 3 * dx, kExact);
  EXPECT_NEAR(m.contact_length_m, 29.5 * dx, kExact);
  EXPECT_EQ(m.n_standoff_bins, 30u);
  // the median of the 30 bins: 15 at 3 dx and 15 at 5 dx -> 4 dx
  EXPECT_NEAR(m.rake_standoff_m, 4 * dx, kExact);
  // a touching chip (FE tool, r_c = dx/2): stand-off 1 dx, the contact length of the old rule
  Particles T;
  add_band(T, f, 0, 40, 10, 0.0);
  const auto t = compute_chip_metrics(T, f, o);
  EXPECT_NEAR(t.rake_standoff_m, 1 * dx, kExact);
  EXPECT_NEAR(t.contact_length_m, 39.5 * dx, kExact);
  // beyond the rake face length nothing is binned
  o.rake_length_m = 10 * dx;
  EXPECT_EQ(compute_chip_metrics(T, f, o).n_standoff_bins, 5u);
}
