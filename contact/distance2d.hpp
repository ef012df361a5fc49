#pragma once
// Exact 2D signed distance from a point to a closed CCW polygon (docs/numerics.md §6.1, §6.4 items 4, 8):
// the ground truth for the FCL path and its production fallback. Negative inside.
#include <cstddef>

#include "contact/polygon.hpp"
#include "contact/vec2.hpp"

namespace cc::contact {

// Edge parameters closer than this to 0 or 1 count as "at a vertex": the sign then comes from the
// vertex pseudo-normal (docs/numerics.md §6.4 item 4).
inline constexpr double kVertexParamTol = 1e-9;

struct SignedDistance {
  double distance = 0.0;  // signed distance [m]: < 0 inside the polygon
  Vec2 nearest{};         // nearest boundary point (polygon frame) [m]
  Vec2 normal{};          // outward unit normal used for the sign: edge normal or vertex pseudo-normal
  std::size_t edge = 0;   // edge of the nearest point
  double param = 0.0;     // parameter of the nearest point along the edge, in [0, 1]
  bool at_vertex = false; // param < kVertexParamTol or > 1 - kVertexParamTol
  bool fallback = false;  // set by the FCL path when the exact routine answered instead
};

// Normal for the sign at parameter t of edge k: the vertex pseudo-normal at the edge ends,
// otherwise the edge normal (docs/numerics.md §6.4 item 4).
inline Vec2 sign_normal(const Polygon2& poly, std::size_t k, double t, bool& at_vertex) {
  if (t < kVertexParamTol) { at_vertex = true; return poly.vertex_normal(k); }
  if (t > 1.0 - kVertexParamTol) { at_vertex = true; return poly.vertex_normal(poly.next(k)); }
  at_vertex = false;
  return poly.edge_normal(k);
}

// Exact signed distance by brute force over all edges: nearest point a + t e with
// t = clamp((q - a).e / |e|^2, 0, 1), sign from n.(q - p) (docs/numerics.md §6.1). First edge wins ties.
SignedDistance signed_distance(const Polygon2& poly, Vec2 q);

}  // namespace cc::contact
