#pragma once
// FCL proximity for a 2D profile (docs/numerics.md §6.4). The polygon is extruded into an open prism of
// triangles (no end caps): edge k gives 4 vertices (P_k, -Z), (P_k+1, -Z), (P_k+1, +Z), (P_k, +Z) and
// triangles 2k, 2k+1, so triangle id -> edge k = id/2. BVH: fcl::BVHModel<fcl::OBBRSSd> (OBB/AABB
// models return garbage against a sphere in FCL 0.7.0). The mesh sits in an fcl::CollisionObjectd
// whose transform is the tool pose (tool frame -> world).
//
// A query places a point-like fcl::Sphered probe (radius r_q, default 1e-9 x the profile size) at
// the world point (x, y, 0) and asks fcl::distance with a fresh DistanceResult. |d| = min_distance
// + r_q. The nearest point comes back in the mesh LOCAL (tool) frame in FCL 0.7.0; all geometry is
// done in the tool frame and the sign comes from our own normals (pseudo-normal at edge ends).
// The constructor runs a self-test of that frame convention and throws std::runtime_error if an
// FCL version behaves differently.
//
// Guard: a result that is not finite, negative, names no valid triangle, whose nearest point is not
// on the named edge or not at the reported distance, or that violates the bounds
// dist(q, bbox) <= |d| <= min_j |q - v_j| (v_j: the 4 extreme vertices, which lie on the boundary),
// is replaced by the exact 2D routine and counted (fallbacks()); never silent.
//
// In 3D (issue 33) the prism is the tool across its width, z in [-W, +W] (W: the half-width; the
// profile's characteristic length unless given): a point (x, y, z) with |z| <= W has its nearest point on a
// side face at the same z, so its signed distance and normal are those of (x, y) in 2D; the guard also
// checks that FCL's nearest point lies at that z. The pose stays a rotation about z and a translation in
// x, y (both scenes' tool motions).
//
// Thread safety: query() is const and may be called concurrently; set_pose() must not run
// concurrently with queries.
#include <atomic>
#include <memory>

#include "contact/distance2d.hpp"
#include "contact/polygon.hpp"
#include "contact/vec2.hpp"

namespace cc::contact {

// The raw answer of one FCL distance query, in the form the guard checks.
struct FclRawResult {
  double min_distance = 0.0;   // DistanceResult::min_distance (distance to the probe surface) [m]
  Vec2 nearest{};              // nearest_points[0].xy, as FCL returned it [m]
  double nearest_z = 0.0;      // nearest_points[0].z [m]
  long triangle = -1;          // DistanceResult::b1
};

class FclProfileMesh {
 public:
  // probe_radius <= 0 selects 1e-9 x poly.characteristic_length(); half_width <= 0 the characteristic
  // length as the prism's half extent in z [m]. Runs the frame self-test.
  explicit FclProfileMesh(const Polygon2& poly, double probe_radius = 0.0, double half_width = 0.0);
  ~FclProfileMesh();
  FclProfileMesh(const FclProfileMesh&) = delete;
  FclProfileMesh& operator=(const FclProfileMesh&) = delete;

  const Polygon2& polygon() const { return poly_; }
  double half_width() const { return half_width_; }
  double probe_radius() const { return rq_; }
  std::size_t triangle_count() const { return 2 * poly_.size(); }

  // Tool pose (tool frame -> world): sets the collision object's transform and recomputes its AABB.
  void set_pose(const Pose2& pose);
  const Pose2& pose() const { return pose_; }

  // Signed distance of a world point to the profile; nearest point and normal in the TOOL frame.
  // result.fallback tells whether the exact routine answered (then also counted in fallbacks()).
  SignedDistance query(Vec2 world_point) const;
  // 3D: the signed distance of the world point (x, y, z) to the prism's side faces (nearest point and
  // normal in the tool frame's x, y; the nearest point's z is z). Throws std::domain_error for |z| > the
  // half-width (beyond the tool's end faces, which the prism does not model).
  SignedDistance query(Vec2 world_xy, double z) const;

  // The unguarded FCL answer for a world point at the current pose (z: its third coordinate).
  FclRawResult raw_query(Vec2 world_point, double z = 0.0) const;
  // Guard + sign: turns a raw answer for the tool-frame point q (at z) into a signed distance, or falls
  // back to the exact routine (and counts it) when the raw answer fails a check.
  SignedDistance resolve(Vec2 q_local, const FclRawResult& raw, double z = 0.0) const;

  long fallbacks() const { return fallbacks_.load(std::memory_order_relaxed); }
  void reset_fallbacks() { fallbacks_.store(0, std::memory_order_relaxed); }

  // Frame-convention self-test at a rotated, translated pose (the current pose is unchanged).
  // Throws std::runtime_error with an explanation if FCL no longer answers in the local frame.
  void self_test() const;

 private:
  struct Impl;
  FclRawResult raw_query_at(const Pose2& pose, Vec2 world_point, double z = 0.0) const;

  Polygon2 poly_;
  double rq_ = 0.0, tol_ = 0.0, half_width_ = 0.0;
  Pose2 pose_{};
  std::unique_ptr<Impl> impl_;
  mutable std::atomic<long> fallbacks_{0};
};

}  // namespace cc::contact
