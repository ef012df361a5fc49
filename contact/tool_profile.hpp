#pragma once
// The cutting-tool profile: a closed CCW polygon in the TOOL FRAME.
//
// Tool frame: the sharp-tip reference point (the intersection of the rake and flank faces) is the
// origin, the cutting direction is +x, "up" (away from the workpiece) is +y. The tool body lies
// behind (x < 0) and above the tip.
//   rake face  points (-s sin(alpha), s cos(alpha)), s >= 0   (positive rake leans back)
//   flank face points (-s cos(gamma), s sin(gamma)), s >= 0
// Only the tip region is modelled: the rake face is rake_length long and the flank flank_length
// long (both measured from the sharp-tip reference point); the polygon is closed by a horizontal
// top edge (y = rake end height) and a vertical back edge (x = flank end abscissa). When the rake
// end lies behind the flank end, the top edge vanishes and a single back edge joins them.
//
// Cutting-edge radius r > 0: the tip vertex is replaced by a circular arc tangent to both faces,
// discretised into segments of at most arc_max_angle_deg of arc each. The sharp-tip reference point
// stays at the origin, so the rounded edge lies slightly above and behind it: its centre is at
// distance r/sin(beta/2) from the origin along the wedge bisector (beta = wedge angle) and its lowest
// point is at y = bbox_min().y > 0. A driver that places the tool at a depth of cut must use
// bbox_min().y (the lowest point of the profile), not the origin.
//
// Vertex order (CCW): flank end, [tip | arc points], rake end, [top-back corner]. Edge k runs from
// vertex k to vertex k+1; edge 0 is the flank face.
#include <cstddef>
#include <vector>

#include "contact/polygon.hpp"
#include "contact/vec2.hpp"

namespace cc::contact {

struct ToolProfileParams {
  double rake_deg = 17.5;        // rake angle alpha [deg], allowed (-45, 90), wedge > 5 deg
  double clearance_deg = 7.0;    // clearance angle gamma [deg], allowed (0, 45], wedge > 5 deg
  double edge_radius = 0.0;      // cutting-edge radius r [m], >= 0; tangent length < face lengths
  double rake_length = 1e-3;     // rake face length from the sharp-tip reference point [m], > 0
  double flank_length = 1e-3;    // flank face length from the sharp-tip reference point [m], > 0
  double arc_max_angle_deg = 10.0;  // largest arc angle per edge segment [deg], allowed (0, 45]
};

class ToolProfile {
 public:
  // Throws std::invalid_argument naming the offending field and its allowed range.
  explicit ToolProfile(const ToolProfileParams& params);

  const ToolProfileParams& params() const { return params_; }
  const Polygon2& polygon() const { return poly_; }
  const std::vector<Vec2>& vertices() const { return poly_.vertices(); }
  std::size_t edge_count() const { return poly_.size(); }
  Vec2 edge_normal(std::size_t k) const { return poly_.edge_normal(k); }
  Vec2 vertex_normal(std::size_t k) const { return poly_.vertex_normal(k); }
  Vec2 bbox_min() const { return poly_.bbox_min(); }
  Vec2 bbox_max() const { return poly_.bbox_max(); }
  double size() const { return poly_.characteristic_length(); }  // bbox diagonal [m]

  // Wedge angle beta = 90 deg - rake - clearance [deg].
  double wedge_angle_deg() const { return 90.0 - params_.rake_deg - params_.clearance_deg; }
  // Unit direction along the rake face, from the edge towards the rake end: (-sin a, cos a).
  Vec2 rake_direction() const { return rake_dir_; }
  // Outward unit normal of the rake face (pointing into the chip): (cos a, sin a).
  Vec2 rake_normal() const { return rake_n_; }
  // Unit direction along the flank face, from the edge backwards: (-cos g, sin g).
  Vec2 flank_direction() const { return flank_dir_; }
  // Outward unit normal of the flank face (pointing into the machined surface): (-sin g, -cos g).
  Vec2 flank_normal() const { return flank_n_; }
  // Edge indices of the faces; top_edge() is -1 when the top edge vanishes.
  std::size_t flank_edge() const { return 0; }
  std::size_t rake_edge() const { return rake_edge_; }
  long top_edge() const { return top_edge_; }
  std::size_t back_edge() const { return poly_.size() - 1; }
  // Number of arc segments of the rounded edge (0 for a sharp tool).
  std::size_t arc_segments() const { return arc_segments_; }
  // Centre of the edge-radius arc (the origin for a sharp tool) [m].
  Vec2 edge_centre() const { return edge_centre_; }

 private:
  ToolProfileParams params_;
  Vec2 rake_dir_{}, rake_n_{}, flank_dir_{}, flank_n_{}, edge_centre_{};
  std::size_t rake_edge_ = 1, arc_segments_ = 0;
  long top_edge_ = 2;
  Polygon2 poly_;  // declared last: built by build() after the members above are initialised

  // Validates params, fills the face data and indices of `self`, returns the polygon vertices.
  static std::vector<Vec2> build(const ToolProfileParams& p, ToolProfile& self);
};

}  // namespace cc::contact
