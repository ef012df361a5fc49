#include "contact/lattice.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "contact/distance2d.hpp"

namespace cc::contact {

std::vector<LatticePoint> lattice_fill(const Polygon2& poly, double dx, Vec2 anchor, int n_layers) {
  if (!(dx > 0.0) || !std::isfinite(dx))
    throw std::invalid_argument("lattice_fill: dx = " + std::to_string(dx) + " must be in (0, inf) m");
  if (n_layers < 3)
    throw std::invalid_argument("lattice_fill: n_layers = " + std::to_string(n_layers) +
                                " must be >= 3 (complete kernel support, docs/numerics.md §5.2)");
  const double dmin = 0.5 * dx * (1.0 - 1e-9);
  const double dmax = (0.5 + n_layers - 1e-9) * dx;
  const Vec2 lo = poly.bbox_min(), hi = poly.bbox_max();
  const long i0 = static_cast<long>(std::floor((lo.x - anchor.x) / dx)) - 1;
  const long i1 = static_cast<long>(std::ceil((hi.x - anchor.x) / dx)) + 1;
  const long j0 = static_cast<long>(std::floor((lo.y - anchor.y) / dx)) - 1;
  const long j1 = static_cast<long>(std::ceil((hi.y - anchor.y) / dx)) + 1;
  std::vector<LatticePoint> out;
  for (long j = j0; j <= j1; ++j) {
    for (long i = i0; i <= i1; ++i) {
      const Vec2 q{anchor.x + static_cast<double>(i) * dx, anchor.y + static_cast<double>(j) * dx};
      const SignedDistance s = signed_distance(poly, q);
      const double depth = -s.distance;
      if (depth >= dmin && depth < dmax) out.push_back({q, depth, s.normal});
    }
  }
  return out;
}

}  // namespace cc::contact
