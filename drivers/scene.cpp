#include "drivers/scene.hpp"

#include "contact/tool_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace cc::drivers {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// Workpiece lattice of nx x ny particles with lower-left cell corner (x0, y0); `fixed(i, j)` marks
// the clamped particles.
template <class Fixed>
void fill_block(SceneSetup& s, double x0, double y0, int nx, int ny, Fixed fixed) {
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      s.x.push_back(x0 + (i + 0.5) * s.dx_m);
      s.y.push_back(y0 + (j + 0.5) * s.dx_m);
      s.body.push_back(fixed(i, j) ? cc::sph::Body::Fixed : cc::sph::Body::Workpiece);
    }
}

void tool_dimensions(SceneSetup& s, const Options& o, double) {
  const cc::contact::ToolProfileParams pp = tool_profile_params(o);
  s.rake_deg = pp.rake_deg;
  s.clearance_deg = pp.clearance_deg;
  s.edge_radius_m = pp.edge_radius;
  s.rake_length_m = pp.rake_length;
  s.flank_length_m = pp.flank_length;
}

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

}  // namespace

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
  const double depth_m = (o.scene == Scene::Orthogonal ? o.feed_mm : o.radial_depth_mm) * 1e-3;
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

double orthogonal_tool_start_x(const cc::contact::ToolProfile& prof, double dx, double length, double height,
                               double tip_y) {
  // Today's placement (tip 1 dx left of the workpiece, an edge radius further) is kept where it is
  // clear already; otherwise the tool moves left until the whole profile is >= 1 dx clear.
  const double lift = prof.bbox_min().y;
  const auto distance_at = [&](double x0) {
    std::vector<cc::contact::Vec2> w;
    for (const auto& v : prof.vertices()) w.push_back({x0 + v.x, tip_y - lift + v.y});
    return profile_box_distance(w, 0.0, length, 0.0, height);
  };
  double hi = -dx - prof.params().edge_radius;
  if (distance_at(hi) >= dx * (1.0 - 1e-9)) return hi;  // round-off of the sharp tip at exactly dx
  // lo: the whole bounding box 2 dx left of the workpiece, clear; hi: not clear. distance_at is
  // non-increasing in x0 (moving a point left never brings it closer to a box on its right or below).
  double lo = -2.0 * dx - prof.bbox_max().x;
  for (int it = 0; it < 200 && hi - lo > 1e-9 * dx; ++it) {
    const double mid = 0.5 * (lo + hi);
    (distance_at(mid) >= dx ? lo : hi) = mid;
  }
  return lo;
}

namespace {

SceneSetup orthogonal(const Options& o) {
  SceneSetup s;
  s.name = "orthogonal";
  const double f = o.feed_mm * 1e-3, L = o.length_mm * 1e-3, H = o.height_mm * 1e-3;
  const double V = o.speed_m_min / 60.0;
  s.dx_m = f / o.resolution;
  s.h_m = o.h_over_dx * s.dx_m;
  s.width_m = (o.width_given ? o.width_mm : 4.0) * 1e-3;
  s.feed_m = f;
  s.y_surface_m = H;
  s.v_ref_m_s = V;
  s.t_end_s = (o.t_end_given ? o.t_end_ms : 0.2) * 1e-3;
  tool_dimensions(s, o, f);
  const int nx = static_cast<int>(std::lround(L / s.dx_m)), ny = static_cast<int>(std::lround(H / s.dx_m));
  if (ny < static_cast<int>(std::ceil(f / s.dx_m)) + 4)
    throw std::invalid_argument("--height-mm: the workpiece must be at least the feed plus 4 particles high");
  // clamp: the last 3 columns (the paper's right boundary), with --support right-bottom also the 3 bottom rows
  const bool bottom = o.support == Support::RightBottom;
  fill_block(s, 0.0, 0.0, nx, ny, [nx, bottom](int i, int j) { return i >= nx - 3 || (bottom && j < 3); });
  // tool at depth f below the surface, its whole profile >= 1 dx clear of the workpiece (for a
  // positive rake: the tip 1 dx left of it; a negative rake face leans forward and moves it back)
  s.tool_angle0_rad = 0.0;
  s.tool_y0_m = H - f;
  s.tool_x0_m = orthogonal_tool_start_x(cc::contact::ToolProfile(tool_profile_params(o)), s.dx_m, nx * s.dx_m,
                                        ny * s.dx_m, s.tool_y0_m);
  s.motion = cc::sph::RigidMotion::translation(V, 0.0, o.ramp_us * 1e-6);
  const double travel = V * s.motion.ramp_integral(s.t_end_s);
  const double tip_end = s.tool_x0_m + travel;
  const double x_fixed = (nx - 3) * s.dx_m;
  if (tip_end > x_fixed - 3.0 * s.h_m) {
    std::ostringstream os;
    os << "--length-mm: the tool travels to x = " << tip_end * 1e3 << " mm in " << s.t_end_s * 1e3
       << " ms, into the fixed boundary at " << x_fixed * 1e3 << " mm; use --length-mm > "
       << (tip_end + 3.0 * s.h_m + 3.0 * s.dx_m) * 1e3 << " or a shorter --t-end-ms";
    throw std::invalid_argument(os.str());
  }
  const double m = 6.0 * s.h_m;
  s.xmin_m = s.tool_x0_m - s.flank_length_m - s.rake_length_m - m;
  s.xmax_m = nx * s.dx_m + m;
  s.ymin_m = -m;
  s.ymax_m = H + std::max(s.rake_length_m, travel) + f + m;
  s.t_window0_s = 0.5 * s.t_end_s;
  s.t_window1_s = s.t_end_s;
  s.parameters = {{"speed_m_min", o.speed_m_min},       {"feed_mm", o.feed_mm},
                  {"rake_deg", o.rake_deg},             {"clearance_deg", o.clearance_deg},
                  {"edge_radius_um", o.edge_radius_um}, {"width_mm", s.width_m * 1e3},
                  {"length_mm", o.length_mm},           {"height_mm", o.height_mm},
                  {"t_end_ms", s.t_end_s * 1e3},        {"ramp_us", o.ramp_us}};
  return s;
}

SceneSetup rotational(const Options& o) {
  SceneSetup s;
  s.name = "rotational";
  const double a = o.radial_depth_mm * 1e-3, R = o.tool_radius_mm * 1e-3, V = o.tip_speed_m_s;
  if (!(R > 2.0 * a))
    throw std::invalid_argument("--tool-radius-mm must exceed twice --radial-depth-mm");
  s.dx_m = a / o.resolution;
  s.h_m = o.h_over_dx * s.dx_m;
  s.width_m = (o.width_given ? o.width_mm : 0.1) * 1e-3;
  s.feed_m = a;
  s.y_surface_m = 0.0;
  s.v_ref_m_s = V;
  tool_dimensions(s, o, a);
  const double th_e = std::acos((R - a) / R);
  const double x_e = R * std::sin(th_e);
  const double margin = std::max(a, 10.0 * s.h_m);
  const int nx = static_cast<int>(std::ceil(2.0 * (x_e + margin) / s.dx_m));
  const int ny = static_cast<int>(std::ceil((a + margin) / s.dx_m));
  const double x0 = -0.5 * nx * s.dx_m, y0 = -ny * s.dx_m;
  fill_block(s, x0, y0, nx, ny, [nx](int i, int j) { return i < 3 || i >= nx - 3 || j < 3; });
  const double omega = V / R;
  const double cx = 0.0, cy = R - a;
  const double dth = 3.0 * s.dx_m / R;
  const double th0 = -th_e - dth;
  s.tool_angle0_rad = th0;
  // tip = O + R(th0) (0, -R)
  s.tool_x0_m = cx + R * std::sin(th0);
  s.tool_y0_m = cy - R * std::cos(th0);
  s.motion = cc::sph::RigidMotion::rotation(cx, cy, omega, 0.0);
  const double t_full = (2.0 * th_e + 2.0 * dth) / omega;
  s.t_end_s = o.t_end_given ? o.t_end_ms * 1e-3 : t_full;
  const double m = 6.0 * s.h_m + s.rake_length_m + s.flank_length_m;
  s.xmin_m = x0 - m;
  s.xmax_m = -x0 + m + V * std::max(0.0, s.t_end_s - t_full);
  s.ymin_m = y0 - 6.0 * s.h_m;
  s.ymax_m = cy + 6.0 * s.h_m;  // the tip region never rises above O within the engagement
  s.ymax_m = std::min(s.ymax_m, s.rake_length_m + s.flank_length_m + a + V * s.t_end_s + 6.0 * s.h_m);
  const double t_in = dth / omega, t_out = (2.0 * th_e + dth) / omega;
  s.t_window0_s = t_in + 0.25 * (t_out - t_in);
  s.t_window1_s = t_in + 0.75 * (t_out - t_in);
  s.parameters = {{"tip_speed_m_s", V},           {"radial_depth_mm", o.radial_depth_mm},
                  {"tool_radius_mm", o.tool_radius_mm}, {"rake_deg", o.rake_deg},
                  {"clearance_deg", o.clearance_deg}, {"edge_radius_um", o.edge_radius_um},
                  {"width_mm", s.width_m * 1e3},   {"t_end_ms", s.t_end_s * 1e3},
                  {"omega_rad_s", omega},          {"engagement_start_ms", t_in * 1e3},
                  {"engagement_end_ms", t_out * 1e3}};
  return s;
}
}  // namespace

void SceneSetup::tool_to_world0(double X, double Y, double& x, double& y) const {
  const double c = std::cos(tool_angle0_rad), s = std::sin(tool_angle0_rad);
  x = tool_x0_m + c * X - s * Y;
  y = tool_y0_m + s * X + c * Y;
}

void SceneSetup::tip(double t, double& x, double& y) const { motion.place(t, tool_x0_m, tool_y0_m, x, y); }

void SceneSetup::directions(double t, double& ecx, double& ecy, double& efx, double& efy) const {
  if (!motion.is_rotation()) {
    ecx = 1.0; ecy = 0.0; efx = 0.0; efy = 1.0;
    return;
  }
  double x, y;
  tip(t, x, y);
  const double rx = x - motion.center_x(), ry = y - motion.center_y();
  const double r = std::hypot(rx, ry);
  const double sgn = motion.omega_nominal() >= 0 ? 1.0 : -1.0;
  ecx = -sgn * ry / r;  // e_theta = e_z x e_r for counter-clockwise rotation
  ecy = sgn * rx / r;
  efx = -rx / r;        // towards the centre: from the workpiece into the tool
  efy = -ry / r;
}

SceneSetup build_scene(const Options& opt) {
  return opt.scene == Scene::Orthogonal ? orthogonal(opt) : rotational(opt);
}

}  // namespace cc::drivers
