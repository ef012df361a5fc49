#pragma once
// Updated-Lagrangian 2D plane-strain solid SPH solver (paper Eqs. (10)-(16), docs/numerics.md §2-§4, §7).
//
// Time integration, one pair-loop evaluation per step (docs/numerics.md §4.2, documented choice):
//   positions and velocities: drift-kick-drift leapfrog (symplectic for the mechanical part)
//     x_half = x^n + dt/2 (v^n + u^{n-1/2});  v^{n+1} = v^n + dt a(y_half);
//     x^{n+1} = x_half + dt/2 (v^{n+1} + u^{n+1/2})      (u = XSPH velocity correction)
//   density, deviatoric stress, internal energy: predictor-corrector with lagged rates
//     q_half = q^n + dt/2 q'^{n-1/2};  q^{n+1} = q^n + dt q'(y_half)
//   the velocity used in the rates is v_half = v^n + dt/2 a^{n-1/2}.
// Then radial return, fixed-particle BCs, diagnostics. The plain single-evaluation
// predictor-corrector of docs/numerics.md §4.2(b) was replaced because it gains energy on stiff penalty
// springs (about 13 % per period at omega dt = sqrt(0.1)); drift-kick-drift does not.
// Per step: tool to t+dt/2 -> grid -> EOS + artificial stress -> pair loop (with the Jaumann rate and, with
// --thermal conduction, the heat flow) -> tool contribution -> tool-tool conduction -> corrector (T first) ->
// radial return (+ plastic heat) -> tool to t+dt. Temperature: docs/numerics.md §2.7-§2.8.
#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/material.hpp"
#include "sph/material_jc.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/particles.hpp"
#include "sph/thermal.hpp"
#include "sph/thread_ranges.hpp"
#include "sph/tool.hpp"

namespace cc::sph {

enum class ContinuityForm {
  Volume,  // drho_i/dt = rho_i sum_j V_j (v_i - v_j).grad_i W_ij (docs/numerics.md §2.2; default)
  Mass     // drho_i/dt = sum_j m_j (v_i - v_j).grad_i W_ij (paper Eq. (10))
};

// How the pair loop visits the pairs (issue 18): Half = each pair once from a list of j > i, applied to
// both particles (Newton's third law); Full = every pair from both sides (the gather loop); Cluster = the
// gather over clusters of 8 consecutive particles (contiguous vector loads, docs/numerics.md §9).
enum class PairList { Half, Full, Cluster };  // default: SolverConfig::pair_list; Full = the reference gather

// Scalar type of the pair terms (issue 35, docs/numerics.md §10): Double = everything in double (the
// reference); Mixed = the pair terms (kernel, pair tensor, pair force, continuity, energy and XSPH terms,
// the velocity gradient's terms) in float on relative quantities (r_ij and v_j - v_i formed in double,
// then rounded), their sums over the neighbours, positions, time integration, the constitutive update
// and the budgets in double. Every pair list supports both.
enum class Precision { Double, Mixed };

struct SolverConfig {
  KernelType kernel = KernelType::CubicSpline;
  double h_over_dx = 1.5;          // smoothing length / initial spacing [-]
  double cfl = 0.3;                // dt = cfl h / (c_L + v_ref) [-]
  ContinuityForm continuity = ContinuityForm::Volume;
  bool artificial_viscosity = true;
  double av_alpha = 1.0, av_beta = 1.0, av_eta = 0.1;  // Monaghan AV (docs/numerics.md §3.1)
  bool artificial_stress = true;
  double as_eps = 0.3;             // Gray-Monaghan-Swift artificial stress (docs/numerics.md §3.2)
  double as_n = 4.0;
  double xsph_eps = 0.0;           // XSPH (docs/numerics.md §3.3); 0 = off. Production scenes use 0.5.
  bool gradient_correction = false;  // Randles-Libersky correction of grad v (docs/numerics.md §3.4)
  // Its guard: no correction where the smallest eigenvalue of N is <= lambda_off, full from lambda_full on,
  // linear between (0.5: a flat free surface is corrected in full; docs/numerics.md §3.4).
  double gradient_correction_lambda_off = 0.4, gradient_correction_lambda_full = 0.5;
  // and no correction where rigid tool particles fill this share of the support (sum of V_j W_ij over them),
  // linearly less from 0 on (docs/numerics.md §3.4; particle tools only)
  double gradient_correction_tool_share_off = 0.1;
  // Verlet-list skin as a fraction of h [-]: the list holds pairs closer than 2h + skin h and is
  // rebuilt once a particle has moved more than skin h / 2 since the last build; 0 = every step.
  double neighbour_skin = 0.2;
  PairList pair_list = PairList::Cluster;  // fastest measured (docs/performance.md, issue 18)
  Precision precision = Precision::Double;  // the pair terms' scalar type (--precision double|mixed)
  // Cluster list: skip a row's clusters whose bounding box lies outside the support 2h (their lanes add
  // exact zeros, so the result bits are the same either way; off only to test that).
  bool skip_clusters_outside_support = true;
  // 3D only: the domain is periodic in z with period Lz = zmax - zmin of the 3D constructor's domain (the
  // particles fill [zmin, zmax); docs/numerics.md §11): the grid wraps its layers of cells, the lists and
  // the pair terms take the minimum image in z; Lz must be at least 3 (2h + skin h).
  bool periodic_z = false;
  int health_every = 10;           // steps between health checks
  double rho_ratio_min = 0.9;      // density ratio bounds of the health check [-]
  double rho_ratio_max = 1.1;
  // Reference speed in the CFL bound (e.g. the tool speed) [m/s]; the check uses max(v_ref, max|v|).
  double v_ref = 0.0;
  // If > 0, use this time step [s] instead of the CFL one (tests only).
  double dt_override = 0.0;
  // Workpiece plasticity (sph/material_jc.hpp). EPP uses ElasticPlastic::sigma_y and allocates no
  // temperature, rate or damage arrays (Particles::T/epsdot_p/damage stay empty, nothing is updated).
  // JohnsonCook: flow stress from `jc`, adiabatic heating, Particles::T [K] (initially jc.T_room
  // unless set before initialize()) and Particles::epsdot_p. Damage requires JohnsonCook.
  MaterialModel material = MaterialModel::ElasticPerfectlyPlastic;
  JohnsonCookParams jc{};
  DamageModel damage = DamageModel::None;
  JcDamageParams jc_damage{};
  // Whether tool-workpiece pairs carry the artificial viscosity (--sph-tool-viscosity). The state rule
  // of tool particles belongs to the tool (Tool::update_particle_state, SphTool::set_wall_state).
  bool tool_viscosity = true;
  // Heat (sph/thermal.hpp, docs/numerics.md §2.8). Off: no temperature unless the material is Johnson-Cook,
  // which always heats (Off counts as Adiabatic there). Adiabatic: plastic heating; Particles::T [K]. Conduction:
  // also the Cleary-Monaghan Laplacian over all pairs (tool particles with the tool's k and rho c), tool-tool
  // pairs of the rigid SPH tool from a fixed list, Particles::qdot [W/m]. With Johnson-Cook the workpiece's c_p,
  // chi and initial temperature are the JC set's (jc.c_p, jc.chi, jc.T_room), which replace heat.c_wp, heat.chi
  // and heat.T0.
  ThermalMode thermal = ThermalMode::Off;
  ThermalParams heat{};
};

// A run stopped because a health check failed. what() names the check, the particle and the step.
class UnstableError : public std::runtime_error {
 public:
  UnstableError(std::string check, long particle, long step, const std::string& msg)
      : std::runtime_error(msg), check_(std::move(check)), particle_(particle), step_(step) {}
  const std::string& check() const { return check_; }
  long particle() const { return particle_; }
  long step() const { return step_; }

 private:
  std::string check_;
  long particle_, step_;
};

// Conservation diagnostics (docs/numerics.md §7.1-7.2). Totals are per unit thickness.
struct Budgets {
  double kinetic = 0;           // sum_wp 1/2 m v^2 [J/m]
  double internal = 0;          // sum_wp m e [J/m]
  double interface = 0;         // D_int: energy stored/dissipated in the tool interface [J/m]
  double tool_work = 0;         // W_tool = int P_tool dt [J/m]
  double energy_error() const;  // |E_tot - E_tot(0) - W_tool| / max(W_tool, KE0+...) [-]
  double energy0 = 0;           // E_tot at the start [J/m]
  double px = 0, py = 0;        // sum_wp m v [kg m/s/m]
  double px0 = 0, py0 = 0;
  double impulse_x = 0, impulse_y = 0;  // int (F_tool->wp + F_supports) dt [N s/m]
  double momentum_residual() const;     // relative residual of the momentum budget [-]
  // heat (thermal modes only; 0 otherwise), docs/numerics.md §2.8
  double heat_content = 0, heat_content0 = 0;  // H = sum m c T over every particle with a temperature [J/m]
  double heat_plastic = 0;      // plastic work turned into heat, sum m c dT_plastic [J/m]
  double heat_from_tools = 0;   // int sum_tools Tool::heat_to_particles dt [J/m] (mesh tools)
  double heat_friction = 0;     // int sum_tools Tool::friction_heat dt [J/m]
  double heat_into_tools = 0;   // int sum_tools Tool::heat_into_tool dt [J/m]
  // |H - H0 - plastic - from_tools| / (|plastic| + |from_tools|, or |H0| if both are 0) [-]: conduction
  // only moves heat, so this measures how well the scheme conserves it
  double heat_error() const;
};

// Wall time spent in each phase of step() since initialize() [s] (steady_clock; a few hundred ns
// per step in total). For benchmarks and the driver's profile line, never for physics.
// Extremes of the workpiece density ratio rho/rho0 seen by the health checks since initialize()
// (sampled every SolverConfig::health_every steps; failed JC material excluded from the minimum).
struct DensityExtremes {
  double min_ratio = std::numeric_limits<double>::infinity();
  double max_ratio = -std::numeric_limits<double>::infinity();
  double t_min_s = std::numeric_limits<double>::quiet_NaN();  // time of the minimum [s]
  long particle_min = -1;                                      // particle of the minimum
};

struct PhaseTimes {
  // corrector includes the energy/momentum budget sums (fused, issue 18); predictor includes the tools'
  // move to t + dt/2 and the EOS/artificial-stress pass with the list check (one region, issue 18);
  // neighbours is the list rebuild only; prepare is the tools' wall-state update
  double predictor = 0, neighbours = 0, prepare = 0, pair_loop = 0, tools = 0, corrector = 0,
         budgets_health = 0;
  double total() const {
    return predictor + neighbours + prepare + pair_loop + tools + corrector + budgets_health;
  }
};

class Solver {
 public:
  // dx = initial lattice spacing [m]; grid domain [m] must contain every particle for the whole run.
  Solver(SolverConfig cfg, ElasticPlastic mat, double dx, double xmin, double xmax, double ymin,
         double ymax);
  // 3D (issue 33, docs/numerics.md §11): domain [xmin, xmax] x [ymin, ymax] x [zmin, zmax] [m], every
  // particle added with z. So far: the cluster (default) and full pair lists, double and mixed precision, the
  // elastic - perfectly plastic material, XSPH, fixed particles, periodic z (SolverConfig::periodic_z), tools
  // (Tool::force_z, p.az); no half list, no heat, no gradient correction (initialize() refuses the rest, naming
  // it); the restart state has the z arrays. Budgets, forces and reactions are totals [J], [N].
  Solver(SolverConfig cfg, ElasticPlastic mat, double dx, double xmin, double xmax, double ymin,
         double ymax, double zmin, double zmax);
  int dimension() const { return three_d_ ? 3 : 2; }

  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  // Tools are called in the order added. The solver does not own them.
  void add_tool(Tool* tool) { tools_.push_back(tool); }

  // Must be called once after the particles and tools are set up: time step, initial budgets.
  void initialize();
  // Advances one step. Throws UnstableError when a health check fails.
  void step();
  // Applies the particle tools' wall-state rules (Tool::update_particle_state) to the current state: what
  // a step does before its pair loop. Between steps (before writing a frame) it makes the tool particles'
  // p and rho in the output those of the state the workpiece feels; a rule of A1 (evolved) changes
  // nothing, and no rule changes a workpiece value or a later step (each step applies the rule again).
  void apply_tool_particle_state();
  // Runs all health checks now (also called every cfg.health_every steps).
  void check_health();

  double time() const { return t_; }
  long step_count() const { return step_; }
  double dt() const { return dt_; }
  double dx() const { return dx_; }
  double h() const { return h_; }
  const SolverConfig& config() const { return cfg_; }
  const ElasticPlastic& material() const { return mat_; }
  // Cell grid of the last neighbour-list build (not rebuilt every step; see rebuild_neighbour_list_if).
  const NeighbourGrid& grid() const { return grid_; }
  // CFL time step for the current state [s].
  double cfl_dt() const;

  // Reaction of the fixed particles on the workpiece, F_supp = -sum_fixed m a_unc [N/m] ([N] in 3D).
  double support_force_x() const { return supp_x_; }
  double support_force_y() const { return supp_y_; }
  double support_force_z() const { return supp_z_; }  // 3D only (0 in 2D) [N]
  const Budgets& budgets() const { return budgets_; }
  // Recomputes kinetic/internal energy and momentum from the current state.
  void update_budgets();

  // Neighbour count of particle i (after a step) and the nominal interior count.
  int neighbours(std::size_t i) const { return nnb_[i]; }
  // The gradient correction's tool share of particle i's support, sum over tool neighbours of V_j W_ij [-]
  // (docs/numerics.md §3.4), at the last pair loop; 0 without the correction or without tool particles.
  double tool_share(std::size_t i) const { return tool_share_.empty() ? 0.0 : tool_share_[i]; }
  const PhaseTimes& phase_times() const { return phase_; }
  const DensityExtremes& density_extremes() const { return rho_ext_; }
  void reset_phase_times() { phase_ = PhaseTimes{}; }
  // Number of neighbour-list builds so far (initialize() counts as one).
  long neighbour_builds() const { return nlist_.builds(); }
  // Cluster list with the skip: the fraction of the list's row entries that the last step's pair loop
  // skipped as outside the support (0 for the other lists, with the skip off, or before a step).
  double cluster_skip_fraction() const;
  // Approximate bytes held by the solver (particles, work arrays, grid, neighbour list).
  std::size_t memory_bytes() const;

  // Restart (drivers/checkpoint.*). state_arrays(): by name, every per-particle double array whose
  // value step() reads from the previous step: the particle fields marked `restart` in
  // sph/particle_fields.hpp and the solver's lagged rates (XSPH correction, stress rates). A new particle
  // field is one row of that table; a new solver array that carries state between steps must be added
  // to state_arrays() itself, or restarts stop being bit-identical. After initialize() on the same scene,
  // overwriting these arrays and calling restore_scalars() continues the run bit for bit.
  struct Scalars {
    double t = 0, dt = 0, supp_x = 0, supp_y = 0;
    long step = 0;
    Budgets budgets;
  };
  std::vector<std::pair<const char*, Field*>> state_arrays();
  Scalars scalars() const { return {t_, dt_, supp_x_, supp_y_, step_, budgets_}; }
  // Sets time, step count, dt, support reactions and budgets, and moves the tools to the time.
  void restore_scalars(const Scalars& s);

 private:
  struct PairView;  // what the pair loops read and write (sph/solver_pairs.cpp)
  PairView pair_view();
  // R: the scalar type of the pair terms (double, or float for Precision::Mixed); the sums stay double
  // Dim: 2 or 3 (the gathers are one code for both dimensions; the half list is 2D only)
  template <class R, class K, bool AsN4, bool Corr, bool Heat, int Dim> void pair_loop(const K& kern);
  template <class R, class K, bool AsN4, bool Corr, bool Heat> void pair_loop_half(const K& kern);
  template <class R, class K, bool AsN4, bool Corr, bool Heat, int Dim> void pair_loop_cluster(const K& kern);
  void dispatch_pair_loop();
  // 3D: the z parts of the passes
  void predictor_pass_z(long i0, long i1);
  bool prepare_pass_3d(long i0, long i1);
  void artificial_stress_pass_3d(long i0, long i1);
  void corrector_3d();
  template <class Return>
  void corrector_3d_impl(Return&& ret);
  template <int Dim>
  void jc_return(std::size_t i, bool active, bool dmg, Deviator<Dim>& S);
  void check_config();  // the constructors' checks of cfg_ and the thermal set-up
  // Rebuilds the grid and the Verlet list at the current positions if `moved` (predict_and_prepare()'s
  // finding: some particle moved more than skin/2 since the last build; true forces it) or the check
  // has no saved positions to compare with. Throws UnstableError for a particle off the grid.
  void rebuild_neighbour_list_if(bool moved);
  // True when the moved-particle check applies: a skin > 0 and the positions of the last build saved.
  bool list_positions_saved() const { return cfg_.neighbour_skin > 0.0 && xb_.size() == p_.size(); }
  // Radius of the Verlet list, 2h + skin h [m] (also the grid's cell size).
  double list_radius() const { return (2.0 + std::max(0.0, cfg_.neighbour_skin)) * h_; }
  void build_neighbour_list_at_saved_positions();
  // The health checks of particles [i0, i1) in index order up to the first failing particle (fail_i,
  // -1 if none, and its check), and what they recorded that far: the smallest density ratio with the
  // first particle that has it, the largest ratio and the largest speed (check_health).
  struct HealthScan {
    enum Check { NonFinite, Density, Trace };
    long fail_i = -1;
    Check fail = NonFinite;
    double min_ratio = std::numeric_limits<double>::infinity();
    long particle_min = -1;
    double max_ratio = -std::numeric_limits<double>::infinity();
    double vmax = 0.0;
  };
  HealthScan health_scan(std::size_t i0, std::size_t i1) const;
  // Cuts the particles into the step's thread ranges (sph/thread_ranges.hpp) for omp_get_max_threads()
  // threads: after every list build (force), and when the thread count or the particle count changed.
  void refresh_ranges(bool force);
  // The predictor and the EOS/artificial-stress pass in one parallel region; returns whether some
  // particle moved more than skin/2 since the last list build.
  bool predict_and_prepare();
  // The two passes over particles [i0, i1) (one thread's range in predict_and_prepare): save y^n and
  // predict y^{n+1/2}; EOS + artificial stress tensor per particle, returning whether a particle of the
  // range moved more than skin/2 since the list build. Neither reads the list.
  void predictor_pass(long i0, long i1);
  bool prepare_pass(long i0, long i1);
  template <bool Dmg> bool prepare_pass_impl(long i0, long i1);
  // Cluster list only: the bounding boxes of the clusters that start in [i0, i1) (i0 a multiple of the
  // cluster size; i1 too, or n), from the positions the pair loop will read.
  void cluster_boxes(long i0, long i1);
  const NeighbourList& wall_neighbours();
  void build_tool_heat_pairs();
  void tool_heat_pairs();
  void conduct_half_step();
  void conduct_full_step();
  void apply_tools_and_supports(double t_half);
  void budget_block_sum(long block, long n);
  void add_budget_blocks(bool step);
  void budget_chunk_sum(long chunk);
  long size_budget_chunks(long blocks);
  void corrector();
  template <class Return> void corrector_impl(const Return& plastic_return);
  // tool_share_ at the pair loop's positions (the gradient correction's tool guard, docs/numerics.md §3.4)
  void update_tool_share();

  SolverConfig cfg_;
  ElasticPlastic mat_;
  double dx_, h_, dt_ = 0, t_ = 0;
  long step_ = 0;
  Particles p_;
  NeighbourGrid grid_;
  NeighbourList nlist_;
  ThreadRanges ranges_;              // one index range per thread for every per-particle pass of a step
  NeighbourList tool_rows_;          // half and cluster lists: full rows of the tool particles (Tool::reads_neighbours)
  PairBlocks pair_blocks_;           // fixed blocks and scatter slots of the half list
  std::vector<double> pair_acc_;     // per-quantity accumulators of the half-list pair loop (+ slots)
  Field xb_, yb_;  // positions at the last list build (restart state)
  bool three_d_ = false;
  // 3D only (else empty): z, v_z, S_xz, S_yz at t^n, the XSPH z correction, the rates of S_xz and S_yz, the
  // artificial stress's zz, xz, yz, S_zz - p, and z at the last list build
  Field z0_, vz0_, sxz0_, syz0_, dzdt_, dsxz_, dsyz_, rzz_, rxz_, ryz_, sezz_, zb_;
  std::vector<Tool*> tools_;
  std::vector<std::uint32_t> fixed_idx_;  // fixed particles, index order

  // state at t^n (y^n) and rates f^{n-1/2}
  Field x0_, y0_, vx0_, vy0_, rho0_, sxx0_, syy0_, sxy0_, szz0_, e0_;
  Field dxdt_, dydt_, dsxx_, dsyy_, dsxy_, dszz_;
  // per-particle work arrays
  Field c_, rxx_, ryy_, rxy_;            // sound speed, artificial stress tensor
  Field vol_, sexx_, seyy_, wp_, tl_;    // m/rho, S - p I (xx, yy), 1 for workpiece, 1 for tool
                                                       //   (double, so the pair loops load no bytes)
  std::vector<int> nnb_;
  Field tool_share_;  // gradient correction with tool particles: sum over tool neighbours of V_j W_ij [-]; else empty
  Field cluster_box_;  // cluster list: per cluster of kClusterLanes particles x_min, x_max, y_min, y_max (3D: z_min, z_max) [m]
  std::vector<std::uint32_t> cluster_skips_;  // cluster list: clusters of i's row the last pair loop skipped
  // heat (thermal modes only, else empty): 1/(m c) per particle, plastic heat of the step [J/m], T^n
  // (conduction), and the fixed conduction pairs between rigid tool particles (i, j, V_i V_j k_ij F r^2/(r^2+eta^2))
  Field inv_mc_, dq_plastic_, T0_;
  std::vector<std::uint32_t> thi_, thj_;
  Field thg_;
  bool heat_ = false, conduct_ = false;
  double supp_x_ = 0, supp_y_ = 0, supp_z_ = 0;
  std::vector<double> budget_blocks_;  // per-block partial sums of update_budgets()
  std::vector<double> budget_chunks_;  // per-chunk sums of the block sums (add_budget_blocks)
  std::vector<unsigned char> budget_chunk_ready_;  // chunk summed in the corrector by its thread this step
  Budgets budgets_;
  PhaseTimes phase_;
  DensityExtremes rho_ext_;
  std::vector<HealthScan> health_parts_;  // check_health's per-range results (kept: no allocation)
  double w_dx_ = 1;  // W(dx) for the artificial stress
};

}  // namespace cc::sph
