#pragma once
// Chip geometry metrics of an ORTHOGONAL cut, measured from the particle positions.
//
// FRAME (given by the caller, world coordinates, SI units)
//   tip        tool tip (cutting edge) position [m]
//   r          unit vector along the rake face, from the tip up the rake face
//   n          unit rake-face normal, pointing from the tool into the chip (r . n = 0)
//   y_surface  height of the ORIGINAL free surface of the workpiece [m] (the geometric surface, i.e.
//              the centre height of the top particle row + dx/2)
//   dx         initial particle spacing [m]
//   For a particle at x:  s = (x - tip) . r   (rake coordinate),   d = (x - tip) . n   (normal
//   distance from the rake-face line, > 0 on the chip side).
//   orthogonal_chip_frame() builds it for a tool moving in +x with rake angle alpha:
//   r = (-sin alpha, cos alpha), n = (cos alpha, sin alpha).
//
// DEFINITIONS
//   Chip particles: workpiece particles (body 0) with
//     (1) y > y_surface + dx/2       (the particle's whole dx-cell lies above the original surface),
//     (2) d >= -dx                   (on the chip side of the rake-face line; one dx of penetration is
//                                     tolerated, so material behind the rake face, e.g. an entry
//                                     burr, is excluded),
//     (3) |x - tip| <= max_distance  (optional window around the tip; default: unlimited).
//   Chip thickness t_c [m]: chip particles are binned along r in bins of width 2 dx starting at the
//     smallest s of a chip particle. For each non-empty bin, w = max d - min d + dx (the +dx adds
//     half a cell on either face). t_c = median of w over the non-empty bins, excluding the first
//     non-empty bin (the chip root next to the shear zone) and the last one (the free end). NaN if
//     fewer than three non-empty bins exist.
//   Chip length L_c [m]: extent of the chip particles along r, L_c = max s - min s + dx (the +dx
//     counts the half cells at both ends, so a band of k particle columns has length k dx). This
//     is the straight extent along the rake face, not the arc length: it under-reports a chip
//     that has curled away from the rake face. 0 if there is no chip particle.
//   Rake stand-off g [m] (both tool models; as validation/cutlib.py rake_standoff measures it): the
//     gap between the chip and the tool's contact surface, measured from the line d = -dx/2 (the
//     SPH.NO.F tool's outer particle layer, dx/2 inside the rake face), so a chip whose particle
//     centres sit dx/2 off the rake face (touching lattices; the FE tool's contact offset r_c = dx/2)
//     has g = 1 dx. Workpiece particles (all, not only chip particles) with 0 <= s <= rake_length and
//     -dx < d + dx/2 < 6 dx are binned along r in 2 dx bins from s = 0; each bin's gap is its
//     min d + dx/2; g = median over the non-empty bins. NaN if no particle faces the rake face.
//     The contact stand-off g_c is the lower quartile of the same bin gaps (element (n-1)/4 of the
//     sorted gaps): the gap where the chip presses on the face, which the median misses once the
//     chip has lifted off over more than half of the face.
//   Tool-chip contact length l_c [m]: the largest s >= 0 of a chip particle with
//     d + dx/2 <= g_c + 1 dx, i.e. how far up the rake face, measured from the tip, the chip stays
//     within one spacing of the model's own contact surface (its measured contact stand-off; 1 dx
//     where none is measured). For a touching chip (g_c = 1 dx) this is d <= 1.5 dx, the definition
//     before issue 15; the SPH.NO.F tool, which holds the chip ~2 dx off with rule A1, is measured
//     against its own stand-off instead of getting 0. 0 if there is none.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "sph/particles.hpp"

namespace cc::drivers {

struct ChipFrame {
  double tip_x = 0.0, tip_y = 0.0;  // tool tip [m]
  double r_x = 0.0, r_y = 1.0;      // unit rake direction, tip -> up the rake face
  double n_x = 1.0, n_y = 0.0;      // unit rake normal, tool -> chip
  double y_surface = 0.0;           // original free-surface height [m]
  double dx = 0.0;                  // particle spacing [m]
};

// Frame for a tool moving in +x with rake angle `rake_angle_rad` (positive rake tilts the rake face
// back, towards -x, as it rises from the tip).
ChipFrame orthogonal_chip_frame(double tip_x, double tip_y, double rake_angle_rad, double y_surface,
                                double dx);

struct ChipMetricOptions {
  double max_distance_m = std::numeric_limits<double>::infinity();  // window radius around the tip
  double rake_length_m = std::numeric_limits<double>::infinity();   // rake face length (stand-off bins)
};

struct ChipMetrics {
  std::size_t n_chip_particles = 0;
  double thickness_m = std::numeric_limits<double>::quiet_NaN();
  double length_m = 0.0;
  double contact_length_m = 0.0;
  double rake_standoff_m = std::numeric_limits<double>::quiet_NaN();     // median bin gap g
  double contact_standoff_m = std::numeric_limits<double>::quiet_NaN();  // lower-quartile bin gap g_c
  std::size_t n_standoff_bins = 0;
  std::size_t n_bins = 0;       // non-empty thickness bins
  std::size_t n_bins_used = 0;  // bins entering the median (n_bins - 2, or 0)
  double s_min_m = std::numeric_limits<double>::quiet_NaN();  // rake-coordinate range of the chip
  double s_max_m = std::numeric_limits<double>::quiet_NaN();
};

// Throws std::invalid_argument if dx <= 0, r or n is not a unit vector or r . n != 0 (tolerance
// 1e-6), or the arrays differ in length.
ChipMetrics compute_chip_metrics(std::span<const double> x, std::span<const double> y,
                                 std::span<const std::uint8_t> body, const ChipFrame& frame,
                                 const ChipMetricOptions& options = {});
ChipMetrics compute_chip_metrics(const cc::sph::Particles& particles, const ChipFrame& frame,
                                 const ChipMetricOptions& options = {});

}  // namespace cc::drivers
