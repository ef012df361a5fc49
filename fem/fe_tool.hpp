#pragma once
// FeTool: the rigid "FE" tool of model (b): a tool profile (surface mesh) with prescribed rigid
// kinematics, penalty normal contact and return-mapped Coulomb friction against the workpiece
// particles (docs/numerics.md §6). It owns no particles.
//
// Pose: the profile's tool frame is placed at `reference` (tool frame -> world at t = 0); at time t
// the RigidMotion is applied on top: x_world(t) = motion.place(t, reference.to_world(x_tool)).
//
// Per step (add_contribution), for every Workpiece particle inside the tool's world AABB inflated
// by r_c + search_margin (cheap prefilter; others are not queried): signed distance s (FCL or the
// exact 2D routine), gap g = s - r_c; if g < 0:
//   f_N = -alpha_c m g n/dt^2 (+ approach damping), f_T by the Coulomb return map with
//   k_t = alpha_c m/dt^2 and v_rel = v_i - v_tool(p_i), p_i the nearest surface point;
//   a_i += (f_N + f_T)/m_i.
// Distance cache (distance_cache = true): a particle whose last query gave signed distance s_q skips
// the query while s_q - |x_i - x_q| - (tool travel since that query) > r_c + search_margin +
// cache_horizon. The signed distance is 1-Lipschitz in the point, and a rigid move of the tool
// changes it by at most the largest displacement of a profile vertex (the displacement field is
// affine, so its maximum over the hull is at a vertex), so such a particle cannot be in contact:
// forces are bit-identical with and without the cache; only the min_distance diagnostic becomes a
// lower bound beyond r_c + search_margin + cache_horizon. The cache needs no restart state.
// The tangential history is stored per particle in the TOOL frame (it rotates with the tool) and
// reset to zero when the particle leaves contact (g >= 0) or the prefilter box.
// A step selects the particles to query in one serial pass in index order (workpiece, inside the
// box, not ruled out by the cache), then queries them in parallel (OpenMP, from 16 queries on; below,
// the fork/join costs more than it saves); only those particles and the last step's contacts are
// written, so the tool's cost per step is one read of x, y, body plus the queries.
// Reductions are serial in index order, so every output is bit-identical for any thread count:
//   F_tool = -sum f_i; torque M = sum ((p_i - c) x (-f_i))_z about c = the rotation centre for a
//   rotating tool, or the world position of the tool-frame origin for a translating one;
//   power_on_workpiece = sum f_i.v_tool(p_i); interface_power = -sum f_i.(v_i - v_tool(p_i))
//   (docs/numerics.md §7.1, model b).
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "contact/fcl_mesh.hpp"
#include "contact/tool_profile.hpp"
#include "contact/vec2.hpp"
#include "sph/particles.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/tool.hpp"

namespace cc::fem {

struct FeToolParams {
  double cf = 0.0;             // Coulomb friction coefficient mu [-], >= 0
  double alpha_c = 0.1;        // penalty fraction alpha_c [-], in (0, 4) (leapfrog limit); <= 0.3 advised
  double damping_xi = 0.0;     // approach damping ratio xi [-], >= 0
  double r_c = 0.0;            // contact offset r_c [m], >= 0: contact when s < r_c
  bool use_fcl = true;         // true: FCL proximity (exact fallback guarded); false: exact 2D routine
  double search_margin = 0.0;  // extra inflation of the AABB prefilter beyond r_c [m], >= 0
  bool distance_cache = true;  // skip queries of particles that provably cannot touch (see above)
  double cache_horizon = 0.0;  // exact distances are kept within r_c + search_margin + this [m], >= 0
  // Heat (--thermal conduction; docs/numerics.md §6.6). A lumped tool body at one temperature T_tool takes
  // from each contact particle i the conductance flow h A_i (T_i - T_tool), A_i = sqrt(m_i / rho_i) its contact
  // length per unit thickness (2D; 3D: (m_i / rho_i)^(2/3), its contact area), and the share beta of the friction heat |f_T . v_t| of slipping contacts; the
  // particle gets -h A_i (T_i - T_tool) + (1 - beta) |f_T . v_t|. C dT_tool/dt = sum of what the tool takes.
  bool heat = false;                // on: needs the particles' qdot (the solver's conduction mode)
  double conductance = 1e7;         // interface conductance h [W/(m^2 K)], [0, 1e12] (assumed, materials.csv)
  double friction_to_tool = 0.1;    // beta [-], [0, 1] (Roethlin et al. 2019 code: 0.9 to the workpiece)
  double tool_heat_capacity = 1.0;  // C = rho c A_profile of the lumped tool [J/(m K)] (3D: times its width, [J/K]), > 0
  double tool_T0 = 298.15;          // initial tool temperature [K], > 0
  // 3D (particles with z, issue 33): the tool is the profile extruded over z in [-half_width_m, half_width_m]
  // [m], > 0 (0: a 2D tool). Contact acts on the prism's side faces: penalty along their normal (which has no
  // z part), Coulomb friction in the tangent plane (it takes v_z); a particle with |z| > half_width_m is
  // beside the tool and not queried (the end faces are not contact surfaces: the scenes make the tool wider
  // than the workpiece and its side flow).
  double half_width_m = 0.0;
};

class FeTool : public sph::Tool {
 public:
  // Throws std::invalid_argument for parameters outside the ranges above.
  FeTool(contact::ToolProfile profile, sph::RigidMotion motion, contact::Pose2 reference,
         FeToolParams params = {});

  std::string name() const override { return "fe"; }
  void move_to(double t, sph::Particles& p) override;
  void add_contribution(sph::Particles& p, double t, double dt) override;
  double force_x() const override { return fx_; }
  double force_y() const override { return fy_; }
  double force_z() const override { return fz_; }
  double torque() const override { return mz_; }
  double power_on_workpiece() const override { return power_; }
  double interface_power() const override { return iface_power_; }
  void velocity_at(double x, double y, double& vx, double& vy) const override;
  sph::ToolDiagnostics diagnostics() const override { return diag_; }
  // The profile polygon's vertices at the current pose (world) [m], x0, y0, x1, y1, ...
  std::vector<double> outline_m() const override;
  // Restart state: the per-particle friction history (tool frame).
  // Heat (params.heat): of the last add_contribution; the tool temperature T_tool is the lumped body's.
  double heat_into_tool() const override { return q_tool_; }
  double heat_to_particles() const override { return q_part_; }
  double friction_heat() const override { return q_fric_; }
  // without heat exchange (params.heat off) the tool body keeps tool_T0
  double tool_temperature() const override { return T_tool_; }
  double interface_temperature() const override { return T_iface_; }
  StateArrays save_state() const override;
  void load_state(const StateArrays& s, std::size_t n_particles) override;

  // Tangential (friction) part of the force on the tool, -sum f_T [N/m] (exactly 0 for cf = 0).
  double friction_force_x() const { return ffx_; }
  double friction_force_y() const { return ffy_; }
  // Contacts of the last step in the Coulomb stick state (|f*| <= mu |f_N|); 0 when cf = 0.
  long stick_contacts() const { return stick_; }
  // Current pose (tool frame -> world), time, centre of the torque.
  const contact::Pose2& pose() const { return pose_; }
  // Proximity queries (FCL or exact) made by the last add_contribution.
  long queries_last_step() const { return queries_; }
  double time() const { return t_; }
  contact::Vec2 torque_centre() const;
  const contact::ToolProfile& profile() const { return profile_; }
  const FeToolParams& params() const { return params_; }
  const sph::RigidMotion& motion() const { return motion_; }
  // World-frame AABB of the tool at the current pose (not inflated).
  contact::Vec2 world_bbox_min() const { return box_lo_; }
  contact::Vec2 world_bbox_max() const { return box_hi_; }
  // Per-particle contact force applied in the last add_contribution [N/m] (0 where not in contact).
  const std::vector<double>& applied_force_x() const { return pfx_; }
  const std::vector<double>& applied_force_y() const { return pfy_; }
  // Per-particle stored tangential force (tool frame) [N/m].
  const std::vector<double>& friction_history_x() const { return htx_; }
  const std::vector<double>& friction_history_y() const { return hty_; }

 private:
  void set_time(double t);
  void ensure_size(std::size_t n);
  // The four steps of add_contribution (fe_tool.cpp says what each does).
  double select_queries(const sph::Particles& p);
  void forget_last_contacts();
  // V: contact::Vec2 (2D) or contact::Vec3 (3D particles: the prism's side faces, friction in 3D)
  template <class V> void contact_of_query(sph::Particles& p, std::size_t k, double t, double dt);
  void reduce_contacts(const sph::Particles& p, double min_dist, double dt);

  contact::ToolProfile profile_;
  sph::RigidMotion motion_;
  contact::Pose2 reference_;
  FeToolParams params_;
  std::unique_ptr<contact::FclProfileMesh> mesh_;  // heap: keeps FeTool movable
  contact::Pose2 pose_{};
  double t_ = 0.0;
  bool placed_ = false;
  contact::Vec2 box_lo_{}, box_hi_{};

  // per-particle state (sized on first use, never inside a step afterwards)
  std::vector<double> htx_, hty_;           // friction history, tool frame
  std::vector<double> pfx_, pfy_;           // applied force (0 except at the last step's contacts)
  std::vector<double> htz_, pfz_, qftz_;    // 3D only (else empty): their z parts and the tangential force's
  // per-query scratch, slot k = the k-th queried particle query_[k] (ascending index)
  std::vector<std::uint32_t> query_;        // particles queried this step
  std::vector<std::uint32_t> contacts_;     // particles in contact at the last step (ascending)
  std::vector<double> qftx_, qfty_;         // tangential part of the applied force
  std::vector<double> qpow_, qint_, qtq_;   // power, interface power, torque contributions
  std::vector<double> qdist_, qgap_;        // signed distance, gap
  std::vector<unsigned char> qstick_;       // 1: in contact and sticking
  std::vector<double> qheat_tool_, qheat_fric_, qheat_part_;  // heat into the tool, friction heat, into i [W/m]
  // distance cache: position, signed distance and tool travel at the particle's last query
  std::vector<double> cqx_, cqy_, cqd_, cqt_;
  double travel_ = 0.0;  // sum over pose changes of the largest vertex displacement [m]
  long queries_ = 0;     // proximity queries in the last add_contribution

  double fx_ = 0, fy_ = 0, fz_ = 0, mz_ = 0, power_ = 0, iface_power_ = 0, ffx_ = 0, ffy_ = 0;
  bool three_d_ = false;  // the particles of the last add_contribution had z
  long stick_ = 0;
  double T_tool_ = 298.15, q_tool_ = 0, q_part_ = 0, q_fric_ = 0;
  double T_iface_ = std::numeric_limits<double>::quiet_NaN();
  sph::ToolDiagnostics diag_{};
};

}  // namespace cc::fem
