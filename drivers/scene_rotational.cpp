// The rotational scene (paper Fig. 2b; see scene.hpp): the tool tip on a circle of radius R dips
// a below the flat surface; only the engagement zone of the workpiece is modelled.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "drivers/scene.hpp"
#include "drivers/text.hpp"

namespace cc::drivers {

namespace {

void rotational_defaults(Options& o) {
  if (!o.width_given) o.width_mm = 0.1;
  if (!o.t_end_given) o.t_end_ms = std::numeric_limits<double>::quiet_NaN();
}

void check_rotational(const Options& o, std::vector<std::string>&) {
  if (o.tool_radius_mm <= 2.0 * o.radial_depth_mm)
    throw std::invalid_argument("--tool-radius-mm " + num(o.tool_radius_mm) + " must exceed twice --radial-depth-mm " +
                                num(o.radial_depth_mm) +
                                " (the tip circle must dip in and leave the workpiece again)");
}

// ((arc + 4a)/dx + 6) (2a/dx + 3), arc = 2 sqrt(2 R a - a^2) the engaged chord
double rotational_particles(const Options& o) {
  const double dx = o.dx_mm();
  const double R = o.tool_radius_mm, a = o.radial_depth_mm;
  const double chord_mm = 2.0 * std::sqrt(std::max(0.0, 2.0 * R * a - a * a));
  return ((chord_mm + 4.0 * a) / dx + 6.0) * (2.0 * a / dx + 3.0);
}

SceneSetup build_rotational(const Options& o) {
  SceneSetup s;
  s.name = "rotational";
  const double a = o.radial_depth_mm * 1e-3, R = o.tool_radius_mm * 1e-3, V = o.tip_speed_m_s;
  s.dx_m = a / o.resolution;
  s.h_m = o.h_over_dx * s.dx_m;
  s.width_m = (o.width_given ? o.width_mm : 0.1) * 1e-3;
  s.feed_m = a;
  s.y_surface_m = 0.0;
  s.v_ref_m_s = V;
  const cc::contact::ToolProfileParams pp = tool_profile_params(o);
  s.set_tool_profile(pp);
  const double th_e = std::acos((R - a) / R);
  const double x_e = R * std::sin(th_e);
  const double margin = std::max(a, 10.0 * s.h_m);
  const int nx = static_cast<int>(std::ceil(2.0 * (x_e + margin) / s.dx_m));
  const int ny = static_cast<int>(std::ceil((a + margin) / s.dx_m));
  const double x0 = -0.5 * nx * s.dx_m, y0 = -ny * s.dx_m;
  s.set_slab(o);  // 3D: the slab's layers (before add_block)
  s.add_block(x0, y0, nx, ny, [nx](int i, int j) { return i < 3 || i >= nx - 3 || j < 3; });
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

// At the tool tip: e_c = e_theta, e_f = -e_r (towards the centre O: from the workpiece into the tool).
void rotational_directions(const SceneSetup& s, double t, double& ecx, double& ecy, double& efx, double& efy) {
  double x, y;
  s.tip(t, x, y);
  const double rx = x - s.motion.center_x(), ry = y - s.motion.center_y();
  const double r = std::hypot(rx, ry);
  const double sgn = s.motion.omega_nominal() >= 0 ? 1.0 : -1.0;
  ecx = -sgn * ry / r;  // e_theta = e_z x e_r for counter-clockwise rotation
  ecy = sgn * rx / r;
  efx = -rx / r;
  efy = -ry / r;
}

}  // namespace

double rotational_engagement_ms(const Options& o) {
  const double R = o.tool_radius_mm, a = o.radial_depth_mm;
  if (!(R > a) || !(o.tip_speed_m_s > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double arc_mm = R * 2.0 * std::acos((R - a) / R);
  return arc_mm / o.tip_speed_m_s;  // mm / (m/s) = ms
}

SceneModel rotational_scene_model() {
  return {.name = "rotational", .options = {"tip-speed-m-s", "radial-depth-mm", "tool-radius-mm"},
          .depth_mm = [](const Options& o) { return o.radial_depth_mm; }, .depth_option = "radial-depth-mm",
          .apply_defaults = rotational_defaults, .unset_time_ms = rotational_engagement_ms,
          .check = check_rotational, .workpiece_particles = rotational_particles, .build = build_rotational,
          .directions = rotational_directions,
          .force_xy_torque = true, .chip_metrics = false};
}

}  // namespace cc::drivers
