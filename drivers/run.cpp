#include "drivers/run.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <initializer_list>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "contact/tool_profile.hpp"
#include "cutcompare_version.hpp"
#include "drivers/block_stats.hpp"
#include "drivers/checkpoint.hpp"
#include "drivers/chip_metrics.hpp"
#include "drivers/output_h5.hpp"
#include "drivers/scene.hpp"
#include "drivers/thread_governor.hpp"
#include "drivers/wait_policy.hpp"
#include "drivers/tool_model.hpp"
#include "sph/solver.hpp"

namespace cc::drivers {

std::atomic<int>& interrupt_signal() {
  static std::atomic<int> flag{0};
  return flag;
}

namespace {

cc::sph::SolverConfig solver_config(const Options& o, const SceneSetup& s) {
  cc::sph::SolverConfig c;
  c.kernel = o.kernel;
  c.h_over_dx = o.h_over_dx;
  c.cfl = o.cfl;
  c.continuity = o.continuity;
  c.artificial_viscosity = o.av_alpha > 0 || o.av_beta > 0;
  c.av_alpha = o.av_alpha;
  c.av_beta = o.av_beta;
  c.artificial_stress = o.art_stress > 0;
  c.as_eps = o.art_stress;
  c.xsph_eps = o.xsph;
  c.gradient_correction = o.gradient_correction;
  c.pair_list = o.pair_list;
  c.precision = o.precision;
  c.health_every = o.health_every;
  c.rho_ratio_min = o.rho_ratio_min;
  c.rho_ratio_max = o.rho_ratio_max;
  c.v_ref = s.v_ref_m_s;
  c.tool_viscosity = o.sph_tool_viscosity;
  c.periodic_z = s.periodic_z;  // 3D --sides periodic: the slab's period is its width (SceneSetup::set_slab)
  // Workpiece material (sph/material_jc.hpp); constants in SI / kelvin.
  c.material = o.material;
  if (o.material == cc::sph::MaterialModel::JohnsonCook) {
    c.jc.A = o.jc_a_mpa * 1e6;
    c.jc.B = o.jc_b_mpa * 1e6;
    c.jc.n = o.jc_n;
    c.jc.C = o.jc_c;
    c.jc.m = o.jc_m;
    c.jc.epsdot0 = o.jc_epsdot0;
    c.jc.T_melt = o.jc_tmelt_c + cc::sph::kCelsiusToKelvin;
    c.jc.T_room = o.jc_troom_c + cc::sph::kCelsiusToKelvin;
    c.jc.c_p = o.cp_j_kg_k;
    c.jc.chi = o.taylor_quinney;
  }
  // Heat (sph/thermal.hpp): for JC the solver takes c_p, chi and T0 from the JC set filled above
  c.thermal = o.thermal;
  c.heat.k_wp = o.conductivity_w_mk;
  c.heat.c_wp = o.cp_j_kg_k;
  c.heat.chi = o.taylor_quinney;
  c.heat.k_tool = o.tool_conductivity_w_mk;
  c.heat.rho_tool = o.tool_density_kg_m3;
  c.heat.c_tool = o.tool_cp_j_kg_k;
  c.heat.T0 = o.jc_troom_c + cc::sph::kCelsiusToKelvin;
  c.damage = o.damage;
  if (o.damage == cc::sph::DamageModel::JohnsonCook) {
    c.jc_damage = {o.jc_d1, o.jc_d2, o.jc_d3, o.jc_d4, o.jc_d5};
  }
  return c;
}

class Progress {
 public:
  Progress(bool enabled, std::string label, double t_end)
      : on_(enabled && isatty(STDERR_FILENO)), label_(std::move(label)), t_end_(t_end),
        t0_(std::chrono::steady_clock::now()) {}
  void update(double t, long steps) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const double frac = t / t_end_;
    const double eta = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
    std::fprintf(stderr, "\r[%s] %5.1f %%  t = %.4f ms  %.0f steps/s  ETA %.0f s   ", label_.c_str(),
                 100.0 * frac, t * 1e3, steps / std::max(el, 1e-9), eta);
    std::fflush(stderr);
  }
  void done() {
    if (on_) std::fprintf(stderr, "\r%*s\r", 100, "");
  }

 private:
  bool on_;
  std::string label_;
  double t_end_;
  std::chrono::steady_clock::time_point t0_, last_{};
};

void set_if_finite(RunWriter& out, const std::string& name, double v) {
  if (std::isfinite(v)) out.set_attribute(name, v);
}

void set_attributes(RunWriter& out, std::initializer_list<std::pair<const char*, double>> values) {
  for (const auto& [name, v] : values) out.set_attribute(name, v);
}

// Depth-of-cut error (scenes with chip metrics), one value per force sample: mean vertical
// displacement of the top-row workpiece particles whose initial x lies 1.5 to 2.5 feeds ahead of the
// tool tip (ahead of the primary shear zone, which meets the surface ~1.3 feeds ahead at a 38 deg
// shear angle); NaN where that band is not wholly on free workpiece particles. Workpiece particles
// come first in p in the scene's order, so scene.x/y are their initial positions.
class DepthOfCutProbe {
 public:
  explicit DepthOfCutProbe(const SceneSetup& scene) : scene_(scene), on_(scene.model->chip_metrics) {
    if (on_)
      for (std::size_t i = 0; i < scene.x.size(); ++i)
        if (scene.y[i] > scene.y_surface_m - scene.dx_m) top_row_.push_back(i);
  }
  bool on() const { return on_; }

  double sample(double t, const cc::sph::Particles& p) const {
    if (!on_) return nan();
    double tx, ty;
    scene_.tip(t, tx, ty);
    const double a = tx + 1.5 * scene_.feed_m, bnd = tx + 2.5 * scene_.feed_m;
    double sum = 0;
    long n = 0;
    for (std::size_t i : top_row_) {
      if (scene_.x[i] < a || scene_.x[i] > bnd) continue;
      if (p.body[i] != static_cast<std::uint8_t>(cc::sph::Body::Workpiece)) return nan();  // the band reaches a clamp
      sum += p.y[i] - scene_.y[i];
      ++n;
    }
    // the band must lie wholly on the workpiece: its far end within the last column
    if (n == 0 || bnd > scene_.x[top_row_.back()]) return nan();
    return sum / static_cast<double>(n);
  }

  // Mean of the finite samples in the steady window [m] (NaN if none); n = how many.
  double window_mean(const ForceSeries& f, long& n) const {
    double sum = 0;
    n = 0;
    for (std::size_t k = 0; k < f.t_s.size() && k < f.depth_of_cut_m.size(); ++k)
      if (f.t_s[k] >= scene_.t_window0_s && f.t_s[k] <= scene_.t_window1_s && std::isfinite(f.depth_of_cut_m[k]))
        sum += f.depth_of_cut_m[k], ++n;
    return n > 0 ? sum / static_cast<double>(n) : nan();
  }

 private:
  static double nan() { return std::numeric_limits<double>::quiet_NaN(); }
  const SceneSetup& scene_;
  bool on_;
  std::vector<std::size_t> top_row_;
};

// The workpiece material: the EPP yield stress [MPa], or the Johnson-Cook constants of the run.
void write_heat_attributes(RunWriter& out, const cc::sph::Solver& solver) {
  const cc::sph::SolverConfig& c = solver.config();
  out.set_attribute("thermal", cc::sph::to_string(c.thermal));
  if (c.thermal == cc::sph::ThermalMode::Off) return;
  set_attributes(out, {{"c_p_J_per_kg_K", c.heat.c_wp}, {"taylor_quinney", c.heat.chi}, {"T0_K", c.heat.T0}});
  if (c.thermal != cc::sph::ThermalMode::Conduction) return;
  set_attributes(out, {{"conductivity_W_mK", c.heat.k_wp}, {"tool_conductivity_W_mK", c.heat.k_tool},
                       {"tool_c_p_J_per_kg_K", c.heat.c_tool}, {"tool_density_kg_m3", c.heat.rho_tool},
                       {"conduction_eta_over_h", c.heat.eta}});
}

void write_material_attributes(RunWriter& out, const Options& opt, const cc::sph::Solver& solver) {
  write_heat_attributes(out, solver);
  out.set_attribute("material", to_string(opt.material));
  out.set_attribute("damage", to_string(opt.damage));
  if (opt.material == cc::sph::MaterialModel::ElasticPerfectlyPlastic) out.set_attribute("yield_stress_MPa", solver.material().sigma_y * 1e-6);
  if (opt.material != cc::sph::MaterialModel::JohnsonCook) return;
  const auto& jc = solver.config().jc;
  set_attributes(out, {{"jc_A_Pa", jc.A}, {"jc_B_Pa", jc.B}, {"jc_n", jc.n}, {"jc_C", jc.C}, {"jc_m", jc.m},
                       {"jc_epsdot0_per_s", jc.epsdot0}, {"jc_T_melt_K", jc.T_melt}, {"jc_T_room_K", jc.T_room},
                       {"c_p_J_per_kg_K", jc.c_p}, {"taylor_quinney", jc.chi}});
}

// What the run is: scene, tool model, resolution, solver settings, provenance (before the first step).
void write_setup_attributes(RunWriter& out, const Options& opt, const PlannedRun& plan, const SceneSetup& scene,
                            const cc::sph::Solver& solver, const ToolBuild& tb) {
  const ToolModel& model = *plan.model;
  const auto& p = solver.particles();
  out.set_attribute("scene", scene.name);
  out.set_attribute("tool", model.name);
  if (model.uses_cf) out.set_attribute("cf", plan.cf);
  out.set_attribute("resolution", static_cast<long>(opt.resolution));
  out.set_attribute("dimension", static_cast<long>(scene.dimension));
  if (scene.dimension == 3) {
    out.set_attribute("sides", to_string(opt.sides));
    out.set_attribute("n_z_layers", static_cast<long>(scene.nz));
    out.set_attribute("tool_half_width_m", scene.tool_half_width_m);
  }
  set_attributes(out, {{"dx_m", scene.dx_m}, {"h_m", scene.h_m}, {"dt_s", solver.dt()}});
  out.set_attribute("n_particles", static_cast<long>(p.size()));
  out.set_attribute(model.element_count_attribute, static_cast<long>(tb.n_tool_elements));
  out.set_attribute("n_workpiece_particles", static_cast<long>(p.count(cc::sph::Body::Workpiece)));
  out.set_attribute("n_fixed_particles", static_cast<long>(p.count(cc::sph::Body::Fixed)));
  out.set_attribute("command_line", opt.command_line);
  set_attributes(out, {{"force_sample_interval_s", opt.sample_us * 1e-6},
                       {"steady_window_start_s", scene.t_window0_s}, {"steady_window_end_s", scene.t_window1_s},
                       {"cfl", opt.cfl}, {"h_over_dx", opt.h_over_dx}});
  out.set_attribute("kernel", cc::sph::to_string(opt.kernel));
  set_attributes(out, {{"xsph", opt.xsph}, {"av_alpha", opt.av_alpha}, {"av_beta", opt.av_beta},
                       {"art_stress", opt.art_stress}});
  write_material_attributes(out, opt, solver);
  if (model.write_attributes) model.write_attributes(out, opt);
  out.set_attribute("config_toml", options_to_toml(opt));
  for (const auto& [k, v] : scene.parameters) out.set_attribute(k, v);
  for (const auto& [k, v] : scene.text_parameters) out.set_attribute(k, v);
}

// Where the step's wall time went (this process only; a restarted run counts from the restart) and
// the density-ratio extremes the health checks saw (every --health-every steps).
void write_solver_statistics(RunWriter& out, const cc::sph::Solver& solver) {
  const cc::sph::PhaseTimes& ph = solver.phase_times();
  set_attributes(out, {{"time_pair_loop_s", ph.pair_loop}, {"time_neighbours_s", ph.neighbours},
                       {"time_tool_s", ph.tools}, {"time_predictor_s", ph.predictor},
                       {"time_prepare_s", ph.prepare}, {"time_corrector_s", ph.corrector},
                       {"time_budgets_health_s", ph.budgets_health}, {"time_step_total_s", ph.total()}});
  out.set_attribute("neighbour_list_builds", solver.neighbour_builds());
  const cc::sph::DensityExtremes& de = solver.density_extremes();
  set_if_finite(out, "rho_ratio_min_seen", de.min_ratio);
  set_if_finite(out, "rho_ratio_min_seen_t_s", de.t_min_s);
  set_if_finite(out, "rho_ratio_max_seen", de.max_ratio);
}

// Stationarity of the steady window (docs/numerics.md §5.5): the slopes of Fc and Ff with their 95 %
// intervals [N/ms] and the verdict, into the row and the file's root attributes.
void write_window_trend(RunWriter& out, ComparisonRow& row, const ForceSeries& f, double t0, double t1) {
  const TrendInterval tc = linear_trend_interval(f.t_s, f.Fc_N, t0, t1);
  const TrendInterval tf = linear_trend_interval(f.t_s, f.Ff_N, t0, t1);
  constexpr double per_ms = 1e-3;  // N/s -> N/ms
  row.Fc_slope_N_per_ms = tc.slope * per_ms;
  row.Fc_slope_ci95_N_per_ms = tc.half_width * per_ms;
  row.Ff_slope_N_per_ms = tf.slope * per_ms;
  row.Ff_slope_ci95_N_per_ms = tf.half_width * per_ms;
  row.steady = window_steadiness(tc, tf);
  set_if_finite(out, "Fc_slope_N_per_ms", row.Fc_slope_N_per_ms);
  set_if_finite(out, "Fc_slope_ci95_N_per_ms", row.Fc_slope_ci95_N_per_ms);
  set_if_finite(out, "Ff_slope_N_per_ms", row.Ff_slope_N_per_ms);
  set_if_finite(out, "Ff_slope_ci95_N_per_ms", row.Ff_slope_ci95_N_per_ms);
  if (row.steady_samples > 0) out.set_attribute("steady", std::string(steadiness_text(row.steady)));
}

// The steady-window statistics of the force series into the row and the file: means, standard
// deviations and 95 % confidence intervals by block averaging (drivers/block_stats.hpp).
void write_window_statistics(RunWriter& out, ComparisonRow& row, const ForceSeries& f, const SceneSetup& scene) {
  const double t0 = scene.t_window0_s, t1 = scene.t_window1_s;
  const SeriesStats sc = steady_stats(f.t_s, f.Fc_N, t0, t1);
  const SeriesStats sf = steady_stats(f.t_s, f.Ff_N, t0, t1);
  row.Fc_mean_N = sc.mean;
  row.Fc_std_N = sc.stddev;
  row.Ff_mean_N = sf.mean;
  row.Ff_std_N = sf.stddev;
  row.steady_samples = sc.n;
  const MeanInterval ic = block_mean_interval(f.t_s, f.Fc_N, t0, t1);
  const MeanInterval jf = block_mean_interval(f.t_s, f.Ff_N, t0, t1);
  row.Fc_ci95_N = ic.half_width;
  row.Ff_ci95_N = jf.half_width;
  row.Fc_block_samples = static_cast<long>(ic.block_length);
  row.Ff_block_samples = static_cast<long>(jf.block_length);
  set_if_finite(out, "Fc_ci95_N", ic.half_width);
  set_if_finite(out, "Ff_ci95_N", jf.half_width);
  if (ic.block_length > 0) out.set_attribute("Fc_ci95_block_samples", static_cast<long>(ic.block_length));
  if (jf.block_length > 0) out.set_attribute("Ff_ci95_block_samples", static_cast<long>(jf.block_length));
  write_window_trend(out, row, f, t0, t1);
}

// 3D: the chip metrics of the particles whose |z| lies in [z_lo, z_hi], each measured as in 2D on their (x, y).
ChipMetrics slice_chip_metrics(const cc::sph::Particles& p, const ChipFrame& frame, const ChipMetricOptions& cmo,
                               double z_lo, double z_hi) {
  std::vector<double> x, y;
  std::vector<std::uint8_t> b;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (const double az = std::abs(p.z[i]); az >= z_lo && az <= z_hi) {
      x.push_back(p.x[i]);
      y.push_back(p.y[i]);
      b.push_back(p.body[i]);
    }
  return compute_chip_metrics(x, y, b, frame, cmo);
}

// The middle slice: |z| <= dx/2 (one layer for an odd number of layers, the two middle ones for an even number).
ChipMetrics middle_slice_chip_metrics(const cc::sph::Particles& p, const ChipFrame& frame, const ChipMetricOptions& cmo,
                                      const SceneSetup& scene) {
  return slice_chip_metrics(p, frame, cmo, 0.0, 0.5 * scene.dx_m * (1.0 + 1e-9));
}

// The edge slices: |z| >= b/2 - dx, the outer layer on each side (it starts at |z| = b/2 - dx/2) with what has
// flowed out beyond it; both edges together (the scene is symmetric in z).
ChipMetrics edge_slice_chip_metrics(const cc::sph::Particles& p, const ChipFrame& frame, const ChipMetricOptions& cmo,
                                    const SceneSetup& scene) {
  return slice_chip_metrics(p, frame, cmo, 0.5 * scene.width_m - scene.dx_m * (1.0 + 1e-9),
                            std::numeric_limits<double>::infinity());
}

// 3D with free sides: how far the workpiece has flowed out beyond its faces z = +-b/2 [m] (side flow, burr):
// max |z| - b/2 over the workpiece particles (the outer layer starts dx/2 inside, so 0 flow gives -dx/2).
double side_flow_m(const cc::sph::Particles& p, const SceneSetup& scene) {
  double zmax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == static_cast<std::uint8_t>(cc::sph::Body::Workpiece)) zmax = std::max(zmax, std::abs(p.z[i]));
  return zmax - 0.5 * scene.width_m;
}

// Chip thickness, chip length, contact length and rake stand-off of the final state (3D: of the middle slice,
// and of the edge slices as *_edge_m).
void write_chip_metrics(RunWriter& out, ComparisonRow& row, const SceneSetup& scene, const cc::sph::Solver& solver) {
  double tx, ty;
  scene.tip(solver.time(), tx, ty);
  const ChipFrame frame =
      orthogonal_chip_frame(tx, ty, scene.rake_deg * std::numbers::pi / 180.0, scene.y_surface_m, scene.dx_m);
  ChipMetricOptions cmo;
  cmo.rake_length_m = scene.rake_length_m;
  const ChipMetrics cm = scene.dimension == 3 ? middle_slice_chip_metrics(solver.particles(), frame, cmo, scene)
                                              : compute_chip_metrics(solver.particles(), frame, cmo);
  row.chip_thickness_mm = cm.thickness_m * 1e3;
  row.chip_length_mm = cm.length_m * 1e3;
  row.contact_length_mm = cm.contact_length_m * 1e3;
  // A metric that is not defined for this state (e.g. no chip yet: fewer than three thickness
  // bins) is left out rather than written as NaN.
  set_if_finite(out, "chip_thickness_m", cm.thickness_m);
  set_if_finite(out, "chip_length_m", cm.length_m);
  set_if_finite(out, "contact_length_m", cm.contact_length_m);
  set_if_finite(out, "rake_standoff_m", cm.rake_standoff_m);
  row.rake_standoff_dx = cm.rake_standoff_m / scene.dx_m;
  if (scene.dimension == 3) {
    const ChipMetrics ce = edge_slice_chip_metrics(solver.particles(), frame, cmo, scene);
    set_if_finite(out, "chip_thickness_edge_m", ce.thickness_m);
    set_if_finite(out, "chip_length_edge_m", ce.length_m);
    set_if_finite(out, "contact_length_edge_m", ce.contact_length_m);
    set_if_finite(out, "rake_standoff_edge_m", ce.rake_standoff_m);
  }
}

// One planned run from set-up to the closed output file.
class Simulation {
 public:
  Simulation(const Options& opt, const PlannedRun& plan);
  RunResult run();

 private:
  void open_output();
  void schedule();
  void loop();
  void after_step();
  void record_sample(double t);
  void write_frame();
  void save_checkpoint();
  bool thermal() const { return opt_.thermal != cc::sph::ThermalMode::Off; }
  double wall_s() const {
    return state_.wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  }
  RunResult finish();
  void write_thread_statistics(RunWriter& out) const;
  void write_heat_results(RunWriter& out, ComparisonRow& row) const;

  const Options& opt_;
  const PlannedRun& plan_;
  const std::string fingerprint_;
  const bool restarted_;
  RunCheckpoint ck_;  // the checkpoint restarted from
  SceneSetup scene_;
  const double sample_s_, ckpt_s_;
  cc::sph::ElasticPlastic mat_;  // A2024-T351, paper Table 2
  std::unique_ptr<cc::sph::Solver> solver_;
  ToolBuild tb_;
  std::unique_ptr<RunWriter> out_;
  std::unique_ptr<DepthOfCutProbe> doc_;
  std::unique_ptr<Progress> progress_;
  // Frames: the start state at t = 0, then --frames N evenly spread up to t_end (N = 0: none at all).
  std::vector<double> frame_times_;
  std::size_t next_frame_ = 0;
  LoopState state_;  // every force sample written, the schedule; wall_s: of the runs this one continues
  double t_eps_ = 0.0;
  std::string status_ = "completed";
  int code_ = kExitCompleted;
  std::chrono::steady_clock::time_point wall0_, last_flush_;
  // the thread count of each step: --threads, or fewer while that is faster (--thread-policy adaptive;
  // its maximum is 1, nothing to decide, with --thread-policy fixed or --threads 1)
  ThreadGovernor governor_;
  bool adapts() const { return governor_.max_threads() > 1; }
  IdleCores idle_cores_;
};

namespace {
ThreadGovernor::Settings governor_settings() {
  ThreadGovernor::Settings s;
  s.need_idle_cores = waits_spin();  // a user-set passive policy: sleeping threads may gain beyond the idle cores
  return s;
}
}  // namespace

// Restart: a checkpoint of another version or run is refused before anything is built, and
// restored (read and checked) before any output file is touched.
Simulation::Simulation(const Options& opt, const PlannedRun& plan)
    : opt_(opt), plan_(plan), fingerprint_(run_fingerprint(opt, plan)), restarted_(!opt.restart_path.empty()),
      sample_s_(opt.sample_us * 1e-6), ckpt_s_(opt.checkpoint_every_ms * 1e-3),
      governor_(opt.thread_policy == ThreadPolicy::Adaptive ? opt.threads : 1, governor_settings()) {
  if (restarted_) {
    ck_ = read_checkpoint(opt.restart_path);
    check_compatible(ck_, opt.restart_path, fingerprint_);
  }
  scene_ = build_scene(opt);
  RunWriter::check_writable(plan.out_path, opt.overwrite);
  const bool three_d = scene_.dimension == 3;
  solver_ = three_d ? std::make_unique<cc::sph::Solver>(solver_config(opt, scene_), mat_, scene_.dx_m, scene_.xmin_m,
                                                        scene_.xmax_m, scene_.ymin_m, scene_.ymax_m, scene_.zmin_m,
                                                        scene_.zmax_m)
                    : std::make_unique<cc::sph::Solver>(solver_config(opt, scene_), mat_, scene_.dx_m, scene_.xmin_m,
                                                        scene_.xmax_m, scene_.ymin_m, scene_.ymax_m);
  auto& p = solver_->particles();
  const double dx = scene_.dx_m, m = three_d ? mat_.rho0 * dx * dx * dx : mat_.rho0 * dx * dx;  // [kg] / [kg/m]
  for (std::size_t i = 0; i < scene_.x.size(); ++i) {
    if (three_d) p.add(scene_.x[i], scene_.y[i], scene_.z[i], m, mat_.rho0, scene_.body[i]);
    else p.add(scene_.x[i], scene_.y[i], m, mat_.rho0, scene_.body[i]);
  }
  tb_ = make_tool(opt, plan, scene_, mat_, p);
  solver_->add_tool(tb_.tool.get());
  solver_->initialize();
  if (restarted_) restore_state(ck_, opt.restart_path, *solver_, *tb_.tool);
}

void Simulation::open_output() {
  out_ = std::make_unique<RunWriter>(plan_.out_path, opt_.overwrite, scene_.model->force_xy_torque, thermal(),
                                     scene_.dimension == 3);
  write_setup_attributes(*out_, opt_, plan_, scene_, *solver_, tb_);
  if (restarted_) {
    out_->set_attribute("restarted_from", opt_.restart_path);
    out_->set_attribute("restart_step", ck_.solver.step);
    out_->set_attribute("restart_t_s", ck_.solver.t);
    const ForceSeries& f = ck_.loop.series;
    for (std::size_t k = 0; k < f.t_s.size(); ++k)
      out_->append_force(f.t_s[k], f.Fc_N[k], f.Ff_N[k], f.Fx_N[k], f.Fy_N[k], f.torque_Nm[k],
                         thermal() ? RunWriter::ThermalSample{f.q_tool_W[k], f.T_interface_K[k], f.T_tool_K[k]}
                                   : RunWriter::ThermalSample{},
                         k < f.Fz_N.size() ? f.Fz_N[k] : 0.0);
  }
  out_->flush();
}

// The next sample, frame and checkpoint times; a restarted run continues the schedule of the
// checkpoint (the frames a run at this time has written already: all those due up to its time).
void Simulation::schedule() {
  for (int k = 1; k <= opt_.frames; ++k) frame_times_.push_back(scene_.t_end_s * k / opt_.frames);
  state_.next_sample_s = sample_s_;
  const double t0 = solver_->time();
  t_eps_ = 1e-3 * solver_->dt();
  if (restarted_) {
    state_ = ck_.loop;
    while (next_frame_ < frame_times_.size() && frame_times_[next_frame_] <= t0 + t_eps_) ++next_frame_;
  }
  // the next multiple of --checkpoint-every-ms after the start
  state_.next_checkpoint_s = ckpt_s_ <= 0   ? std::numeric_limits<double>::infinity()
                             : restarted_ ? ckpt_s_ * (std::floor(t0 / ckpt_s_) + 1.0)
                                          : ckpt_s_;
}

void Simulation::write_frame() {
  // the tool particles' state as the next pair loop sees it: with --sph-tool-state extrapolated the
  // continuity update of the step leaves a density there that no step uses
  solver_->apply_tool_particle_state();
  const auto& p = solver_->particles();
  // incl. T_K, damage where the model has them; 3D: the tool as the outline extruded over its half width
  out_->write_frame(solver_->time(), p, tb_.tool->outline_m(), scene_.dimension == 3 ? scene_.tool_half_width_m : 0.0);
}

// Restart file <stem>.restart of the state after the last step (see checkpoint.hpp).
void Simulation::save_checkpoint() {
  out_->flush();
  RunCheckpoint c;
  capture_state(c, *solver_, *tb_.tool);
  c.fingerprint = fingerprint_;
  c.loop = state_;
  c.loop.wall_s = wall_s();
  write_checkpoint(checkpoint_path(plan_.out_path), c);
}

void Simulation::record_sample(double t) {
  ForceAccumulator& acc = state_.acc;
  ForceSeries& f = state_.series;
  const double n = static_cast<double>(acc.n);
  // heat (thermal runs): the values of the sample's step (not interval means), q_tool for the full width b
  const cc::sph::Tool& tool = *tb_.tool;
  // (2D: the tool's heat flow is per unit width, times b; 3D: the total already)
  const double b = scene_.dimension == 3 ? 1.0 : scene_.width_m;
  const RunWriter::ThermalSample heat{tool.heat_into_tool() * b, tool.interface_temperature(),
                                      tool.tool_temperature()};
  out_->append_force(t, acc.fc / n, acc.ff / n, acc.fx / n, acc.fy / n, acc.mz / n, heat, acc.fz / n);
  if (scene_.dimension == 3) f.Fz_N.push_back(acc.fz / n);
  if (thermal()) {
    f.q_tool_W.push_back(heat.q_tool_W);
    f.T_interface_K.push_back(heat.T_interface_K);
    f.T_tool_K.push_back(heat.T_tool_K);
  }
  f.t_s.push_back(t);
  f.Fc_N.push_back(acc.fc / n);
  f.Ff_N.push_back(acc.ff / n);
  f.Fx_N.push_back(acc.fx / n);
  f.Fy_N.push_back(acc.fy / n);
  f.torque_Nm.push_back(acc.mz / n);
  f.depth_of_cut_m.push_back(doc_->sample(t, solver_->particles()));
  acc = ForceAccumulator{};
  state_.next_sample_s += sample_s_;
}

// Forces of the step (Fc, Ff along the scene's directions, for the full width b), then whatever
// sample, frame, checkpoint or flush is due.
void Simulation::after_step() {
  // 2D: the tool's forces are per unit width, times b; 3D: they are the slab's totals already
  const double t = solver_->time(), b = scene_.dimension == 3 ? 1.0 : scene_.width_m;
  double ecx, ecy, efx, efy;
  scene_.directions(t, ecx, ecy, efx, efy);
  const double Fx = tb_.tool->force_x(), Fy = tb_.tool->force_y();
  state_.acc.add(-(Fx * ecx + Fy * ecy) * b, (Fx * efx + Fy * efy) * b, Fx * b, Fy * b, tb_.tool->torque() * b);
  state_.acc.fz += tb_.tool->force_z();  // 3D: the out-of-plane total [N] (0 in 2D)
  state_.max_penetration_m = std::max(state_.max_penetration_m, tb_.tool->diagnostics().max_penetration_m);
  const bool last = t >= scene_.t_end_s - t_eps_;
  if (t >= state_.next_sample_s - t_eps_ || last) record_sample(t);
  if (next_frame_ < frame_times_.size() && (t >= frame_times_[next_frame_] - t_eps_ || last)) {
    solver_->check_health();  // never write a snapshot that a health check would reject
    write_frame();
    while (next_frame_ < frame_times_.size() && frame_times_[next_frame_] <= t + t_eps_) ++next_frame_;
  }
  if (t >= state_.next_checkpoint_s - t_eps_ && !last) {
    save_checkpoint();
    while (state_.next_checkpoint_s <= t + t_eps_) state_.next_checkpoint_s += ckpt_s_;
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - last_flush_ > std::chrono::seconds(2)) {
    out_->flush();
    last_flush_ = now;
  }
  progress_->update(t, solver_->step_count());
}

void Simulation::loop() {
  wall0_ = std::chrono::steady_clock::now();
  last_flush_ = wall0_;
  // the idle cores while the run was set up (at least 20 ms of /proc/stat's 10 ms ticks, else unknown)
  if (adapts()) governor_.start(idle_cores_.sample(0.02));
  try {
    while (solver_->time() < scene_.t_end_s - t_eps_) {
      if (const int sig = interrupt_signal().load()) {
        status_ = "interrupted";
        code_ = 128 + sig;
        save_checkpoint();  // every interrupted run can be resumed with --restart
        break;
      }
      // results do not depend on the thread count, so the adaptive policy may change it at any step
      const bool adapt = adapts();
      if (adapt && governor_.threads() != omp_get_max_threads()) omp_set_num_threads(governor_.threads());
      const auto s0 = std::chrono::steady_clock::now();
      solver_->step();
      const double step_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
      state_.loop_s += step_s;
      if (adapt) {
        governor_.record(step_s);
        if (const double idle = idle_cores_.sample(); idle >= 0.0) governor_.set_idle_cores(idle);
      }
      after_step();
    }
  } catch (const cc::sph::UnstableError& e) {
    status_ = std::string("unstable: ") + e.what();
    code_ = kExitUnstable;
  }
  omp_set_num_threads(opt_.threads);  // the next run (--tool all) starts from --threads again
  progress_->done();
}

RunResult Simulation::run() {
  open_output();
  progress_ = std::make_unique<Progress>(!opt_.quiet, scene_.name + " " + plan_.model->progress_label(plan_.cf),
                                         scene_.t_end_s);
  doc_ = std::make_unique<DepthOfCutProbe>(scene_);
  schedule();
  // the t = 0 frame: a fresh run (or one restarted before its first step); output only, no state changes
  if (opt_.frames > 0 && solver_->step_count() == 0) write_frame();
  loop();
  return finish();
}

// The outcome attributes and the comparison row, then the file is closed.
// Heat results (thermal runs): peaks of the interface and tool temperatures, the steady-window mean heat
// flow into the tool, and the heat budget (for the full width b) with its closure.
void Simulation::write_heat_results(RunWriter& out, ComparisonRow& row) const {
  const ForceSeries& f = state_.series;
  const auto peak = [](const std::vector<double>& v) {
    double m = std::numeric_limits<double>::quiet_NaN();
    for (double x : v)
      if (std::isfinite(x)) m = std::isnan(m) ? x : std::max(m, x);
    return m;
  };
  row.T_interface_max_K = peak(f.T_interface_K);
  set_if_finite(out, "T_interface_max_K", row.T_interface_max_K);
  set_if_finite(out, "T_tool_max_K", peak(f.T_tool_K));
  const SeriesStats q = steady_stats(f.t_s, f.q_tool_W, scene_.t_window0_s, scene_.t_window1_s);
  set_if_finite(out, "q_tool_mean_W", q.mean);
  const auto& p = solver_->particles();
  double tw = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == static_cast<std::uint8_t>(cc::sph::Body::Workpiece)) tw = std::isnan(tw) ? p.T[i] : std::max(tw, p.T[i]);
  set_if_finite(out, "T_workpiece_max_K", tw);
  const cc::sph::Budgets& b = solver_->budgets();
  const double w = scene_.dimension == 3 ? 1.0 : scene_.width_m;  // 2D: per unit width, times b; 3D: totals
  set_attributes(out, {{"heat_plastic_J", b.heat_plastic * w}, {"heat_friction_J", b.heat_friction * w},
                       {"heat_into_tool_J", b.heat_into_tools * w},
                       {"heat_content_change_J", (b.heat_content - b.heat_content0) * w},
                       {"heat_budget_error", b.heat_error()}});
}

// The thread counts the steps ran with (this process only; a restarted run counts from the restart).
void Simulation::write_thread_statistics(RunWriter& out) const {
  const bool adaptive = opt_.thread_policy == ThreadPolicy::Adaptive;
  out.set_attribute("thread_policy", std::string(adaptive ? "adaptive" : "fixed"));
  out.set_attribute("wait_policy", std::string(opt_.threads == 1 ? "none" : waits_spin() ? "spin" : "passive"));
  out.set_attribute("threads_max", static_cast<long>(opt_.threads));
  out.set_attribute("threads_mean", adapts() ? governor_.mean_threads() : static_cast<double>(opt_.threads));
  out.set_attribute("thread_switches", governor_.switches());
  out.set_attribute("thread_trials", governor_.trials());
}

RunResult Simulation::finish() {
  RunWriter& out = *out_;
  const auto& p = solver_->particles();
  const double wall = wall_s();
  const double loop_s = state_.loop_s;
  const double psps = loop_s > 0 ? static_cast<double>(p.size()) * solver_->step_count() / loop_s : 0.0;
  RunResult r;
  r.n_steps = solver_->step_count();
  r.dt_s = solver_->dt();
  r.particle_steps_per_s = psps;
  out.set_attribute("n_steps", r.n_steps);
  set_attributes(out, {{"wall_s", wall}, {"particle_steps_per_s", psps}, {"max_penetration_m", state_.max_penetration_m},
                       {"energy_error", solver_->budgets().energy_error()},
                       {"momentum_residual", solver_->budgets().momentum_residual()}});
  out.set_attribute("fcl_fallbacks", tb_.tool->diagnostics().fallbacks);
  write_thread_statistics(out);
  write_solver_statistics(out, *solver_);

  ComparisonRow& row = r.row;
  row.model = plan_.model->run_label(plan_.cf);
  row.cf = plan_.model->uses_cf ? plan_.cf : ComparisonRow::nan;
  write_window_statistics(out, row, state_.series, scene_);
  if (doc_->on()) {
    long n = 0;
    const double doc = doc_->window_mean(state_.series, n);
    row.depth_of_cut_error_um = doc * 1e6;
    set_if_finite(out, "depth_of_cut_error_m", doc);
    out.set_attribute("depth_of_cut_samples", n);
  }
  row.max_penetration_um = state_.max_penetration_m * 1e6;
  row.n_particles = static_cast<long>(p.size());
  row.wall_s = wall;
  if (scene_.model->chip_metrics && code_ == kExitCompleted) write_chip_metrics(out, row, scene_, *solver_);
  // Absent when the steady window holds no sample (a run shorter than the window's start).
  set_if_finite(out, "Fc_mean_N", row.Fc_mean_N);
  set_if_finite(out, "Ff_mean_N", row.Ff_mean_N);
  // per unit width [N/mm], so that 2D (the plane-strain force per unit width) and 3D (the slab's total / b) compare
  const double b_mm = scene_.width_m * 1e3;
  set_if_finite(out, "Fc_mean_N_per_mm", row.Fc_mean_N / b_mm);
  set_if_finite(out, "Ff_mean_N_per_mm", row.Ff_mean_N / b_mm);
  set_if_finite(out, "Fc_ci95_N_per_mm", row.Fc_ci95_N / b_mm);
  set_if_finite(out, "Ff_ci95_N_per_mm", row.Ff_ci95_N / b_mm);
  if (scene_.dimension == 3) {
    const SeriesStats sz = steady_stats(state_.series.t_s, state_.series.Fz_N, scene_.t_window0_s, scene_.t_window1_s);
    set_if_finite(out, "Fz_mean_N", sz.mean);
  }
  if (scene_.dimension == 3 && !scene_.periodic_z && code_ == kExitCompleted)
    set_if_finite(out, "side_flow_m", side_flow_m(p, scene_));
  if (thermal()) write_heat_results(out, row);
  r.status = out.close(status_);
  if (r.status != "completed" && code_ == kExitCompleted) code_ = kExitUnstable;
  r.exit_code = code_;
  r.h5_path = out.final_h5_path();
  return r;
}

}  // namespace

RunResult run_simulation(const Options& opt, const PlannedRun& plan) { return Simulation(opt, plan).run(); }

}  // namespace cc::drivers
