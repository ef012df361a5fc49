// The scene table, the geometry rules both scenes share and the scene geometry helpers.
#include "drivers/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "contact/tool_profile.hpp"
#include "drivers/text.hpp"
#include "sph/solver.hpp"

namespace cc::drivers {

SceneModel orthogonal_scene_model();  // scene_orthogonal.cpp
SceneModel rotational_scene_model();  // scene_rotational.cpp

const std::vector<SceneModel>& scene_models() {
  static const std::vector<SceneModel> table = {orthogonal_scene_model(), rotational_scene_model()};
  return table;
}

const SceneModel& scene_model(const std::string& name) {
  for (const auto& m : scene_models())
    if (m.name == name) return m;
  throw std::invalid_argument("unknown scene '" + name + "'");
}

namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

// Distance between segment ab and segment cd [m]; 0 when they cross.
double segment_distance(cc::contact::Vec2 a, cc::contact::Vec2 b, cc::contact::Vec2 c, cc::contact::Vec2 d) {
  using cc::contact::Vec2;
  const auto cross = [](Vec2 u, Vec2 v) { return u.x * v.y - u.y * v.x; };
  const auto orient = [&](Vec2 p, Vec2 q, Vec2 r) { return cross(q - p, r - p); };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return 0.0;
  const auto point_seg = [](Vec2 p, Vec2 u, Vec2 v) {
    const Vec2 e = v - u;
    const double L2 = e.x * e.x + e.y * e.y;
    const double t = L2 > 0 ? std::clamp(((p.x - u.x) * e.x + (p.y - u.y) * e.y) / L2, 0.0, 1.0) : 0.0;
    return std::hypot(p.x - u.x - t * e.x, p.y - u.y - t * e.y);
  };
  return std::min({point_seg(a, c, d), point_seg(b, c, d), point_seg(c, a, b), point_seg(d, a, b)});
}

// What contact::ToolProfile cannot build (e.g. an edge radius whose tangent length r / tan(wedge / 2)
// exceeds a face) is refused naming the option.
void check_profile_builds(const Options& o) {
  try {
    const cc::contact::ToolProfile prof(tool_profile_params(o));
    (void)prof;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::string opt = what.find("edge_radius") != std::string::npos     ? "--edge-radius-um " + num(o.edge_radius_um)
                            : what.find("rake_deg/") != std::string::npos     ? "--rake-deg " + num(o.rake_deg) +
                                                                                " and --clearance-deg " + num(o.clearance_deg)
                            : what.find("clearance_deg") != std::string::npos ? "--clearance-deg " + num(o.clearance_deg)
                            : what.find("rake_deg") != std::string::npos      ? "--rake-deg " + num(o.rake_deg)
                                                                              : "--rake-deg, --clearance-deg, --edge-radius-um";
    fail(opt + ": the tool profile cannot be built (" + what + ")");
  }
}

}  // namespace

void check_scene(const Options& o, std::vector<std::string>& warnings) {
  const SceneModel& scene = scene_model(o.scene);
  const double wedge = 90.0 - o.rake_deg - o.clearance_deg;
  if (wedge <= 5.0)
    fail("--rake-deg " + num(o.rake_deg) + " and --clearance-deg " + num(o.clearance_deg) +
         " leave a tool wedge angle 90 - rake - clearance = " + num(wedge) + " deg; it must exceed 5 deg");
  const double depth_mm = scene.depth_mm(o);
  const double edge_mm = o.edge_radius_um * 1e-3;
  if (edge_mm >= depth_mm)
    fail("--edge-radius-um " + num(o.edge_radius_um) + " (" + num(edge_mm) + " mm) must be smaller than --" +
         scene.depth_option + " " + num(depth_mm));
  check_profile_builds(o);
  const double dx = o.dx_mm();
  if (edge_mm > 0 && edge_mm < dx)
    warnings.push_back("--edge-radius-um " + num(o.edge_radius_um) + " is smaller than the particle spacing dx = " +
                       approx(dx * 1e3) + " um; raise --resolution to resolve the edge");
  const double t_ms = simulated_time_ms(o);
  if (o.ramp_us >= t_ms * 1e3)
    fail("--ramp-us " + num(o.ramp_us) + " must be shorter than the simulated time (" +
         (std::isfinite(o.t_end_ms) ? "--t-end-ms " + num(o.t_end_ms) : std::string("the engagement")) + " = " +
         approx(t_ms * 1e3) + " us)");
  scene.check(o, warnings);
}

double simulated_time_ms(const Options& o) {
  if (std::isfinite(o.t_end_ms)) return o.t_end_ms;
  return scene_model(o.scene).unset_time_ms(o);
}

SceneSetup build_scene(const Options& opt) {
  const SceneModel& m = scene_model(opt.scene);
  std::vector<std::string> warnings;  // parse_options reported them already
  check_scene(opt, warnings);
  SceneSetup s = m.build(opt);
  s.model = &m;
  return s;
}

double profile_box_distance(const std::vector<cc::contact::Vec2>& poly, double x0, double x1, double y0,
                            double y1) {
  using cc::contact::Vec2;
  // a vertex inside the box, or a box corner inside the polygon (even-odd rule): they overlap
  for (const Vec2& q : poly)
    if (q.x >= x0 && q.x <= x1 && q.y >= y0 && q.y <= y1) return 0.0;
  const Vec2 box[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (const Vec2& c : box) {
    bool in = false;
    for (std::size_t k = 0, j = poly.size() - 1; k < poly.size(); j = k++)
      if ((poly[k].y > c.y) != (poly[j].y > c.y) &&
          c.x < (poly[j].x - poly[k].x) * (c.y - poly[k].y) / (poly[j].y - poly[k].y) + poly[k].x)
        in = !in;
    if (in) return 0.0;
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < poly.size(); ++k)
    for (int e = 0; e < 4; ++e)
      best = std::min(best, segment_distance(poly[k], poly[(k + 1) % poly.size()], box[e], box[(e + 1) % 4]));
  return best;
}

cc::contact::ToolProfileParams tool_profile_params(const Options& o) {
  const double depth_m = scene_model(o.scene).depth_mm(o) * 1e-3;
  const double dx = depth_m / o.resolution;
  cc::contact::ToolProfileParams pp;
  pp.rake_deg = o.rake_deg;
  pp.clearance_deg = o.clearance_deg;
  pp.edge_radius = o.edge_radius_um * 1e-6;
  // Only the tip region is modelled: rake face ~3 chip thicknesses, flank ~1.5.
  pp.rake_length = std::max(3.0 * depth_m, 12.0 * dx) + 2.0 * pp.edge_radius;
  pp.flank_length = std::max(1.5 * depth_m, 8.0 * dx) + 2.0 * pp.edge_radius;
  return pp;
}

double periodic_min_width_mm(const Options& o) {
  return 3.0 * (2.0 + cc::sph::SolverConfig{}.neighbour_skin) * o.h_mm();
}

void SceneSetup::set_slab(const Options& o) {
  if (o.dimension != 3) return;
  dimension = 3;
  periodic_z = o.sides == Sides::Periodic;
  nz = std::max(1, static_cast<int>(std::lround(width_m / dx_m)));
  width_m = nz * dx_m;
  tool_side_layers = periodic_z ? 0 : static_cast<int>(std::ceil(std::max(4.0 * h_m, feed_m) / dx_m - 1e-9));
  tool_half_width_m = 0.5 * width_m + tool_side_layers * dx_m;
  const double m = periodic_z ? 0.0 : 6.0 * h_m;  // periodic: the grid's period is the slab's width
  zmin_m = -tool_half_width_m - m;
  zmax_m = tool_half_width_m + m;
}

void SceneSetup::set_tool_profile(const cc::contact::ToolProfileParams& pp) {
  rake_deg = pp.rake_deg;
  clearance_deg = pp.clearance_deg;
  edge_radius_m = pp.edge_radius;
  rake_length_m = pp.rake_length;
  flank_length_m = pp.flank_length;
}

void SceneSetup::tool_to_world0(double X, double Y, double& x, double& y) const {
  const double c = std::cos(tool_angle0_rad), s = std::sin(tool_angle0_rad);
  x = tool_x0_m + c * X - s * Y;
  y = tool_y0_m + s * X + c * Y;
}

void SceneSetup::tip(double t, double& x, double& y) const { motion.place(t, tool_x0_m, tool_y0_m, x, y); }

void SceneSetup::directions(double t, double& ecx, double& ecy, double& efx, double& efy) const {
  model->directions(*this, t, ecx, ecy, efx, efy);
}

}  // namespace cc::drivers
