#pragma once
// A closed, counter-clockwise 2D polygon with the per-edge and per-vertex data that the contact
// geometry needs: outward edge normals and vertex pseudo-normals (docs/numerics.md §6.1, §6.4 item 4).
// Edge k runs from vertex k to vertex k+1 (mod n). Vertex k sits between edges k-1 and k.
#include <cstddef>
#include <vector>

#include "contact/vec2.hpp"

namespace cc::contact {

class Polygon2 {
 public:
  // Validates: >= 3 finite vertices, no zero-length edge, positive (CCW) area. Throws
  // std::invalid_argument otherwise. Self-intersection is not checked.
  explicit Polygon2(std::vector<Vec2> vertices);

  std::size_t size() const { return v_.size(); }  // number of vertices = number of edges
  const std::vector<Vec2>& vertices() const { return v_; }
  Vec2 vertex(std::size_t k) const { return v_[k]; }
  Vec2 edge_start(std::size_t k) const { return v_[k]; }
  Vec2 edge_end(std::size_t k) const { return v_[next(k)]; }
  Vec2 edge_vector(std::size_t k) const { return e_[k]; }            // b - a [m]
  double edge_length(std::size_t k) const { return len_[k]; }        // [m]
  double edge_length_sq(std::size_t k) const { return len2_[k]; }    // [m^2]
  // Outward unit normal of edge k: n_k = (dy, -dx)/len for a CCW polygon.
  Vec2 edge_normal(std::size_t k) const { return n_[k]; }
  // Vertex pseudo-normal at vertex k: normalize(n_{k-1} + n_k) (Baerentzen-Aanaes, 2D).
  Vec2 vertex_normal(std::size_t k) const { return vn_[k]; }
  std::size_t next(std::size_t k) const { return k + 1 == v_.size() ? 0 : k + 1; }
  std::size_t prev(std::size_t k) const { return k == 0 ? v_.size() - 1 : k - 1; }

  double area() const { return area_; }  // signed shoelace area, > 0 [m^2]
  Vec2 bbox_min() const { return bmin_; }
  Vec2 bbox_max() const { return bmax_; }
  // Characteristic size: the bounding-box diagonal [m] (scale for relative tolerances).
  double characteristic_length() const { return norm(bmax_ - bmin_); }
  // Indices of the vertices with the smallest x, largest x, smallest y, largest y. They lie on
  // the boundary, so their distances bound the boundary distance of any point from above.
  const std::size_t* extreme_vertices() const { return extreme_; }

 private:
  std::vector<Vec2> v_, e_, n_, vn_;
  std::vector<double> len_, len2_;
  double area_ = 0.0;
  Vec2 bmin_{}, bmax_{};
  std::size_t extreme_[4] = {0, 0, 0, 0};
};

}  // namespace cc::contact
