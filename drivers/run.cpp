#include "drivers/run.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "contact/tool_profile.hpp"
#include "cutcompare_version.hpp"
#include "drivers/block_stats.hpp"
#include "drivers/checkpoint.hpp"
#include "drivers/chip_metrics.hpp"
#include "drivers/output_h5.hpp"
#include "drivers/scene.hpp"
#include "drivers/tool_factory.hpp"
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
  c.continuity = o.continuity == Continuity::Mass ? cc::sph::ContinuityForm::Mass
                                                   : cc::sph::ContinuityForm::Volume;
  c.artificial_viscosity = o.av_alpha > 0 || o.av_beta > 0;
  c.av_alpha = o.av_alpha;
  c.av_beta = o.av_beta;
  c.artificial_stress = o.art_stress > 0;
  c.as_eps = o.art_stress;
  c.xsph_eps = o.xsph;
  c.gradient_correction = o.gradient_correction;
  c.health_every = o.health_every;
  c.rho_ratio_min = o.rho_ratio_min;
  c.rho_ratio_max = o.rho_ratio_max;
  c.v_ref = s.v_ref_m_s;
  c.tool_viscosity = o.sph_tool_viscosity;
  // Workpiece material (sph/material_jc.hpp); constants in SI / kelvin.
  if (o.material == MaterialChoice::Jc) {
    c.material = cc::sph::MaterialModel::JohnsonCook;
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
  if (o.damage == DamageChoice::Jc) {
    c.damage = cc::sph::DamageModel::JohnsonCook;
    c.jc_damage = {o.jc_d1, o.jc_d2, o.jc_d3, o.jc_d4, o.jc_d5};
  }
  return c;
}

// Mean of per-step values over one sample interval.
struct SampleAccumulator {
  double fc = 0, ff = 0, fx = 0, fy = 0, mz = 0;
  long n = 0;
  void add(double c, double f, double x, double y, double z) {
    fc += c; ff += f; fx += x; fy += y; mz += z; ++n;
  }
};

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

}  // namespace

RunResult run_simulation(const Options& opt, const PlannedRun& plan) {
  // Restart: a checkpoint of another version or run is refused before anything is built.
  const std::string fingerprint = run_fingerprint(opt, plan);
  const bool restarted = !opt.restart_path.empty();
  RunCheckpoint ck;
  if (restarted) {
    ck = read_checkpoint(opt.restart_path);
    check_compatible(ck, opt.restart_path, fingerprint);
  }
  const SceneSetup scene = build_scene(opt);
  const bool fem = plan.tool == ToolChoice::Fem;
  const double sample_s = opt.sample_us * 1e-6;
  RunWriter::check_writable(plan.out_path, opt.overwrite);

  cc::sph::ElasticPlastic mat;  // A2024-T351, paper Table 2
  cc::sph::Solver solver(solver_config(opt, scene), mat, scene.dx_m, scene.xmin_m, scene.xmax_m,
                         scene.ymin_m, scene.ymax_m);
  auto& p = solver.particles();
  const double m = mat.rho0 * scene.dx_m * scene.dx_m;
  for (std::size_t i = 0; i < scene.x.size(); ++i) p.add(scene.x[i], scene.y[i], m, mat.rho0, scene.body[i]);
  const std::size_t n_workpiece = p.size();

  ToolBuild tb = make_tool(opt, plan, scene, mat, p);
  solver.add_tool(tb.tool.get());
  solver.initialize();

  // Restart: restore the checkpoint (read and checked above) before any output file is touched.
  if (restarted) restore_state(ck, opt.restart_path, solver, *tb.tool);

  const bool rot = scene.rotational();
  RunWriter out(plan.out_path, opt.overwrite, rot);
  out.set_attribute("scene", scene.name);
  out.set_attribute("tool", fem ? "fem" : "sph");
  if (fem) out.set_attribute("cf", plan.cf);
  out.set_attribute("resolution", static_cast<long>(opt.resolution));
  out.set_attribute("dx_m", scene.dx_m);
  out.set_attribute("h_m", scene.h_m);
  out.set_attribute("dt_s", solver.dt());
  out.set_attribute("n_particles", static_cast<long>(p.size()));
  if (fem)
    out.set_attribute("n_tool_segments", static_cast<long>(tb.n_tool_elements));
  else
    out.set_attribute("n_tool_particles", static_cast<long>(tb.n_tool_elements));
  out.set_attribute("n_workpiece_particles", static_cast<long>(p.count(cc::sph::Body::Workpiece)));
  out.set_attribute("n_fixed_particles", static_cast<long>(p.count(cc::sph::Body::Fixed)));
  out.set_attribute("command_line", opt.command_line);
  out.set_attribute("force_sample_interval_s", sample_s);
  out.set_attribute("steady_window_start_s", scene.t_window0_s);
  out.set_attribute("steady_window_end_s", scene.t_window1_s);
  out.set_attribute("cfl", opt.cfl);
  out.set_attribute("h_over_dx", opt.h_over_dx);
  out.set_attribute("kernel", cc::sph::to_string(opt.kernel));
  out.set_attribute("xsph", opt.xsph);
  out.set_attribute("av_alpha", opt.av_alpha);
  out.set_attribute("av_beta", opt.av_beta);
  out.set_attribute("art_stress", opt.art_stress);
  out.set_attribute("material", to_string(opt.material));
  out.set_attribute("damage", to_string(opt.damage));
  // the EPP yield stress [MPa]; Johnson-Cook runs carry their flow-stress constants instead
  if (opt.material == MaterialChoice::Epp) out.set_attribute("yield_stress_MPa", solver.material().sigma_y * 1e-6);
  if (opt.material == MaterialChoice::Jc) {
    const auto& jc = solver.config().jc;
    out.set_attribute("jc_A_Pa", jc.A);
    out.set_attribute("jc_B_Pa", jc.B);
    out.set_attribute("jc_n", jc.n);
    out.set_attribute("jc_C", jc.C);
    out.set_attribute("jc_m", jc.m);
    out.set_attribute("jc_epsdot0_per_s", jc.epsdot0);
    out.set_attribute("jc_T_melt_K", jc.T_melt);
    out.set_attribute("jc_T_room_K", jc.T_room);
    out.set_attribute("c_p_J_per_kg_K", jc.c_p);
    out.set_attribute("taylor_quinney", jc.chi);
  }
  if (!fem) out.set_attribute("sph_tool_state", to_string(opt.sph_tool_state));
  if (!fem) out.set_attribute("sph_tool_viscosity", opt.sph_tool_viscosity ? "on" : "off");
  if (!rot) out.set_attribute("support", to_string(opt.support));
  if (fem) out.set_attribute("contact_query", opt.contact_fcl ? "fcl" : "exact");
  if (fem) out.set_attribute("penalty_alpha", opt.penalty_alpha);
  out.set_attribute("config_toml", options_to_toml(opt));
  for (const auto& [k, v] : scene.parameters) out.set_attribute(k, v);
  if (restarted) {
    out.set_attribute("restarted_from", opt.restart_path);
    out.set_attribute("restart_step", ck.solver.step);
    out.set_attribute("restart_t_s", ck.solver.t);
    for (std::size_t k = 0; k < ck.t_s.size(); ++k)
      out.append_force(ck.t_s[k], ck.Fc_N[k], ck.Ff_N[k], ck.Fx_N[k], ck.Fy_N[k], ck.torque_Nm[k]);
  }
  out.flush();

  const std::string label = scene.name + " " + (fem ? "fem cf=" + format_cf(plan.cf) : std::string("sph"));
  Progress progress(!opt.quiet, label, scene.t_end_s);
  // Frames: the start state at t = 0, then --frames N evenly spread up to t_end (N = 0: none at all).
  std::vector<double> frame_times;
  for (int k = 1; k <= opt.frames; ++k) frame_times.push_back(scene.t_end_s * k / opt.frames);
  std::size_t next_frame = 0;
  const auto write_frame = [&] {
    out.write_frame(solver.time(), p, tb.tool->outline_m());  // incl. T_K, damage where the model has them
  };

  std::vector<double> ts, fcs, ffs, fxs, fys, mzs;  // every force sample written (also for checkpoints)
  // Depth-of-cut error (orthogonal), one value per force sample: mean vertical displacement of the
  // top-row workpiece particles whose initial x lies 1.5 to 2.5 feeds ahead of the tool tip (ahead of
  // the primary shear zone, which meets the surface ~1.3 feeds ahead at a 38 deg shear angle); NaN
  // where that band is not wholly on free workpiece particles. Workpiece particles come first in p
  // in the scene's order, so scene.x/y are their initial positions.
  std::vector<double> docs;
  std::vector<std::size_t> top_row;
  if (!rot)
    for (std::size_t i = 0; i < scene.x.size(); ++i)
      if (scene.y[i] > scene.y_surface_m - scene.dx_m) top_row.push_back(i);
  const auto depth_of_cut_sample = [&](double t) {
    if (rot) return std::numeric_limits<double>::quiet_NaN();
    double tx, ty;
    scene.tip(t, tx, ty);
    const double a = tx + 1.5 * scene.feed_m, bnd = tx + 2.5 * scene.feed_m;
    double sum = 0;
    long n = 0;
    for (std::size_t i : top_row) {
      if (scene.x[i] < a || scene.x[i] > bnd) continue;
      if (p.body[i] != static_cast<std::uint8_t>(cc::sph::Body::Workpiece))
        return std::numeric_limits<double>::quiet_NaN();  // the band reaches a clamp
      sum += p.y[i] - scene.y[i];
      ++n;
    }
    // the band must lie wholly on the workpiece: its far end within the last column
    if (n == 0 || bnd > scene.x[top_row.back()]) return std::numeric_limits<double>::quiet_NaN();
    return sum / static_cast<double>(n);
  };
  double max_pen = 0.0;
  SampleAccumulator acc;
  double next_sample = sample_s;
  const double ckpt_s = opt.checkpoint_every_ms * 1e-3;
  double next_ckpt = ckpt_s > 0 ? ckpt_s : std::numeric_limits<double>::infinity();
  double wall_before = 0.0, loop_before = 0.0;  // of the runs this one continues
  if (restarted) {
    ts = ck.t_s, fcs = ck.Fc_N, ffs = ck.Ff_N, fxs = ck.Fx_N, fys = ck.Fy_N, mzs = ck.torque_Nm;
    docs = ck.depth_of_cut_m;
    acc = SampleAccumulator{ck.acc_fc, ck.acc_ff, ck.acc_fx, ck.acc_fy, ck.acc_mz, ck.acc_n};
    next_sample = ck.next_sample_s;
    max_pen = ck.max_penetration_m;
    wall_before = ck.wall_s;
    loop_before = ck.loop_s;
    const double t0 = solver.time(), te = 1e-3 * solver.dt();
    // the frames a run at this time has written already: all those due up to t0 (see the loop)
    while (next_frame < frame_times.size() && frame_times[next_frame] <= t0 + te) ++next_frame;
    if (ckpt_s > 0) next_ckpt = ckpt_s * (std::floor(t0 / ckpt_s) + 1.0);
  }
  // the t = 0 frame: a fresh run (or one restarted before its first step); output only, no state changes
  if (opt.frames > 0 && solver.step_count() == 0) write_frame();
  std::string status = "completed";
  int code = kExitCompleted;
  const double b = scene.width_m;
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_flush = wall0;
  double loop_s = loop_before;
  const double t_eps = 1e-3 * solver.dt();
  // Restart file <stem>.restart of the state after the last step (see checkpoint.hpp).
  const std::string ckpt_path = checkpoint_path(plan.out_path);
  auto save_checkpoint = [&] {
    out.flush();
    RunCheckpoint c;
    capture_state(c, solver, *tb.tool);
    c.fingerprint = fingerprint;
    c.acc_fc = acc.fc, c.acc_ff = acc.ff, c.acc_fx = acc.fx, c.acc_fy = acc.fy, c.acc_mz = acc.mz;
    c.acc_n = acc.n;
    c.next_sample_s = next_sample;
    c.next_checkpoint_s = next_ckpt;
    c.max_penetration_m = max_pen;
    c.wall_s = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    c.loop_s = loop_s;
    c.t_s = ts, c.Fc_N = fcs, c.Ff_N = ffs, c.Fx_N = fxs, c.Fy_N = fys, c.torque_Nm = mzs;
    c.depth_of_cut_m = docs;
    write_checkpoint(ckpt_path, c);
  };
  try {
    while (solver.time() < scene.t_end_s - t_eps) {
      if (const int sig = interrupt_signal().load()) {
        status = "interrupted";
        code = 128 + sig;
        save_checkpoint();  // every interrupted run can be resumed with --restart
        break;
      }
      const auto s0 = std::chrono::steady_clock::now();
      solver.step();
      loop_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
      const double t = solver.time();
      double ecx, ecy, efx, efy;
      scene.directions(t, ecx, ecy, efx, efy);
      const double Fx = tb.tool->force_x(), Fy = tb.tool->force_y();
      acc.add(-(Fx * ecx + Fy * ecy) * b, (Fx * efx + Fy * efy) * b, Fx * b, Fy * b,
              tb.tool->torque() * b);
      max_pen = std::max(max_pen, tb.tool->diagnostics().max_penetration_m);
      const bool last = t >= scene.t_end_s - t_eps;
      if (t >= next_sample - t_eps || last) {
        const double n = static_cast<double>(acc.n);
        out.append_force(t, acc.fc / n, acc.ff / n, acc.fx / n, acc.fy / n, acc.mz / n);
        ts.push_back(t);
        fcs.push_back(acc.fc / n);
        ffs.push_back(acc.ff / n);
        fxs.push_back(acc.fx / n);
        fys.push_back(acc.fy / n);
        mzs.push_back(acc.mz / n);
        docs.push_back(depth_of_cut_sample(t));
        acc = SampleAccumulator{};
        next_sample += sample_s;
      }
      if (next_frame < frame_times.size() && (t >= frame_times[next_frame] - t_eps || last)) {
        solver.check_health();  // never write a snapshot that a health check would reject
        write_frame();
        while (next_frame < frame_times.size() && frame_times[next_frame] <= t + t_eps) ++next_frame;
      }
      if (t >= next_ckpt - t_eps && !last) {
        save_checkpoint();
        while (next_ckpt <= t + t_eps) next_ckpt += ckpt_s;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now - last_flush > std::chrono::seconds(2)) {
        out.flush();
        last_flush = now;
      }
      progress.update(t, solver.step_count());
    }
  } catch (const cc::sph::UnstableError& e) {
    status = std::string("unstable: ") + e.what();
    code = kExitUnstable;
  }
  progress.done();
  const double wall =
      wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double psps = loop_s > 0 ? static_cast<double>(p.size()) * solver.step_count() / loop_s : 0.0;

  RunResult r;
  r.n_steps = solver.step_count();
  r.dt_s = solver.dt();
  r.particle_steps_per_s = psps;
  out.set_attribute("n_steps", r.n_steps);
  out.set_attribute("wall_s", wall);
  out.set_attribute("particle_steps_per_s", psps);
  out.set_attribute("max_penetration_m", max_pen);
  out.set_attribute("energy_error", solver.budgets().energy_error());
  out.set_attribute("momentum_residual", solver.budgets().momentum_residual());
  out.set_attribute("fcl_fallbacks", tb.tool->diagnostics().fallbacks);
  // Where the step's wall time went (this process only; a restarted run counts from the restart).
  {
    const cc::sph::PhaseTimes& ph = solver.phase_times();
    out.set_attribute("time_pair_loop_s", ph.pair_loop);
    out.set_attribute("time_neighbours_s", ph.neighbours);
    out.set_attribute("time_tool_s", ph.tools);
    out.set_attribute("time_predictor_s", ph.predictor);
    out.set_attribute("time_prepare_s", ph.prepare);
    out.set_attribute("time_corrector_s", ph.corrector);
    out.set_attribute("time_budgets_health_s", ph.budgets_health);
    out.set_attribute("time_step_total_s", ph.total());
    out.set_attribute("neighbour_list_builds", solver.neighbour_builds());
  }
  // Density-ratio extremes seen by the health checks (this process; every --health-every steps).
  {
    const cc::sph::DensityExtremes& de = solver.density_extremes();
    set_if_finite(out, "rho_ratio_min_seen", de.min_ratio);
    set_if_finite(out, "rho_ratio_min_seen_t_s", de.t_min_s);
    set_if_finite(out, "rho_ratio_max_seen", de.max_ratio);
  }

  ComparisonRow& row = r.row;
  row.model = fem ? "FE CF=" + format_cf(plan.cf) : "SPH.NO.F";
  row.cf = fem ? plan.cf : ComparisonRow::nan;
  const SeriesStats sc = steady_stats(ts, fcs, scene.t_window0_s, scene.t_window1_s);
  const SeriesStats sf = steady_stats(ts, ffs, scene.t_window0_s, scene.t_window1_s);
  row.Fc_mean_N = sc.mean;
  row.Fc_std_N = sc.stddev;
  row.Ff_mean_N = sf.mean;
  row.Ff_std_N = sf.stddev;
  row.steady_samples = sc.n;
  // 95 % confidence intervals of the window means by block averaging (drivers/block_stats.hpp)
  const MeanInterval ic = block_mean_interval(ts, fcs, scene.t_window0_s, scene.t_window1_s);
  const MeanInterval jf = block_mean_interval(ts, ffs, scene.t_window0_s, scene.t_window1_s);
  row.Fc_ci95_N = ic.half_width;
  row.Ff_ci95_N = jf.half_width;
  row.Fc_block_samples = static_cast<long>(ic.block_length);
  row.Ff_block_samples = static_cast<long>(jf.block_length);
  set_if_finite(out, "Fc_ci95_N", ic.half_width);
  set_if_finite(out, "Ff_ci95_N", jf.half_width);
  if (ic.block_length > 0) out.set_attribute("Fc_ci95_block_samples", static_cast<long>(ic.block_length));
  if (jf.block_length > 0) out.set_attribute("Ff_ci95_block_samples", static_cast<long>(jf.block_length));
  if (!rot) {
    double sum = 0;
    long n = 0;
    for (std::size_t k = 0; k < ts.size() && k < docs.size(); ++k)
      if (ts[k] >= scene.t_window0_s && ts[k] <= scene.t_window1_s && std::isfinite(docs[k])) sum += docs[k], ++n;
    const double doc = n > 0 ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
    row.depth_of_cut_error_um = doc * 1e6;
    set_if_finite(out, "depth_of_cut_error_m", doc);
    out.set_attribute("depth_of_cut_samples", n);
  }
  row.max_penetration_um = max_pen * 1e6;
  row.n_particles = static_cast<long>(p.size());
  row.wall_s = wall;
  if (!rot && code == kExitCompleted) {
    double tx, ty;
    scene.tip(solver.time(), tx, ty);
    const ChipFrame frame = orthogonal_chip_frame(tx, ty, scene.rake_deg * std::numbers::pi / 180.0,
                                                  scene.y_surface_m, scene.dx_m);
    ChipMetricOptions cmo;
    cmo.rake_length_m = scene.rake_length_m;
    const ChipMetrics cm = compute_chip_metrics(p, frame, cmo);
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
  }
  // Absent when the steady window holds no sample (a run shorter than the window's start).
  set_if_finite(out, "Fc_mean_N", row.Fc_mean_N);
  set_if_finite(out, "Ff_mean_N", row.Ff_mean_N);
  (void)n_workpiece;
  r.status = out.close(status);
  if (r.status != "completed" && code == kExitCompleted) code = kExitUnstable;
  r.exit_code = code;
  r.h5_path = out.final_h5_path();
  return r;
}

}  // namespace cc::drivers
