#pragma once
// Boundary-conforming particle fill of a CONVEX profile for the SPH tool (docs/numerics.md §5.2): layer k
// (k = 0 .. n_layers-1) is the inward offset of the polygon at depth (k + 1/2) dx, sampled along its
// perimeter at a spacing of about dx (each offset edge of length L carries max(1, round(L/dx))
// points, the first at its start vertex). Every face, not only the one a lattice happens to be
// aligned with, is then a straight particle row dx/2 inside the profile, and the first particle
// behind a sharp tip sits at (dx/2)/sin(beta/2) from it (beta = wedge angle), the closest any
// particle of a dx/2-inside layer can be. Points closer than dx/2 to an already placed point of the
// same layer are dropped (short arc segments).
#include <vector>

#include "contact/polygon.hpp"
#include "contact/vec2.hpp"

namespace cc::contact {

// Inward offset of a convex CCW polygon by depth d >= 0 (Sutherland-Hodgman clipping by the shifted
// edge half-planes). Returns fewer than 3 vertices if the polygon vanishes at that depth.
std::vector<Vec2> inward_offset_convex(const Polygon2& poly, double d);

// Throws std::invalid_argument if dx <= 0, n_layers < 1 or the polygon is not convex.
std::vector<Vec2> layered_fill(const Polygon2& poly, double dx, int n_layers = 4);

}  // namespace cc::contact
