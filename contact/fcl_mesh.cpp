#include "contact/fcl_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

namespace cc::contact {

namespace {

// tool pose as an FCL transform X = [R(angle) t; 0 1], docs/numerics.md §6.4 item 2
fcl::Transform3d to_fcl(const Pose2& pose) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  fcl::Matrix3d R;
  R << pose.c, -pose.s, 0.0, pose.s, pose.c, 0.0, 0.0, 0.0, 1.0;
  X.linear() = R;
  X.translation() = fcl::Vector3d(pose.t.x, pose.t.y, 0.0);
  return X;
}

// open prism of the polygon: per edge 4 vertices at z = -Z, +Z and 2 triangles, docs/numerics.md §6.4 item 1
std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> extrude(const Polygon2& poly, double Z) {
  std::vector<fcl::Vector3d> verts;
  std::vector<fcl::Triangle> tris;
  verts.reserve(4 * poly.size());
  tris.reserve(2 * poly.size());
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec2 a = poly.edge_start(k), b = poly.edge_end(k);
    const std::size_t i = verts.size();
    verts.emplace_back(a.x, a.y, -Z);
    verts.emplace_back(b.x, b.y, -Z);
    verts.emplace_back(b.x, b.y, Z);
    verts.emplace_back(a.x, a.y, Z);
    tris.emplace_back(i, i + 1, i + 2);  // id 2k
    tris.emplace_back(i, i + 2, i + 3);  // id 2k+1
  }
  auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  mesh->beginModel(static_cast<int>(tris.size()), static_cast<int>(verts.size()));
  mesh->addSubModel(verts, tris);
  mesh->endModel();
  return mesh;
}

}  // namespace

struct FclProfileMesh::Impl {
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> mesh;
  std::shared_ptr<fcl::Sphered> probe;
  fcl::CollisionObjectd tool;
  fcl::DistanceRequestd request;

  Impl(std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> m, double rq)
      : mesh(std::move(m)), probe(std::make_shared<fcl::Sphered>(rq)), tool(mesh) {
    request.enable_nearest_points = true;     // fields set by name, docs/numerics.md §6.4 item 6
    request.enable_signed_distance = false;
    request.gjk_solver_type = fcl::GST_INDEP;
  }
};

FclProfileMesh::FclProfileMesh(const Polygon2& poly, double probe_radius, double half_width) : poly_(poly) {
  const double L = poly_.characteristic_length();
  rq_ = probe_radius > 0.0 ? probe_radius : 1e-9 * L;
  tol_ = 1e-9 * L + 4.0 * rq_;
  half_width_ = half_width > 0.0 ? half_width : L;
  impl_ = std::make_unique<Impl>(extrude(poly_, half_width_), rq_);
  set_pose(Pose2{});
  self_test();
}

FclProfileMesh::~FclProfileMesh() = default;

void FclProfileMesh::set_pose(const Pose2& pose) {
  pose_ = pose;
  impl_->tool.setTransform(to_fcl(pose));
  impl_->tool.computeAABB();
}

FclRawResult FclProfileMesh::raw_query_at(const Pose2& pose, Vec2 w, double z) const {
  fcl::Transform3d probe_tf = fcl::Transform3d::Identity();
  probe_tf.translation() = fcl::Vector3d(w.x, w.y, z);
  fcl::DistanceResultd res;  // fresh per query: update() keeps a running minimum (§6.4 item 3)
  const fcl::Transform3d tool_tf = (&pose == &pose_) ? impl_->tool.getTransform() : to_fcl(pose);
  fcl::distance(impl_->mesh.get(), tool_tf, impl_->probe.get(), probe_tf, impl_->request, res);
  FclRawResult r;
  r.min_distance = res.min_distance;
  r.nearest = {res.nearest_points[0][0], res.nearest_points[0][1]};
  r.nearest_z = res.nearest_points[0][2];
  r.triangle = static_cast<long>(res.b1);
  return r;
}

FclRawResult FclProfileMesh::raw_query(Vec2 world_point, double z) const {
  return raw_query_at(pose_, world_point, z);
}

SignedDistance FclProfileMesh::resolve(Vec2 q, const FclRawResult& raw, double z) const {
  const auto fall_back = [&]() {
    fallbacks_.fetch_add(1, std::memory_order_relaxed);
    SignedDistance s = signed_distance(poly_, q);
    s.fallback = true;
    return s;
  };
  const long ntri = static_cast<long>(triangle_count());
  if (!std::isfinite(raw.min_distance) || raw.min_distance < 0.0 || raw.triangle < 0 ||
      raw.triangle >= ntri || !std::isfinite(raw.nearest.x) || !std::isfinite(raw.nearest.y) ||
      !std::isfinite(raw.nearest_z) || std::abs(raw.nearest_z - z) > tol_)
    return fall_back();
  const double d = raw.min_distance + rq_;  // |distance| to the surface, docs/numerics.md §6.4 item 3
  const std::size_t k = static_cast<std::size_t>(raw.triangle / 2);
  const Vec2 p = raw.nearest;
  // the nearest point must be at distance d from q and lie on edge k
  if (std::abs(norm(q - p) - d) > tol_) return fall_back();
  const Vec2 a = poly_.edge_start(k), e = poly_.edge_vector(k);
  const double len = poly_.edge_length(k);
  if (std::abs(cross(e, p - a)) / len > tol_) return fall_back();
  const double t_raw = dot(p - a, e) / poly_.edge_length_sq(k);
  if (t_raw < -tol_ / len || t_raw > 1.0 + tol_ / len) return fall_back();
  // oracle bounds: dist(q, bbox) <= d <= min_j |q - v_j| over boundary points v_j
  const Vec2 lo = poly_.bbox_min(), hi = poly_.bbox_max();
  const double bx = std::max({lo.x - q.x, 0.0, q.x - hi.x});
  const double by = std::max({lo.y - q.y, 0.0, q.y - hi.y});
  double ub = std::numeric_limits<double>::infinity();
  for (int j = 0; j < 4; ++j) ub = std::min(ub, norm(q - poly_.vertex(poly_.extreme_vertices()[j])));
  if (d > ub + tol_ || d < std::hypot(bx, by) - tol_) return fall_back();

  SignedDistance s;
  s.edge = k;
  s.param = std::clamp(t_raw, 0.0, 1.0);
  s.nearest = p;
  s.normal = sign_normal(poly_, k, s.param, s.at_vertex);
  s.distance = dot(s.normal, q - p) < 0.0 ? -d : d;  // sign from our normals, §6.4 item 4
  return s;
}

SignedDistance FclProfileMesh::query(Vec2 world_point) const {
  return resolve(pose_.to_local(world_point), raw_query(world_point));
}

SignedDistance FclProfileMesh::query(Vec2 world_xy, double z) const {
  if (!(std::abs(z) <= half_width_)) {
    std::ostringstream s;
    s << "FclProfileMesh: the point's z = " << z << " m lies beyond the tool prism's half-width " << half_width_
      << " m (the tool must be wider than the workpiece)";
    throw std::domain_error(s.str());
  }
  return resolve(pose_.to_local(world_xy), raw_query(world_xy, z), z);
}

void FclProfileMesh::self_test() const {
  const double L = poly_.characteristic_length();
  const Pose2 test = Pose2::make(std::numbers::pi / 6.0, Vec2{0.37 * L, -0.21 * L});
  // a point outside the middle of edge 0 at 1 % of its length: its nearest point is known exactly
  const Vec2 mid = poly_.edge_start(0) + 0.5 * poly_.edge_vector(0);
  const Vec2 q_local = mid + (0.01 * poly_.edge_length(0)) * poly_.edge_normal(0);
  const SignedDistance exact = signed_distance(poly_, q_local);
  const Vec2 q_world = test.to_world(q_local);
  const FclRawResult raw = raw_query_at(test, q_world);
  const double tol = 1e-9 * L;
  const bool local_ok = norm(raw.nearest - exact.nearest) < tol;
  const bool world_like = norm(raw.nearest - test.to_world(exact.nearest)) < tol;
  const bool dist_ok = std::abs(raw.min_distance + rq_ - std::abs(exact.distance)) < tol;
  if (local_ok && dist_ok && raw.triangle / 2 == static_cast<long>(exact.edge)) return;
  std::ostringstream s;
  s << "FclProfileMesh self-test failed: FCL's DistanceResult no longer matches the convention this "
       "code was written for (FCL 0.7.0: nearest_points[0] in the mesh LOCAL frame). ";
  if (world_like) s << "nearest_points[0] came back in WORLD coordinates; update FclProfileMesh::resolve. ";
  s << "expected local nearest point (" << exact.nearest.x << ", " << exact.nearest.y << "), distance "
    << std::abs(exact.distance) << ", edge " << exact.edge << "; got (" << raw.nearest.x << ", "
    << raw.nearest.y << "), distance " << raw.min_distance + rq_ << ", triangle " << raw.triangle;
  throw std::runtime_error(s.str());
}

}  // namespace cc::contact
