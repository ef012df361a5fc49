#pragma once
// The two reference scenes of the paper (docs/scenes.md), built from the options:
// workpiece and fixed particles, the neighbour-grid domain, the tool profile parameters, the tool's
// pose at t = 0 and its prescribed motion, the simulated time and the force directions.
//
// Tool frame (contact/ profile convention): tip at the origin, cutting direction +x, +y away from
// the workpiece. World = T0 + R(angle0) * tool frame at t = 0, then the RigidMotion.
//
// Orthogonal (paper Fig. 2a): workpiece [0, L] x [0, H]; its last 3 columns (x > L - 3 dx) are fixed
//   (the paper's right boundary), with --support right-bottom also its 3 bottom rows. The tool's lowest
//   point starts at height H - f, its tip 1 dx left of the workpiece, or further left where the profile
//   (a negative rake face leaning forward) would come closer than 1 dx; it moves at +Vc with a C1 start
//   ramp. Fc = -F.x, Ff = +F.y (docs/numerics.md §5.3).
// Rotational (paper Fig. 2b): surface y = 0, centre O = (0, R - a). At angle 0 the tip is at its
//   lowest point (0, -a). The engaged chord is |x| <= x_e = R sin(theta_e), cos(theta_e) = (R - a)/R.
//   Only the engagement zone is modelled: workpiece x in [-x_e - m, x_e + m], y in [-(a + d), 0],
//   m = d = max(a, 10 h); left, bottom and right boundaries 3 layers fixed. The tool starts 3 dx of arc
//   before entry and the default run ends 3 dx of arc after exit. Fc/Ff at the tip: e_c = e_theta,
//   e_f = -e_r (docs/numerics.md §5.3); Fx, Fy, torque about O are written too.
#include <string>
#include <utility>
#include <vector>

#include "contact/tool_profile.hpp"
#include "drivers/options.hpp"
#include "sph/particles.hpp"
#include "sph/rigid_motion.hpp"

namespace cc::drivers {

struct SceneSetup {
  std::string name;                      // "orthogonal" | "rotational"
  double dx_m = 0, h_m = 0, width_m = 0;
  double xmin_m = 0, xmax_m = 0, ymin_m = 0, ymax_m = 0;  // neighbour-grid domain
  std::vector<double> x, y;              // workpiece and fixed particle centres [m]
  std::vector<cc::sph::Body> body;
  // tool profile (tool frame) and placement
  double rake_deg = 0, clearance_deg = 0, edge_radius_m = 0, rake_length_m = 0, flank_length_m = 0;
  double tool_angle0_rad = 0, tool_x0_m = 0, tool_y0_m = 0;
  cc::sph::RigidMotion motion = cc::sph::RigidMotion::translation(0, 0, 0);
  double t_end_s = 0;
  double v_ref_m_s = 0;                  // tool speed for the CFL bound
  double y_surface_m = 0;                // original free surface
  double feed_m = 0;                     // uncut chip thickness (orthogonal) / radial depth (rotational)
  double t_window0_s = 0, t_window1_s = 0;  // window of the comparison table's means
  std::vector<std::pair<std::string, double>> parameters;  // scene parameters, unit in the name

  // World position of the tool tip and the unit cutting / feed directions at time t.
  void tip(double t, double& x, double& y) const;
  void directions(double t, double& ecx, double& ecy, double& efx, double& efy) const;
  // Maps a tool-frame point to world coordinates at t = 0.
  void tool_to_world0(double X, double Y, double& x, double& y) const;
  bool rotational() const { return motion.is_rotation(); }
};

// Throws std::invalid_argument with a message naming the field when the geometry cannot be built.
SceneSetup build_scene(const Options& opt);

// The tool profile the scene builds from the options (rake, clearance, edge radius, face lengths:
// rake face max(3 depth, 12 dx) + 2 r, flank max(1.5 depth, 8 dx) + 2 r).
cc::contact::ToolProfileParams tool_profile_params(const Options& opt);
// Distance [m] between a closed polygon (vertices in order) and the box [x0, x1] x [y0, y1]; 0 if
// they overlap.
double profile_box_distance(const std::vector<cc::contact::Vec2>& poly, double x0, double x1, double y0,
                            double y1);
// Orthogonal scene: x of the tool-frame origin at t = 0 [m] for a tool whose lowest point is at
// tip_y, such that the whole profile is at least dx clear of the workpiece [0, length] x [0, height]:
// -dx - r (the tip 1 dx left of the workpiece) when that is clear, else the largest x that is.
double orthogonal_tool_start_x(const cc::contact::ToolProfile& prof, double dx, double length, double height,
                               double tip_y);

}  // namespace cc::drivers
