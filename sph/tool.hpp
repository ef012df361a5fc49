#pragma once
// The one tool interface. The solver's step calls a tool only through this class, so a new tool
// model never touches sph/. A tool has prescribed rigid kinematics (see rigid_motion.hpp), may own
// particles flagged Body::Tool inside the particle set (SPH tool) or none (mesh tool), adds its
// contribution to the workpiece rates, and reports its reaction.
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/particles.hpp"

namespace cc::sph {

// What a particle tool may read and write when it sets the state of its own particles each step
// (Tool::update_particle_state). The derived arrays are indexed by particle like Particles.
struct ParticleStateContext {
  Particles& p;
  // The current Verlet list (entries up to 2h + skin): the row of every Body::Tool particle holds all its
  // neighbours; the rows of other particles may hold only half of theirs (the half-list pair loop).
  const NeighbourList& neighbours;
  KernelType kernel;
  double h;                          // smoothing length [m]
  double K, rho0;                    // bulk modulus [Pa] and reference density [kg/m^3] of the EOS
  double* c;                         // sound speed sqrt(K / rho) [m/s]
  double* vol;                       // m / rho [m^2]
  double* sexx;                      // S_xx - p [Pa]
  double* seyy;                      // S_yy - p [Pa]
  double* sezz = nullptr;            // S_zz - p [Pa] (3D only; nullptr in 2D)
  double lz = 0.0;                   // 3D periodic in z: the period [m], for the minimum image of dz; else 0
};

struct ToolDiagnostics {
  long contacts = 0;                    // workpiece particles in contact this step [-]
  double max_penetration_m = 0.0;       // deepest penetration this step [m] (>= 0)
  double min_distance_m = std::numeric_limits<double>::infinity();  // closest workpiece particle [m]
  long fallbacks = 0;                   // proximity queries answered by the exact fallback (cumulative)
};

class Tool {
 public:
  virtual ~Tool() = default;
  virtual std::string name() const = 0;

  // Place the tool at time t [s]: exact rigid kinematics; updates the positions and velocities of
  // the tool's own particles in p, if it has any.
  virtual void move_to(double t, Particles& p) = 0;

  // Called once per step after the solver evaluated the pair rates of p at time t [s] with step dt [s].
  // Adds the tool's contribution to the workpiece accelerations (p.ax, p.ay; p.az in 3D) where it has one, and
  // computes the reaction force on the tool. Must only gather (each particle written by one thread).
  virtual void add_contribution(Particles& p, double t, double dt) = 0;

  // Force on the tool per unit thickness [N/m] (x, y), and torque about the rotation centre [N m/m]. In 3D
  // (particles with z, issue 33) the totals [N] and [N m] (torque about the z axis through the centre), and
  // force_z the out-of-plane force [N] (0 in 2D). Every per-unit-thickness quantity below is likewise a total
  // in 3D ([W] for [W/m]).
  virtual double force_x() const = 0;
  virtual double force_y() const = 0;
  virtual double force_z() const { return 0.0; }
  virtual double torque() const = 0;

  // Rate of work done by the tool on the workpiece [W/m], and the rate of energy that goes into the
  // interface (penalty springs, friction) rather than into the particles [W/m]; both for the energy
  // budget (docs/numerics.md §7.1).
  virtual double power_on_workpiece() const = 0;
  virtual double interface_power() const { return 0.0; }

  // Heat (thermal modes, sph/thermal.hpp), of the last add_contribution, per unit thickness. Particle tools
  // read it from their particles; mesh tools exchange it through their interface law. Defaults: no heat.
  // heat_into_tool: heat flow into the tool body [W/m]; heat_to_particles: heat the tool added to the
  // particles' qdot [W/m] (mesh tools; a particle tool's conduction is the solver's); friction_heat: heat
  // made by friction at the interface [W/m]; tool_temperature: the tool's hottest temperature [K];
  // interface_temperature: the hottest workpiece particle in contact with the tool [K] (NaN: none / no heat).
  virtual double heat_into_tool() const { return 0.0; }
  virtual double heat_to_particles() const { return 0.0; }
  virtual double friction_heat() const { return 0.0; }
  virtual double tool_temperature() const { return std::numeric_limits<double>::quiet_NaN(); }
  virtual double interface_temperature() const { return std::numeric_limits<double>::quiet_NaN(); }

  // Velocity of the tool's material point at (x, y) at the current time [m/s] (in 3D the motion is in the
  // x-y plane: v_z = 0).
  virtual void velocity_at(double x, double y, double& vx, double& vy) const = 0;

  virtual ToolDiagnostics diagnostics() const = 0;

  // The tool's surface outline at the current pose, for output and pictures only: the vertices of
  // the closed profile polygon (counter-clockwise, first vertex not repeated) in world coordinates
  // [m], flattened as x0, y0, x1, y1, ... Default: none (empty).
  virtual std::vector<double> outline_m() const { return {}; }

  // Particle tools: set the state of this tool's own particles (p, rho, S and the derived arrays of the
  // context) by the tool's wall-state rule. The solver calls it every step after its per-particle
  // preparation (EOS with p >= 0 and S = 0 for Body::Tool particles, rule A1) and before the pair loop,
  // at the mid-step time the tool was moved to. Gathers only (each particle written by one thread).
  // Default: nothing (a mesh tool owns no particles; the SPH tool under rule A1 keeps the solver's state).
  virtual void update_particle_state(const ParticleStateContext& ctx) { (void)ctx; }
  // Whether update_particle_state reads ParticleStateContext::neighbours (with the half-list pair loop the
  // solver then builds the full rows of the tool particles at each list rebuild). Default: no.
  virtual bool reads_neighbours() const { return false; }

  // Restart (drivers/checkpoint.*): the state the tool carries from one step to the next besides
  // its kinematics (which follow from the time), as named per-particle arrays. Default: none.
  // load_state() takes what save_state() gave (after the solver's particles are restored) and
  // throws std::invalid_argument if a name or size does not fit.
  using StateArrays = std::vector<std::pair<std::string, std::vector<double>>>;
  virtual StateArrays save_state() const { return {}; }
  virtual void load_state(const StateArrays& s, std::size_t n_particles) {
    (void)n_particles;
    if (!s.empty()) throw std::invalid_argument("tool '" + name() + "' keeps no restart state");
  }
};

}  // namespace cc::sph
