#pragma once
// Square-lattice fill of a tool profile for the SPH tool (docs/numerics.md §5.2): a hollow band of
// particles whose outer layer lies dx/2 inside the profile ("model only what the scene needs").
//
// The lattice is aligned with the polygon (tool-frame) axes: points anchor + (i dx, j dx) for all
// integers i, j. A point is kept when its depth d = -signed_distance satisfies
//   dx/2 - 1e-9 dx/2 <= d < dx/2 + n_layers dx - 1e-9 dx,
// the 1e-9 slack makes the two band limits robust to round-off: a row lying exactly dx/2 inside is
// kept and a row exactly dx/2 + n_layers dx inside is dropped, so an aligned face gets n_layers rows.
// On an inclined face the lattice rows do not follow the face, so the outer layer sits between
// dx/2 and 3dx/2 inside there; that is the price of an axis-aligned lattice.
#include <vector>

#include "contact/polygon.hpp"
#include "contact/tool_profile.hpp"
#include "contact/vec2.hpp"

namespace cc::contact {

struct LatticePoint {
  Vec2 x{};           // position in the polygon (tool) frame [m]
  double depth = 0;   // distance from the boundary, > 0 [m]
  Vec2 normal{};      // outward unit normal of the nearest boundary feature (pseudo-normal at vertices)
};

// Throws std::invalid_argument if dx <= 0 or n_layers < 3.
std::vector<LatticePoint> lattice_fill(const Polygon2& poly, double dx, Vec2 anchor = {},
                                       int n_layers = 4);
inline std::vector<LatticePoint> lattice_fill(const ToolProfile& profile, double dx,
                                              Vec2 anchor = {}, int n_layers = 4) {
  return lattice_fill(profile.polygon(), dx, anchor, n_layers);
}

}  // namespace cc::contact
