#include "drivers/option_table.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "drivers/scene.hpp"
#include "drivers/text.hpp"
#include "sph/kernel.hpp"

namespace cc::drivers {

std::string range_text(const Range& r) {
  return std::string(r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) + (r.hi_open ? ")" : "]");
}

bool in_range(double v, const Range& r) {
  if (!std::isfinite(v)) return false;
  if (r.lo_open ? !(v > r.lo) : !(v >= r.lo)) return false;
  if (r.hi_open ? !(v < r.hi) : !(v <= r.hi)) return false;
  return true;
}

std::string unit_suffix(const OptionSpec& s) {
  if (s.unit == "-" || s.unit == "count" || s.unit == "flag" || s.unit == "path" || s.unit.empty()) return "";
  return " " + s.unit;
}

std::string toml_real(double v) {
  std::string s = num(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 'n' covers nan/inf
  return s;
}

const OptionSpec* find_option(const std::vector<OptionSpec>& table, const std::string& name) {
  for (const auto& s : table)
    if (s.name == name) return &s;
  return nullptr;
}

namespace {

Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range open_lo(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
Range open_both(double lo, double hi) { return {lo, hi, true, true}; }

// Appends rows to the table under the current --help group. The row a method returns may be
// adjusted at once (it is invalidated by the next row).
class TableBuilder {
 public:
  void group(std::string g) { group_ = std::move(g); }
  OptionSpec& row(std::string name, OptionKind kind, std::string unit, std::string what, std::string def) {
    OptionSpec s;
    s.name = std::move(name);
    s.kind = kind;
    s.unit = std::move(unit);
    s.what = std::move(what);
    s.default_text = std::move(def);
    s.group = group_;
    t_.push_back(std::move(s));
    return t_.back();
  }
  // `given`, if any, records that the value was set (a default depends on it).
  OptionSpec& real(std::string name, double Options::*m, std::string unit, std::string what, std::string def,
                   Range r, bool Options::*given = nullptr) {
    OptionSpec& s = row(std::move(name), OptionKind::Real, std::move(unit), std::move(what), std::move(def));
    s.range = r;
    s.set = [m, given](Options& o, const OptionValue& v) {
      o.*m = std::get<double>(v);
      if (given) o.*given = true;
    };
    s.toml = [m](const Options& o) { return toml_real(o.*m); };
    return s;
  }
  OptionSpec& integer(std::string name, int Options::*m, std::string what, std::string def, Range r,
                      bool Options::*given = nullptr) {
    OptionSpec& s = row(std::move(name), OptionKind::Integer, "count", std::move(what), std::move(def));
    s.range = r;
    s.set = [m, given](Options& o, const OptionValue& v) {
      o.*m = static_cast<int>(std::get<long long>(v));
      if (given) o.*given = true;
    };
    s.toml = [m](const Options& o) { return std::to_string(o.*m); };
    return s;
  }
  OptionSpec& flag(std::string name, bool Options::*m, std::string what) {
    OptionSpec& s = row(std::move(name), OptionKind::Flag, "flag", std::move(what), "off");
    s.set = [m](Options& o, const OptionValue& v) { o.*m = std::get<bool>(v); };
    s.toml = [m](const Options& o) { return std::string(o.*m ? "true" : "false"); };
    return s;
  }
  OptionSpec& choice(std::string name, std::vector<std::string> choices, std::string what, std::string def,
                     std::function<void(Options&, const std::string&)> set,
                     std::function<std::string(const Options&)> get) {
    OptionSpec& s = row(std::move(name), OptionKind::Choice, "-", std::move(what), std::move(def));
    s.choices = std::move(choices);
    s.set = [set](Options& o, const OptionValue& v) { set(o, std::get<std::string>(v)); };
    s.toml = [get](const Options& o) { return toml_quote(get(o)); };
    return s;
  }
  // A choice between named values of one Options member (an enum or a bool), in --help order.
  template <class E>
  OptionSpec& named(std::string name, std::vector<std::pair<std::string, E>> values, std::string what,
                    std::string def, E Options::*m) {
    std::vector<std::string> names;
    for (const auto& [text, v] : values) names.push_back(text);
    const auto set = [values, m](Options& o, const std::string& text) {
      for (const auto& [t, v] : values)
        if (t == text) o.*m = v;
    };
    const auto get = [values, m](const Options& o) {
      for (const auto& [t, v] : values)
        if (o.*m == v) return t;
      return std::string();
    };
    return choice(std::move(name), std::move(names), std::move(what), std::move(def), set, get);
  }
  OptionSpec& cli_only(std::string name, OptionKind kind, std::string unit, std::string what) {
    OptionSpec& s = row(std::move(name), kind, std::move(unit), std::move(what),
                        kind == OptionKind::Flag ? "off" : "none");
    s.use = OptionUse::CliOnly;
    return s;
  }
  std::vector<OptionSpec> take() { return std::move(t_); }

 private:
  std::vector<OptionSpec> t_;
  std::string group_;
};

// "sph and fem", "a, b and c"
std::string and_list(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return out;
}

std::string tool_help(const ToolRegistry& tools) {
  std::string d = "tool model: ";
  for (const auto& m : tools.models()) d += m.name + " = " + m.description + ", ";
  return d + "all = " + and_list(tools.names()) + " for every --cf";
}

void scene_and_tool_rows(TableBuilder& t, const ToolRegistry& tools) {
  t.group("Scene and tool");
  std::vector<std::string> scenes;
  for (const auto& m : scene_models()) scenes.push_back(m.name);
  t.choice("scene", scenes, "cutting scene (paper Fig. 2a / 2b)", "orthogonal",
           [](Options& o, const std::string& v) { o.scene = v; }, [](const Options& o) { return o.scene; });
  std::vector<std::string> names = tools.names();
  names.push_back("all");
  t.choice("tool", names, tool_help(tools), "all", [](Options& o, const std::string& v) { o.tool = v; },
           [](const Options& o) { return o.tool; });
  OptionSpec& cf = t.row("cf", OptionKind::CfList, "-",
                         "Coulomb friction coefficient of the FE tool; with --tool all a comma list (not with --tool sph)",
                         "0.17 (fem), 0,0.17 (all)");
  cf.range = closed(0, 2);
  cf.set = [](Options& o, const OptionValue& v) {
    o.cf_list = std::get<std::vector<double>>(v);
    o.cf_given = true;
  };
  cf.toml = [](const Options& o) {
    std::string out = "[";
    for (std::size_t i = 0; i < o.cf_list.size(); ++i) out += (i ? ", " : "") + toml_real(o.cf_list[i]);
    return out + "]";
  };
  t.integer("resolution", &Options::resolution,
            "particles across the uncut chip thickness (orthogonal) or the radial depth (rotational)",
            "10 (2D), 4 (3D)", closed(4, 200), &Options::resolution_given);
  // t-end-ms also records that it was given (the rotational default depends on it).
  t.real("t-end-ms", &Options::t_end_ms, "ms", "simulated time", "0.3 (orthogonal), whole engagement (rotational)",
         open_lo(0, 100), &Options::t_end_given);
}

void orthogonal_rows(TableBuilder& t) {
  t.group("Orthogonal scene (--scene orthogonal)");
  t.real("speed-m-min", &Options::speed_m_min, "m/min", "cutting speed Vc", "800", open_lo(0, 10000));
  t.real("feed-mm", &Options::feed_mm, "mm", "feed = uncut chip thickness", "0.4", open_lo(0, 10));
  t.real("length-mm", &Options::length_mm, "mm",
         "workpiece length L (assumption); the default follows the cut: tool travel + 2.5 feed (the depth-of-cut "
         "band ahead of the tool) + 3 h + 3 dx, rounded up to 0.1 mm (5.3 at the defaults)",
         "follows the cut", open_lo(0, 1000), &Options::length_given);
  t.real("height-mm", &Options::height_mm, "mm", "workpiece height H (assumption)", "1", open_lo(0, 1000));
  t.named<Support>("support", {{"right", Support::Right}, {"right-bottom", Support::RightBottom}},
                   "workpiece clamp (3 fixed particle layers each): right = the right end only (the paper's "
                   "condition; the free end swings), right-bottom = the right end and the bottom",
                   "right-bottom", &Options::support);
}

void profile_rows(TableBuilder& t) {
  t.group("Tool profile and width (both scenes)");
  t.real("rake-deg", &Options::rake_deg, "deg", "rake angle", "17.5", open_both(-45, 90));
  t.real("clearance-deg", &Options::clearance_deg, "deg", "clearance angle (assumption)", "7", open_lo(0, 45));
  t.real("edge-radius-um", &Options::edge_radius_um, "um", "cutting-edge radius, 0 = sharp (assumption)", "0",
         closed(0, 1000));
  t.real("width-mm", &Options::width_mm, "mm",
         "out-of-plane width b = depth of cut: 2D, the plane-strain forces per unit width times b; 3D, the "
         "workpiece slab's width (z from -b/2 to b/2; forces are the slab's totals)",
         "4 (orthogonal 2D), the feed (orthogonal 3D), 0.1 (rotational)", open_lo(0, 1000), &Options::width_given);
}

void dimension_rows(TableBuilder& t) {
  t.group("Three dimensions (docs/numerics.md §11)");
  t.named<int>("dimension", {{"2", 2}, {"3", 3}},
               "2 = plane strain (the 2D solver; forces x --width-mm); 3 = the workpiece is a slab of width "
               "--width-mm, the tool the profile extruded over it and beyond (free sides: max(4 h, feed) further "
               "on each side), every force and heat a total [N], [W], [J], forces also per unit width [N/mm]. 3D runs "
               "on the cluster or full list",
               "2", &Options::dimension);
  t.named<Sides>("sides", {{"free", Sides::Free}, {"periodic", Sides::Periodic}},
                 "3D: the slab's faces at z = +-b/2: free (material may flow out sideways: side flow, burr) or "
                 "periodic (plane strain by construction; orthogonal scene only)",
                 "free", &Options::sides)
      .use = OptionUse::ThreeD;
}

void sph_tool_rows(TableBuilder& t) {
  t.group("SPH.NO.F tool (--tool sph or all)");
  using cc::sph::ToolWallState;
  t.named<ToolWallState>(
      "sph-tool-state", {{"extrapolated", ToolWallState::Extrapolated}, {"evolved", ToolWallState::Evolved}},
      "SPH.NO.F wall state: extrapolated = p from the workpiece neighbours plus the acceleration term (Adami, "
      "Hu & Adams 2012), p >= 0, density from the EOS inverse, p = 0 without workpiece neighbours (steady "
      "force); evolved = tool density from the continuity equation, p = max(0, K(rho/rho0 - 1)) (the paper's "
      "rule A1; its force keeps rising as a layer stagnates on the rake face, docs/numerics.md 5.2)",
      "extrapolated", &Options::sph_tool_state);
  t.named<bool>("sph-tool-viscosity", {{"on", true}, {"off", false}},
                "SPH.NO.F: artificial viscosity on tool-workpiece particle pairs (workpiece pairs keep it either way; "
                "the paper's momentum equation has none, and off gives the steadier force, docs/numerics.md 5.2)",
                "off", &Options::sph_tool_viscosity);
}

void rotational_rows(TableBuilder& t) {
  t.group("Rotational scene (--scene rotational)");
  t.real("tip-speed-m-s", &Options::tip_speed_m_s, "m/s", "tangential speed of the tool tip", "19.89",
         open_lo(0, 1000));
  t.real("radial-depth-mm", &Options::radial_depth_mm, "mm", "how far the tool tip dips below the surface", "0.2",
         open_lo(0, 10));
  t.real("tool-radius-mm", &Options::tool_radius_mm, "mm", "radius from the rotation centre O to the tool tip "
         "(assumption)", "10", open_lo(0, 10000));
}

void output_rows(TableBuilder& t) {
  t.group("Output");
  OptionSpec& out = t.row("out", OptionKind::Path, "path", "HDF5 output file (sph, fem) or directory (all)",
                          "a new directory runs/<scene>-<UTC time>/ (runs/latest points to it) holding <scene>_sph.h5 and "
                          "<scene>_fem_cf<CF>.h5");
  out.set = [](Options& o, const OptionValue& v) {
    o.out_path = std::get<std::string>(v);
    o.out_given = true;
  };
  out.toml = [](const Options& o) { return toml_quote(o.out_path); };
  t.flag("overwrite", &Options::overwrite, "replace existing output files");
  t.integer("frames", &Options::frames,
            "particle snapshots after the t = 0 frame (also written), evenly spread, the last state "
            "included; 0 = none at all",
            "10", closed(0, 100000));
}

void solver_rows(TableBuilder& t) {
  t.group("Solver (accuracy / speed / stability studies)");
  t.real("cfl", &Options::cfl, "-", "Courant number of the time step (values past the stable limit are accepted)",
         "0.3", open_lo(0, 2));
  t.choice("kernel", {"cubic", "wendland"}, "smoothing kernel: cubic spline M4 or Wendland C2", "cubic",
           [](Options& o, const std::string& v) { o.kernel = cc::sph::kernel_from_string(v); },
           [](const Options& o) { return std::string(cc::sph::to_string(o.kernel)); });
  t.real("h-over-dx", &Options::h_over_dx, "-", "smoothing length / particle spacing", "1.5", closed(1.0, 2.5));
  t.real("xsph", &Options::xsph, "-", "XSPH velocity smoothing coefficient, 0 = off", "0.5", closed(0, 1));
  t.real("av-alpha", &Options::av_alpha, "-", "artificial viscosity alpha (linear term)", "1", closed(0, 10));
  t.real("av-beta", &Options::av_beta, "-", "artificial viscosity beta (quadratic term)", "1", closed(0, 10));
  t.real("art-stress", &Options::art_stress, "-", "artificial stress coefficient (tensile instability), 0 = off",
         "0.3", closed(0, 1));
  t.real("penalty-alpha", &Options::penalty_alpha, "-", "contact penalty stiffness scale of the FE tool", "0.1",
         open_both(0, 4));
  t.real("ramp-us", &Options::ramp_us, "us",
         "tool start ramp of the orthogonal scene: velocity rises from 0 to full over this time (the rotational "
         "tool is already spinning at full speed when it starts, 3 dx of arc before the workpiece)", "2",
         closed(0, 1000));
  using cc::sph::ContinuityForm;
  t.named<ContinuityForm>("continuity", {{"volume", ContinuityForm::Volume}, {"mass", ContinuityForm::Mass}},
                      "density-rate form: volume (rho_i sum V_j ...) or mass (sum m_j ..., paper Eq. 10)", "volume",
                      &Options::continuity);
  t.named<bool>("contact-query", {{"fcl", true}, {"exact", false}},
                "proximity query of the FE tool: fcl = FCL mesh distance (exact 2D routine as guarded fallback), "
                "exact = the exact 2D point-to-profile routine only",
                "fcl", &Options::contact_fcl);
  t.real("sample-us", &Options::sample_us, "us",
         "force sample interval: each sample is the mean per-step force over this much simulated time", "0.5",
         open_lo(0, 1000));
  t.flag("gradient-correction", &Options::gradient_correction, "Randles-Libersky correction of the velocity gradient");
  using cc::sph::PairList;
  t.named<PairList>("pair-list", {{"cluster", PairList::Cluster}, {"half", PairList::Half}, {"full", PairList::Full}},
                    "how the pair loop visits the pairs (the same sums in another order: forces agree to round-off): "
                    "cluster = each particle over clusters of 8 consecutive particles (fastest, docs/performance.md), "
                    "half = each pair once (Newton's third law), full = each pair from both sides",
                    "cluster", &Options::pair_list);
  using cc::sph::Precision;
  t.named<Precision>("precision", {{"double", Precision::Double}, {"mixed", Precision::Mixed}},
                     "scalar type of the pair terms: double = everything in double (the reference); mixed = the "
                     "kernel, pair tensor, pair force, continuity, energy and XSPH terms in single precision on "
                     "relative quantities (r_ij, v_ij formed in double), their sums over the neighbours, positions, "
                     "time integration, the constitutive update and the budgets in double (forces agree with "
                     "double to round-off, docs/numerics.md §10; its speed on this machine: docs/performance.md)",
                     "double", &Options::precision);
  t.integer("health-every", &Options::health_every, "time steps between health checks (NaN, density bounds)", "10",
            closed(1, 1000000));
  t.real("rho-ratio-min", &Options::rho_ratio_min, "-",
         "health check: a workpiece particle with rho/rho0 below this stops the run as unstable (exit 3); the "
         "output records the smallest ratio seen either way (rho_ratio_min_seen)",
         "0.9", open_both(0, 1));
  t.real("rho-ratio-max", &Options::rho_ratio_max, "-",
         "health check: a workpiece particle with rho/rho0 above this stops the run as unstable (exit 3)", "1.1",
         open_lo(1, 10));
}

void material_rows(TableBuilder& t) {
  t.group("Workpiece material (--material jc: Johnson-Cook; defaults A2024-T351, validation/data/materials.csv)");
  using cc::sph::MaterialModel;
  t.named<MaterialModel>("material", {{"epp", MaterialModel::ElasticPerfectlyPlastic}, {"jc", MaterialModel::JohnsonCook}},
                          "workpiece plasticity: epp = elastic-perfectly plastic, sigma_y 440 MPa (paper Table 2); "
                          "jc = Johnson-Cook with adiabatic heating (frames get T_K)",
                          "epp", &Options::material);
  using cc::sph::DamageModel;
  t.named<DamageModel>("damage", {{"none", DamageModel::None}, {"jc", DamageModel::JohnsonCook}},
                        "workpiece failure: jc = Johnson-Cook damage D1-D5 (needs --material jc); failed material "
                        "(D >= 1) keeps no deviatoric stress and no tension",
                        "none", &Options::damage);
  const auto jc = [&t](std::string name, double Options::*m, std::string unit, std::string what, std::string def,
                       Range r, OptionUse use = OptionUse::Jc) {
    t.real(std::move(name), m, std::move(unit), std::move(what), std::move(def), r).use = use;
  };
  jc("jc-a-mpa", &Options::jc_a_mpa, "MPa", "Johnson-Cook A, initial yield stress", "352", open_lo(0, 1e4));
  jc("jc-b-mpa", &Options::jc_b_mpa, "MPa", "Johnson-Cook B, hardening modulus", "440", closed(0, 1e4));
  jc("jc-n", &Options::jc_n, "-", "Johnson-Cook n, hardening exponent", "0.42", open_lo(0, 2));
  jc("jc-c", &Options::jc_c, "-", "Johnson-Cook C, strain-rate coefficient", "0.0083", closed(0, 1));
  jc("jc-m", &Options::jc_m, "-", "Johnson-Cook m, thermal-softening exponent, 0 = no softening", "1", closed(0, 10));
  jc("jc-epsdot0", &Options::jc_epsdot0, "1/s", "Johnson-Cook reference plastic strain rate", "1", open_lo(0, 1e9));
  jc("jc-tmelt-c", &Options::jc_tmelt_c, "degC", "Johnson-Cook melting temperature Tm", "520", open_lo(-273.15, 1e4));
  jc("jc-troom-c", &Options::jc_troom_c, "degC", "room temperature: the initial temperature of workpiece and tool, and the Johnson-Cook Tr",
     "25", open_lo(-273.15, 1e4));
  jc("cp", &Options::cp_j_kg_k, "J/(kg K)", "specific heat of the workpiece (plastic heating, conduction)", "875",
     open_lo(0, 1e5), OptionUse::Thermal);
  jc("taylor-quinney", &Options::taylor_quinney, "-", "fraction of plastic work turned into heat", "0.9", closed(0, 1),
     OptionUse::Thermal);
  const OptionUse d = OptionUse::JcDamage;
  jc("jc-d1", &Options::jc_d1, "-", "Johnson-Cook damage D1", "0.13", closed(-10, 10), d);
  jc("jc-d2", &Options::jc_d2, "-", "Johnson-Cook damage D2", "0.13", closed(-10, 10), d);
  jc("jc-d3", &Options::jc_d3, "-", "Johnson-Cook damage D3 (triaxiality exponent)", "-1.5", closed(-100, 100), d);
  jc("jc-d4", &Options::jc_d4, "-", "Johnson-Cook damage D4 (strain rate)", "0.011", closed(-10, 10), d);
  jc("jc-d5", &Options::jc_d5, "-", "Johnson-Cook damage D5 (temperature)", "0", closed(-10, 10), d);
}

void heat_rows(TableBuilder& t) {
  t.group("Heat (--thermal; defaults validation/data/materials.csv, docs/numerics.md §2.8)");
  using cc::sph::ThermalMode;
  t.named<ThermalMode>("thermal", {{"off", ThermalMode::Off}, {"adiabatic", ThermalMode::Adiabatic},
                                   {"conduction", ThermalMode::Conduction}},
                       "off = no temperature; adiabatic = plastic work heats the particle where it is done "
                       "(--taylor-quinney, --cp); conduction = adiabatic + heat conduction in workpiece and "
                       "SPH.NO.F tool (Cleary-Monaghan SPH Laplacian) and heat exchange with the FE tool "
                       "(interface conductance, friction heat, lumped tool body); frames get T_K, /force gets "
                       "q_tool_W, T_interface_K, T_tool_K; --material jc needs adiabatic or conduction",
                       "off (epp), adiabatic (jc)", &Options::thermal);
  const auto cond = [&t](std::string name, double Options::*m, std::string unit, std::string what, std::string def,
                         Range r) { t.real(std::move(name), m, std::move(unit), std::move(what), std::move(def), r).use = OptionUse::Conduction; };
  cond("conductivity", &Options::conductivity_w_mk, "W/(m K)", "workpiece thermal conductivity (A2024, generic)", "121",
       open_lo(0, 1e4));
  cond("tool-conductivity", &Options::tool_conductivity_w_mk, "W/(m K)",
       "tool thermal conductivity (tungsten carbide, recalled)", "50", open_lo(0, 1e4));
  cond("tool-cp", &Options::tool_cp_j_kg_k, "J/(kg K)", "tool specific heat (tungsten carbide, recalled)", "400",
       open_lo(0, 1e5));
  cond("tool-density", &Options::tool_density_kg_m3, "kg/m^3",
       "tool density, for the tool's heat capacity only (paper Table 2)", "11900", open_lo(0, 1e5));
  cond("interface-conductance", &Options::interface_conductance, "W/(m^2 K)",
       "FE tool: tool-chip interface heat transfer coefficient h (assumed; no measured value)", "1e7",
       closed(0, 1e12));
  cond("friction-heat-to-tool", &Options::friction_heat_to_tool, "-",
       "FE tool: share of the friction heat that goes into the tool (the rest heats the chip particle)", "0.1",
       closed(0, 1));
}

void run_rows(TableBuilder& t) {
  t.group("Run");
  t.integer("threads", &Options::threads, "worker threads (the most an adaptive run uses)", "all cores", closed(1, 256),
            &Options::threads_given);
  t.named<ThreadPolicy>("thread-policy", {{"adaptive", ThreadPolicy::Adaptive}, {"fixed", ThreadPolicy::Fixed}},
                        "adaptive = the run times its steps and uses fewer threads while that is faster (another "
                        "process on the machine), waiting threads spin; fixed = always --threads, waiting threads "
                        "sleep. Results are bit-identical for any thread count (docs/performance.md)",
                        "adaptive", &Options::thread_policy);
  t.flag("quiet", &Options::quiet, "no progress output");
  t.real("checkpoint-every-ms", &Options::checkpoint_every_ms, "ms",
         "write the restart file <out stem>.restart every this much simulated time; 0 = only when "
         "interrupted (SIGINT/SIGTERM)", "0", closed(0, 100));
  t.cli_only("restart", OptionKind::Path, "path", "continue the run saved in this restart file (same scene, tool and "
             "solver options; --tool sph or fem); the output goes to a new --out, or without one to a new run "
             "directory");
  t.real("max-particles", &Options::max_particles, "count",
         "refuse runs whose estimated particle count exceeds this", "2e7", closed(1, 1e12));
  t.cli_only("config", OptionKind::Path, "path", "TOML file with options (key = option name without dashes); "
             "command-line values override it");
  t.cli_only("print-config", OptionKind::Flag, "flag", "print the resolved options as TOML and exit");
  t.cli_only("version", OptionKind::Flag, "flag", "print the version and exit");
}

bool listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

Unused unused_by_scene(const OptionSpec& s, const Options& o) {
  std::vector<std::string> owners;
  for (const auto& m : scene_models())
    if (listed(m.options, s.name)) owners.push_back(m.name);
  if (owners.empty() || listed(owners, o.scene)) return {};
  std::string list;
  for (std::size_t i = 0; i < owners.size(); ++i) list += (i ? " or " : "") + owners[i];
  return {"applies only to --scene " + list + " (the scene is " + o.scene + ")", "not used by scene " + o.scene};
}

Unused unused_by_tool(const OptionSpec& s, const Options& o) {
  const auto chosen = o.chosen_tools();
  const ToolModel* owner = nullptr;
  for (const auto& m : o.tool_models->models()) {
    if (!m.owns(s.name)) continue;
    if (std::find(chosen.begin(), chosen.end(), &m) != chosen.end()) return {};
    if (!owner) owner = &m;
  }
  if (!owner || chosen.empty()) return {};
  const std::string note = "not used by tool " + o.tool;
  if (s.name == "cf")
    return {"sets the Coulomb friction coefficient of " + owner->long_name + "; it cannot be combined with --tool " +
                o.tool + " (" + chosen.front()->long_name + " has no friction coefficient; use --tool " + owner->name +
                " or --tool all)",
            note};
  return {"applies only to " + owner->long_name + " (--tool " + owner->name + " or all; the tool is " + o.tool + ")",
          note};
}

}  // namespace

std::vector<OptionSpec> option_table(const ToolRegistry& tools) {
  TableBuilder t;
  scene_and_tool_rows(t, tools);
  orthogonal_rows(t);
  profile_rows(t);
  dimension_rows(t);
  sph_tool_rows(t);
  rotational_rows(t);
  output_rows(t);
  solver_rows(t);
  material_rows(t);
  heat_rows(t);
  run_rows(t);
  return t.take();
}

Unused unused_by(const OptionSpec& s, const Options& o) {
  if (Unused u = unused_by_scene(s, o); !u.reason.empty()) return u;
  if (Unused u = unused_by_tool(s, o); !u.reason.empty()) return u;
  if (s.use == OptionUse::Jc && o.material != cc::sph::MaterialModel::JohnsonCook)
    return {"applies only to --material jc (the material is epp)", "not used by material epp"};
  if (s.use == OptionUse::JcDamage && o.damage != cc::sph::DamageModel::JohnsonCook)
    return {"applies only to --damage jc (damage is none)", "not used by damage none"};
  if (s.use == OptionUse::Thermal && o.thermal == cc::sph::ThermalMode::Off)
    return {"applies only to --thermal adiabatic or conduction (thermal is off)", "not used by thermal off"};
  if (s.use == OptionUse::ThreeD && o.dimension != 3)
    return {"applies only to --dimension 3 (the dimension is 2)", "not used in 2D"};
  if (s.use == OptionUse::Conduction && o.thermal != cc::sph::ThermalMode::Conduction)
    return {std::string("applies only to --thermal conduction (thermal is ") + cc::sph::to_string(o.thermal) + ")",
            std::string("not used by thermal ") + cc::sph::to_string(o.thermal)};
  return {};
}

}  // namespace cc::drivers
