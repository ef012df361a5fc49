#pragma once
// SPH.NO.F tool (paper §3, docs/numerics.md §5.2): rigid tool particles that act on the workpiece only
// through the SPH continuity and momentum sums (paper Eqs. (10), (14)) and the artificial viscosity.
// No friction model and no coefficient. The particles live in the solver's particle set flagged
// Body::Tool; they are moved rigidly (never integrated), skip XSPH and the constitutive update, and
// carry the wall-state rule of set_wall_state (sph/wall_state.hpp): A1 (default) = density from the
// volume-form continuity, p = max(0, K(rho/rho0 - 1)), S = 0; or extrapolated from the workpiece
// neighbours (Adami et al. 2012). Mass = the workpiece particle mass rho0_wp dx^2.
// Reaction: F_tool = sum over tool particles j of m_j a_j, where a_j is the solver's gather of the
// same pair term over j's non-tool neighbours, i.e. minus the sum of the tool-workpiece pair forces on
// the workpiece (Newton's third law; equal to round-off because the pair term is antisymmetric).
#include <algorithm>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "sph/rigid_motion.hpp"
#include "sph/tool.hpp"
#include "sph/wall_state.hpp"

namespace cc::sph {

class SphTool : public Tool {
 public:
  // Adds one particle per reference position (world coordinates at t = 0) [m] to p, with mass
  // mass [kg/m] and density rho0 [kg/m^3]. dx [m] is the lattice spacing (for diagnostics), h [m]
  // the smoothing length.
  SphTool(const std::vector<double>& X, const std::vector<double>& Y, RigidMotion motion,
          double mass, double rho0, double dx, double h, Particles& p);
  // 3D (issue 33): the particles also get z [m] (the in-plane motion leaves z and v_z = 0 as they are);
  // mass [kg] = rho0 dx^3. The solver's particles must be 3D (every particle added with z).
  SphTool(const std::vector<double>& X, const std::vector<double>& Y, const std::vector<double>& Z,
          RigidMotion motion, double mass, double rho0, double dx, double h, Particles& p);

  std::string name() const override { return "sph"; }
  void move_to(double t, Particles& p) override;
  void add_contribution(Particles& p, double t, double dt) override;
  double force_x() const override { return fx_; }
  double force_y() const override { return fy_; }
  double force_z() const override { return fz_; }
  double torque() const override { return mz_; }
  double power_on_workpiece() const override { return power_; }
  void velocity_at(double x, double y, double& vx, double& vy) const override {
    motion_.velocity(t_, x, y, vx, vy);
  }
  // contacts = workpiece particles within the kernel support of a tool particle; min_distance =
  // closest workpiece-tool particle distance (capped at the support 2h); max_penetration =
  // max(0, dx/2 - min_distance): depth below the geometric surface, which lies dx/2 outside the
  // outer tool-particle layer.
  ToolDiagnostics diagnostics() const override { return diag_; }
  // Heat (--thermal conduction): the conduction into the tool particles from the workpiece (the solver's pair
  // loop; the tool's internal pairs move heat inside it only), its hottest particle, and the hottest workpiece
  // particle within the kernel support 2h of a tool particle.
  double heat_into_tool() const override { return q_in_; }
  double tool_temperature() const override { return T_tool_; }
  double interface_temperature() const override { return T_iface_; }
  // The wall-state rule of the tool particles (default A1, ToolWallState::Evolved).
  void set_wall_state(ToolWallState rule) { wall_state_ = rule; }
  ToolWallState wall_state() const { return wall_state_; }
  // Rule Extrapolated: the state of the tool particles from their workpiece neighbours
  // (sph/wall_state.hpp); rule A1: nothing to do (the solver's continuity and EOS give it).
  void update_particle_state(const ParticleStateContext& ctx) override;
  bool reads_neighbours() const override { return wall_state_ == ToolWallState::Extrapolated; }
  // Acceleration of the material point of tool particle k (0-based within this tool) at the current
  // time: central difference of the exact rigid velocity over +-1 ns (the motion is C1; error
  // O(ns^2 * jerk), far below use).
  void particle_acceleration(std::size_t k, double& ax, double& ay) const;

  const RigidMotion& motion() const { return motion_; }
  std::size_t first_index() const { return first_; }
  std::size_t count() const { return X_.size(); }
  // Torque reference point at time t: the rotation centre, or the moving image of the first
  // reference point given to set_torque_reference (translation).
  void set_torque_reference(double X, double Y) { refX_ = X; refY_ = Y; }
  // The geometric surface the particles fill (the profile polygon), as reference world positions at
  // t = 0 [m] flattened x0, y0, x1, y1, ...; outline_m() places it rigidly at the current time.
  void set_outline(std::vector<double> XY) { outline_ref_ = std::move(XY); }
  std::vector<double> outline_m() const override {
    std::vector<double> out(outline_ref_.size());
    for (std::size_t k = 0; k + 1 < out.size(); k += 2)
      motion_.place(t_, outline_ref_[k], outline_ref_[k + 1], out[k], out[k + 1]);
    return out;
  }

 private:
  void build_reference_grid();
  double nearest_tool_distance(double X, double Y) const;  // in the reference frame
  // The contact diagnostics of the workpiece particles i0 .. i1 - 1 in the tool's box inflated by 2h:
  // contacts (closer than 2h), the closest distance [m], the hottest contact [K] (-inf: none).
  struct ContactScan {
    long contacts = 0;
    double min_dist = std::numeric_limits<double>::infinity();
    double t_iface = -std::numeric_limits<double>::infinity();
    void add(const ContactScan& o) {  // exact in any order
      contacts += o.contacts;
      min_dist = std::min(min_dist, o.min_dist);
      t_iface = std::max(t_iface, o.t_iface);
    }
  };
  ContactScan contact_scan(const Particles& p, double t, std::size_t i0, std::size_t i1) const;

  RigidMotion motion_;
  std::vector<double> X_, Y_;
  bool three_d_ = false;
  std::size_t first_ = 0;
  double dx_, h_, t_ = 0;
  double fx_ = 0, fy_ = 0, fz_ = 0, mz_ = 0, power_ = 0;
  double q_in_ = 0;
  double T_tool_ = std::numeric_limits<double>::quiet_NaN(), T_iface_ = std::numeric_limits<double>::quiet_NaN();
  double refX_ = 0, refY_ = 0;
  ToolDiagnostics diag_;
  // static cell grid of the reference positions (the tool is rigid) for the distance diagnostics
  double gx0_ = 0, gy0_ = 0, gcell_ = 1;
  int gnx_ = 0, gny_ = 0;
  std::vector<std::size_t> gstart_, gidx_;
  double bxmin_ = 0, bxmax_ = 0, bymin_ = 0, bymax_ = 0;  // world AABB of the tool particles
  std::vector<double> outline_ref_;  // profile polygon at t = 0, world [m] (set_outline)
  ToolWallState wall_state_ = ToolWallState::Evolved;
};

}  // namespace cc::sph
