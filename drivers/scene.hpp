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
#include <algorithm>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "contact/tool_profile.hpp"
#include "drivers/options.hpp"
#include "sph/particles.hpp"
#include "sph/rigid_motion.hpp"

namespace cc::drivers {

struct SceneModel;

struct SceneSetup {
  std::string name;                      // "orthogonal" | "rotational"
  const SceneModel* model = nullptr;     // the scene-table entry that built it
  double dx_m = 0, h_m = 0, width_m = 0;
  double xmin_m = 0, xmax_m = 0, ymin_m = 0, ymax_m = 0;  // neighbour-grid domain
  std::vector<double> x, y;              // workpiece and fixed particle centres [m]
  std::vector<cc::sph::Body> body;
  // 3D (--dimension 3, docs/numerics.md §11; dimension 2 leaves the rest 0 / empty): the slab of nz particle
  // layers z_k = -b/2 + (k + 1/2) dx (width_m = b = nz dx), z of every particle above, the grid's z range [m],
  // the tool's half width in z [m] (the FE prism and the SPH tool's layers: b/2 + tool_side_layers dx), and
  // whether the z faces are periodic.
  int dimension = 2;
  int nz = 0, tool_side_layers = 0;
  std::vector<double> z;
  double zmin_m = 0, zmax_m = 0, tool_half_width_m = 0;
  bool periodic_z = false;
  // Makes the scene 3D when opt asks for it (after dx_m, h_m, width_m and feed_m are set, before add_block):
  // nz = round(b / dx) >= 1 layers, b = nz dx; free sides: the tool max(4 h, feed) wider on each side (rounded
  // up to whole layers), the grid 6 h beyond the tool; periodic: tool and grid exactly [-b/2, b/2).
  void set_slab(const Options& opt);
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
  std::vector<std::pair<std::string, std::string>> text_parameters;  // scene choices, e.g. support

  // World position of the tool tip and the unit cutting / feed directions at time t (the scene's rule).
  void tip(double t, double& x, double& y) const;
  void directions(double t, double& ecx, double& ecy, double& efx, double& efy) const;
  // Copies the profile's angles [deg], edge radius and face lengths [m] into the fields above.
  void set_tool_profile(const cc::contact::ToolProfileParams& pp);
  // Maps a tool-frame point to world coordinates at t = 0.
  void tool_to_world0(double X, double Y, double& x, double& y) const;
  // Adds a lattice of nx x ny particles with lower-left cell corner (x0, y0) [m]; fixed(i, j) marks
  // the clamped ones. Stored in tiles of kTileX x kTileY sites (tile rows bottom to top, tiles left to
  // right, row by row inside a tile), so that 8 consecutive particles are a compact 4 x 2 patch: the
  // solver's cluster of 8 (sph/neighbour_list.hpp) then visits ≈ 65 lanes per particle instead of the
  // 83 of a row strip (docs/performance.md, session 6). The order changes no physics.
  // In 3D (set_slab) every site is a column of nz particles, stored in tiles of 2 x 2 x 2 (z innermost among
  // the tiles), so that a cluster of 8 is a compact cube.
  static constexpr int kTileX = 4, kTileY = 2, kTile3 = 2;
  template <class Fixed>
  void add_block(double x0, double y0, int nx, int ny, Fixed fixed) {
    if (dimension == 3) {
      for (int jt = 0; jt < ny; jt += kTile3)
        for (int it = 0; it < nx; it += kTile3)
          for (int kt = 0; kt < nz; kt += kTile3)
            for (int k = kt; k < std::min(nz, kt + kTile3); ++k)
              for (int j = jt; j < std::min(ny, jt + kTile3); ++j)
                for (int i = it; i < std::min(nx, it + kTile3); ++i) {
                  x.push_back(x0 + (i + 0.5) * dx_m);
                  y.push_back(y0 + (j + 0.5) * dx_m);
                  z.push_back(-0.5 * width_m + (k + 0.5) * dx_m);
                  body.push_back(fixed(i, j) ? cc::sph::Body::Fixed : cc::sph::Body::Workpiece);
                }
      return;
    }
    for (int jt = 0; jt < ny; jt += kTileY)
      for (int it = 0; it < nx; it += kTileX)
        for (int j = jt; j < std::min(ny, jt + kTileY); ++j)
          for (int i = it; i < std::min(nx, it + kTileX); ++i) {
            x.push_back(x0 + (i + 0.5) * dx_m);
            y.push_back(y0 + (j + 0.5) * dx_m);
            body.push_back(fixed(i, j) ? cc::sph::Body::Fixed : cc::sph::Body::Workpiece);
          }
  }
};

// One entry of the scene table: what the options, the size guard, the driver and the output ask of
// a scene. Adding a scene: its own file with a function returning its SceneModel, its options in
// the option table (options.cpp) and one line in scene_models() (scene.cpp).
struct SceneModel {
  std::string name;                     // --scene value, file-name part, root attribute "scene"
  std::vector<std::string> options;     // option names (no dashes) that only this scene reads
  // The length --resolution divides [mm]: dx = depth_mm / resolution; depth_option names it (no dashes).
  std::function<double(const Options&)> depth_mm;
  std::string depth_option;
  // Scene defaults of the options the user did not give (after every given value is set).
  std::function<void(Options&)> apply_defaults;
  // Simulated time [ms] when --t-end-ms is unset (NaN); NaN for a scene that always sets it.
  std::function<double(const Options&)> unset_time_ms;
  // The scene's own geometry rules; throws std::invalid_argument naming the option (see check_scene).
  std::function<void(const Options&, std::vector<std::string>& warnings)> check;
  // Rough workpiece + fixed particle count (the size guard; the tool is added by estimate_particles).
  std::function<double(const Options&)> workpiece_particles;
  std::function<SceneSetup(const Options&)> build;  // options checked by check_scene
  // Unit cutting and feed directions at time t (SceneSetup::directions; Fc = -F.e_c, Ff = +F.e_f).
  std::function<void(const SceneSetup&, double t, double& ecx, double& ecy, double& efx, double& efy)> directions;
  bool force_xy_torque = false;  // /force also holds Fx_N, Fy_N, torque_Nm
  bool chip_metrics = false;     // chip, contact length, rake stand-off, depth-of-cut error are measured
};

// The scene table (orthogonal, rotational) and its lookup; scene_model() throws
// std::invalid_argument for an unknown name.
const std::vector<SceneModel>& scene_models();
const SceneModel& scene_model(const std::string& name);

// Every geometry rule of the options, in one place: the tool profile (wedge angle, edge radius,
// what contact::ToolProfile can build), the start ramp against the simulated time, then the scene's
// own check. Throws std::invalid_argument naming the option(s); notes go to `warnings`.
void check_scene(const Options& opt, std::vector<std::string>& warnings);

// Simulated time [ms]: --t-end-ms, or the scene's time when it is unset.
double simulated_time_ms(const Options& opt);

// Checks (check_scene) and builds the scene of the options. Throws std::invalid_argument with a
// message naming the field when the geometry cannot be built.
SceneSetup build_scene(const Options& opt);

// --sides periodic: the narrowest slab width the periodic cell grid takes [mm], three cells of the Verlet list's
// radius (2 + skin) h (sph/neighbour_grid.hpp).
double periodic_min_width_mm(const Options&);

// Orthogonal default workpiece length [mm]: the tool tip's end position (travel v (t_end - ramp/2) from
// 1 dx left of the workpiece) + the depth-of-cut band 2.5 feed ahead of it + 3 h + 3 dx (fixed columns),
// rounded up to 0.1 mm.
double default_length_mm(const Options&);
// Duration of the rotational engagement, tip below the surface [ms]: R * 2 acos((R - a)/R) / v_tip.
double rotational_engagement_ms(const Options&);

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
