// Command-line and TOML options of the cutcompare driver (see options.hpp for the rules users see).
//
// Flow of parse_options():
//   CLI11 collects the raw command-line text of every option (no numeric conversion in CLI11, so every value
//   goes through the same checks) -> the config file, if any, is read with toml++ -> each value, from either
//   source, is converted and range-checked with a label naming where it came from -> command-line values
//   override config values -> scene/tool defaults -> cross-field checks (geometry, time, size guard, output
//   files). Any failure throws OptionError, caught once at the top and turned into exit code 2.
#include "drivers/options.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <variant>

#include <CLI/CLI.hpp>
#include <toml++/toml.h>

#include "contact/tool_profile.hpp"
#include "cutcompare_version.hpp"
#include "drivers/scene.hpp"

namespace cc::drivers {

const char* to_string(Scene s) { return s == Scene::Orthogonal ? "orthogonal" : "rotational"; }
const char* to_string(ToolChoice t) {
  switch (t) {
    case ToolChoice::Sph: return "sph";
    case ToolChoice::Fem: return "fem";
    case ToolChoice::All: return "all";
  }
  return "?";
}
const char* to_string(Continuity c) { return c == Continuity::Volume ? "volume" : "mass"; }
const char* to_string(MaterialChoice m) { return m == MaterialChoice::Jc ? "jc" : "epp"; }
const char* to_string(DamageChoice d) { return d == DamageChoice::Jc ? "jc" : "none"; }
const char* to_string(Support s) { return s == Support::Right ? "right" : "right-bottom"; }
const char* to_string(SphToolState s) { return s == SphToolState::Evolved ? "evolved" : "extrapolated"; }

double Options::dx_mm() const {
  return (scene == Scene::Orthogonal ? feed_mm : radial_depth_mm) / static_cast<double>(resolution);
}
double Options::h_mm() const { return h_over_dx * dx_mm(); }

namespace {

// ---------------------------------------------------------------------------------------------------------------
// Small helpers
// ---------------------------------------------------------------------------------------------------------------

class OptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& msg) { throw OptionError(msg); }

// Shortest text that reads back to the same double ("800", "0.17", "1e-05").
std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == std::floor(v) && std::fabs(v) < 1e7) return std::to_string(static_cast<long long>(v));
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// Rounded text for messages ("2.653").
std::string approx(double v, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::optional<double> parse_real_text(const std::string& text) {
  if (text.empty()) return std::nullopt;
  double v = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;  // from_chars does not take a leading '+'
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last) return std::nullopt;
  return v;
}

std::optional<long long> parse_integer_text(const std::string& text) {
  if (text.empty()) return std::nullopt;
  long long v = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last) return std::nullopt;
  return v;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string toml_quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

// A double written so that TOML reads it back as a float: "800.0", "0.17", "1e-05".
std::string toml_real(double v) {
  std::string s = num(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 'n' covers nan/inf
  return s;
}

// ---------------------------------------------------------------------------------------------------------------
// The option table
// ---------------------------------------------------------------------------------------------------------------

enum class Kind { Real, Integer, Choice, Flag, CfList, Path };
enum class Use { Both, Orthogonal, Rotational, FeTool, SphTool, CliOnly, Jc, JcDamage };

// Allowed interval; open ends are excluded. Integers use the same notation, e.g. [4, 200].
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
};
Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range open_lo(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
Range open_both(double lo, double hi) { return {lo, hi, true, true}; }

std::string range_text(const Range& r) {
  return std::string(r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) + (r.hi_open ? ")" : "]");
}
bool in_range(double v, const Range& r) {
  if (!std::isfinite(v)) return false;
  if (r.lo_open ? !(v > r.lo) : !(v >= r.lo)) return false;
  if (r.hi_open ? !(v < r.hi) : !(v <= r.hi)) return false;
  return true;
}

using Value = std::variant<double, long long, std::string, bool, std::vector<double>>;

struct Spec {
  std::string name;          // without dashes; the TOML key
  Kind kind = Kind::Real;
  std::string unit;          // shown in [brackets]
  std::string what;          // one-line description
  std::string default_text;  // shown in --help
  std::string group;         // --help section
  Range range{};
  std::vector<std::string> choices{};
  Use use = Use::Both;
  std::function<void(Options&, const Value&)> set{};
  std::function<std::string(const Options&)> toml{};  // value as TOML text (empty function: not written)
};

std::string unit_suffix(const Spec& s) {
  if (s.unit == "-" || s.unit == "count" || s.unit == "flag" || s.unit == "path" || s.unit.empty()) return "";
  return " " + s.unit;
}

const std::vector<Spec>& specs() {
  static const std::vector<Spec> table = [] {
    std::vector<Spec> t;
    auto real = [&t](std::string name, double Options::*m, std::string unit, std::string what, std::string def,
                     Range r, std::string group, Use use = Use::Both) {
      Spec s;
      s.name = std::move(name);
      s.kind = Kind::Real;
      s.unit = std::move(unit);
      s.what = std::move(what);
      s.default_text = std::move(def);
      s.group = std::move(group);
      s.range = r;
      s.use = use;
      s.set = [m](Options& o, const Value& v) { o.*m = std::get<double>(v); };
      s.toml = [m](const Options& o) { return toml_real(o.*m); };
      t.push_back(std::move(s));
    };
    auto integer = [&t](std::string name, int Options::*m, std::string what, std::string def, Range r,
                        std::string group) {
      Spec s;
      s.name = std::move(name);
      s.kind = Kind::Integer;
      s.unit = "count";
      s.what = std::move(what);
      s.default_text = std::move(def);
      s.group = std::move(group);
      s.range = r;
      s.set = [m](Options& o, const Value& v) { o.*m = static_cast<int>(std::get<long long>(v)); };
      s.toml = [m](const Options& o) { return std::to_string(o.*m); };
      t.push_back(std::move(s));
    };
    auto flag = [&t](std::string name, bool Options::*m, std::string what, std::string group) {
      Spec s;
      s.name = std::move(name);
      s.kind = Kind::Flag;
      s.unit = "flag";
      s.what = std::move(what);
      s.default_text = "off";
      s.group = std::move(group);
      s.set = [m](Options& o, const Value& v) { o.*m = std::get<bool>(v); };
      s.toml = [m](const Options& o) { return std::string(o.*m ? "true" : "false"); };
      t.push_back(std::move(s));
    };
    auto choice = [&t](std::string name, std::vector<std::string> choices, std::string what, std::string def,
                       std::string group, std::function<void(Options&, const std::string&)> set,
                       std::function<std::string(const Options&)> get) {
      Spec s;
      s.name = std::move(name);
      s.kind = Kind::Choice;
      s.unit = "-";
      s.what = std::move(what);
      s.default_text = std::move(def);
      s.group = std::move(group);
      s.choices = std::move(choices);
      s.set = [set](Options& o, const Value& v) { set(o, std::get<std::string>(v)); };
      s.toml = [get](const Options& o) { return toml_quote(get(o)); };
      t.push_back(std::move(s));
    };
    auto cli_only = [&t](std::string name, Kind kind, std::string unit, std::string what, std::string group) {
      Spec s;
      s.name = std::move(name);
      s.kind = kind;
      s.unit = std::move(unit);
      s.what = std::move(what);
      s.default_text = kind == Kind::Flag ? "off" : "none";
      s.group = std::move(group);
      s.use = Use::CliOnly;
      t.push_back(std::move(s));
    };

    const std::string G_SCENE = "Scene and tool";
    const std::string G_ORTHO = "Orthogonal scene (--scene orthogonal)";
    const std::string G_PROF = "Tool profile and width (both scenes)";
    const std::string G_SPHTOOL = "SPH.NO.F tool (--tool sph or all)";
    const std::string G_ROT = "Rotational scene (--scene rotational)";
    const std::string G_OUT = "Output";
    const std::string G_SOLVER = "Solver (accuracy / speed / stability studies)";
    const std::string G_RUN = "Run";
    const std::string G_MAT = "Workpiece material (--material jc: Johnson-Cook; defaults A2024-T351, validation/data/materials.csv)";

    choice("scene", {"orthogonal", "rotational"}, "cutting scene (paper Fig. 2a / 2b)", "orthogonal", G_SCENE,
           [](Options& o, const std::string& v) { o.scene = v == "orthogonal" ? Scene::Orthogonal : Scene::Rotational; },
           [](const Options& o) { return std::string(to_string(o.scene)); });
    choice("tool", {"sph", "fem", "all"},
           "tool model: sph = SPH.NO.F particle tool, fem = FE tool with Coulomb friction, all = sph and fem for "
           "every --cf",
           "all", G_SCENE,
           [](Options& o, const std::string& v) {
             o.tool = v == "sph" ? ToolChoice::Sph : v == "fem" ? ToolChoice::Fem : ToolChoice::All;
           },
           [](const Options& o) { return std::string(to_string(o.tool)); });
    {
      Spec s;
      s.name = "cf";
      s.kind = Kind::CfList;
      s.unit = "-";
      s.what = "Coulomb friction coefficient of the FE tool; with --tool all a comma list (not with --tool sph)";
      s.default_text = "0.17 (fem), 0,0.17 (all)";
      s.group = G_SCENE;
      s.range = closed(0, 2);
      s.use = Use::FeTool;
      s.set = [](Options& o, const Value& v) {
        o.cf_list = std::get<std::vector<double>>(v);
        o.cf_given = true;
      };
      s.toml = [](const Options& o) {
        std::string out = "[";
        for (std::size_t i = 0; i < o.cf_list.size(); ++i) out += (i ? ", " : "") + toml_real(o.cf_list[i]);
        return out + "]";
      };
      t.push_back(std::move(s));
    }
    integer("resolution", &Options::resolution,
            "particles across the uncut chip thickness (orthogonal) or the radial depth (rotational)", "10",
            closed(4, 200), G_SCENE);
    real("t-end-ms", &Options::t_end_ms, "ms", "simulated time", "0.2 (orthogonal), whole engagement (rotational)",
         open_lo(0, 100), G_SCENE);
    // t-end-ms also records that it was given (the rotational default depends on it).
    t.back().set = [](Options& o, const Value& v) {
      o.t_end_ms = std::get<double>(v);
      o.t_end_given = true;
    };

    real("speed-m-min", &Options::speed_m_min, "m/min", "cutting speed Vc", "800", open_lo(0, 10000), G_ORTHO,
         Use::Orthogonal);
    real("feed-mm", &Options::feed_mm, "mm", "feed = uncut chip thickness", "0.4", open_lo(0, 10), G_ORTHO,
         Use::Orthogonal);
    real("length-mm", &Options::length_mm, "mm",
         "workpiece length L (assumption); the default follows the cut: tool travel + 2.5 feed (the depth-of-cut "
         "band ahead of the tool) + 3 h + 3 dx, rounded up to 0.1 mm (4.0 at the defaults)",
         "follows the cut", open_lo(0, 1000), G_ORTHO, Use::Orthogonal);
    t.back().set = [](Options& o, const Value& v) {
      o.length_mm = std::get<double>(v);
      o.length_given = true;
    };
    real("height-mm", &Options::height_mm, "mm", "workpiece height H (assumption)", "1", open_lo(0, 1000), G_ORTHO,
         Use::Orthogonal);
    choice("support", {"right", "right-bottom"},
           "workpiece clamp (3 fixed particle layers each): right = the right end only (the paper's condition; the "
           "free end swings), right-bottom = the right end and the bottom",
           "right-bottom", G_ORTHO,
           [](Options& o, const std::string& v) { o.support = v == "right" ? Support::Right : Support::RightBottom; },
           [](const Options& o) { return std::string(to_string(o.support)); });
    t.back().use = Use::Orthogonal;

    real("rake-deg", &Options::rake_deg, "deg", "rake angle", "17.5", open_both(-45, 90), G_PROF);
    real("clearance-deg", &Options::clearance_deg, "deg", "clearance angle (assumption)", "7", open_lo(0, 45),
         G_PROF);
    real("edge-radius-um", &Options::edge_radius_um, "um", "cutting-edge radius, 0 = sharp (assumption)", "0",
         closed(0, 1000), G_PROF);
    real("width-mm", &Options::width_mm, "mm", "out-of-plane width b = depth of cut (plane strain; force x b)",
         "4 (orthogonal), 0.1 (rotational)", open_lo(0, 1000), G_PROF);
    t.back().set = [](Options& o, const Value& v) {
      o.width_mm = std::get<double>(v);
      o.width_given = true;
    };

    choice("sph-tool-state", {"evolved", "extrapolated"},
           "SPH.NO.F wall state: evolved = tool density from the continuity equation, p = max(0, K(rho/rho0 - 1)) "
           "(rule A1); extrapolated = p from the workpiece neighbours plus the acceleration term (Adami, Hu & "
           "Adams 2012), p >= 0, density from the EOS inverse, p = 0 without workpiece neighbours",
           "evolved", G_SPHTOOL,
           [](Options& o, const std::string& v) {
             o.sph_tool_state = v == "evolved" ? SphToolState::Evolved : SphToolState::Extrapolated;
           },
           [](const Options& o) { return std::string(to_string(o.sph_tool_state)); });
    t.back().use = Use::SphTool;
    choice("sph-tool-viscosity", {"on", "off"},
           "SPH.NO.F: artificial viscosity on tool-workpiece particle pairs (workpiece pairs keep it either way)",
           "on", G_SPHTOOL,
           [](Options& o, const std::string& v) { o.sph_tool_viscosity = v == "on"; },
           [](const Options& o) { return std::string(o.sph_tool_viscosity ? "on" : "off"); });
    t.back().use = Use::SphTool;

    real("tip-speed-m-s", &Options::tip_speed_m_s, "m/s", "tangential speed of the tool tip", "19.89",
         open_lo(0, 1000), G_ROT, Use::Rotational);
    real("radial-depth-mm", &Options::radial_depth_mm, "mm", "how far the tool tip dips below the surface", "0.2",
         open_lo(0, 10), G_ROT, Use::Rotational);
    real("tool-radius-mm", &Options::tool_radius_mm, "mm", "radius from the rotation centre O to the tool tip "
         "(assumption)", "10", open_lo(0, 10000), G_ROT, Use::Rotational);

    {
      Spec s;
      s.name = "out";
      s.kind = Kind::Path;
      s.unit = "path";
      s.what = "HDF5 output file (sph, fem) or directory (all)";
      s.default_text = "runs/<scene>_sph.h5, runs/<scene>_fem_cf<CF>.h5, or runs/ with --tool all";
      s.group = G_OUT;
      s.set = [](Options& o, const Value& v) {
        o.out_path = std::get<std::string>(v);
        o.out_given = true;
      };
      s.toml = [](const Options& o) { return toml_quote(o.out_path); };
      t.push_back(std::move(s));
    }
    flag("overwrite", &Options::overwrite, "replace existing output files", G_OUT);
    integer("frames", &Options::frames,
            "particle snapshots after the t = 0 frame (also written), evenly spread, the last state "
            "included; 0 = none at all",
            "10", closed(0, 100000), G_OUT);

    real("cfl", &Options::cfl, "-", "Courant number of the time step (values past the stable limit are accepted)",
         "0.3", open_lo(0, 2), G_SOLVER);
    choice("kernel", {"cubic", "wendland"}, "smoothing kernel: cubic spline M4 or Wendland C2", "cubic", G_SOLVER,
           [](Options& o, const std::string& v) { o.kernel = cc::sph::kernel_from_string(v); },
           [](const Options& o) { return std::string(cc::sph::to_string(o.kernel)); });
    real("h-over-dx", &Options::h_over_dx, "-", "smoothing length / particle spacing", "1.5", closed(1.0, 2.5),
         G_SOLVER);
    real("xsph", &Options::xsph, "-", "XSPH velocity smoothing coefficient, 0 = off", "0.5", closed(0, 1), G_SOLVER);
    real("av-alpha", &Options::av_alpha, "-", "artificial viscosity alpha (linear term)", "1", closed(0, 10),
         G_SOLVER);
    real("av-beta", &Options::av_beta, "-", "artificial viscosity beta (quadratic term)", "1", closed(0, 10),
         G_SOLVER);
    real("art-stress", &Options::art_stress, "-", "artificial stress coefficient (tensile instability), 0 = off",
         "0.3", closed(0, 1), G_SOLVER);
    real("penalty-alpha", &Options::penalty_alpha, "-", "contact penalty stiffness scale of the FE tool", "0.1",
         open_both(0, 4), G_SOLVER, Use::FeTool);
    real("ramp-us", &Options::ramp_us, "us",
         "tool start ramp of the orthogonal scene: velocity rises from 0 to full over this time (the rotational "
         "tool is already spinning at full speed when it starts, 3 dx of arc before the workpiece)", "2",
         closed(0, 1000), G_SOLVER, Use::Orthogonal);
    choice("continuity", {"volume", "mass"},
           "density-rate form: volume (rho_i sum V_j ...) or mass (sum m_j ..., paper Eq. 10)", "volume", G_SOLVER,
           [](Options& o, const std::string& v) { o.continuity = v == "volume" ? Continuity::Volume : Continuity::Mass; },
           [](const Options& o) { return std::string(to_string(o.continuity)); });
    choice("contact-query", {"fcl", "exact"},
           "proximity query of the FE tool: fcl = FCL mesh distance (exact 2D routine as guarded fallback), "
           "exact = the exact 2D point-to-profile routine only",
           "fcl", G_SOLVER,
           [](Options& o, const std::string& v) { o.contact_fcl = v == "fcl"; },
           [](const Options& o) { return std::string(o.contact_fcl ? "fcl" : "exact"); });
    t.back().use = Use::FeTool;
    real("sample-us", &Options::sample_us, "us",
         "force sample interval: each sample is the mean per-step force over this much simulated time", "0.5",
         open_lo(0, 1000), G_SOLVER);
    flag("gradient-correction", &Options::gradient_correction, "Randles-Libersky correction of the velocity gradient",
         G_SOLVER);
    integer("health-every", &Options::health_every, "time steps between health checks (NaN, density bounds)", "10",
            closed(1, 1000000), G_SOLVER);
    real("rho-ratio-min", &Options::rho_ratio_min, "-",
         "health check: a workpiece particle with rho/rho0 below this stops the run as unstable (exit 3); the "
         "output records the smallest ratio seen either way (rho_ratio_min_seen)",
         "0.9", open_both(0, 1), G_SOLVER);
    real("rho-ratio-max", &Options::rho_ratio_max, "-",
         "health check: a workpiece particle with rho/rho0 above this stops the run as unstable (exit 3)", "1.1",
         open_lo(1, 10), G_SOLVER);

    choice("material", {"epp", "jc"},
           "workpiece plasticity: epp = elastic-perfectly plastic, sigma_y 440 MPa (paper Table 2); jc = Johnson-Cook "
           "with adiabatic heating (frames get T_K)",
           "epp", G_MAT,
           [](Options& o, const std::string& v) { o.material = v == "jc" ? MaterialChoice::Jc : MaterialChoice::Epp; },
           [](const Options& o) { return std::string(to_string(o.material)); });
    choice("damage", {"none", "jc"},
           "workpiece failure: jc = Johnson-Cook damage D1-D5 (needs --material jc); failed material (D >= 1) keeps "
           "no deviatoric stress and no tension",
           "none", G_MAT,
           [](Options& o, const std::string& v) { o.damage = v == "jc" ? DamageChoice::Jc : DamageChoice::None; },
           [](const Options& o) { return std::string(to_string(o.damage)); });
    real("jc-a-mpa", &Options::jc_a_mpa, "MPa", "Johnson-Cook A, initial yield stress", "352", open_lo(0, 1e4), G_MAT,
         Use::Jc);
    real("jc-b-mpa", &Options::jc_b_mpa, "MPa", "Johnson-Cook B, hardening modulus", "440", closed(0, 1e4), G_MAT,
         Use::Jc);
    real("jc-n", &Options::jc_n, "-", "Johnson-Cook n, hardening exponent", "0.42", open_lo(0, 2), G_MAT, Use::Jc);
    real("jc-c", &Options::jc_c, "-", "Johnson-Cook C, strain-rate coefficient", "0.0083", closed(0, 1), G_MAT,
         Use::Jc);
    real("jc-m", &Options::jc_m, "-", "Johnson-Cook m, thermal-softening exponent, 0 = no softening", "1",
         closed(0, 10), G_MAT, Use::Jc);
    real("jc-epsdot0", &Options::jc_epsdot0, "1/s", "Johnson-Cook reference plastic strain rate", "1",
         open_lo(0, 1e9), G_MAT, Use::Jc);
    real("jc-tmelt-c", &Options::jc_tmelt_c, "degC", "Johnson-Cook melting temperature Tm", "520",
         open_lo(-273.15, 1e4), G_MAT, Use::Jc);
    real("jc-troom-c", &Options::jc_troom_c, "degC", "Johnson-Cook room temperature Tr, also the initial temperature",
         "25", open_lo(-273.15, 1e4), G_MAT, Use::Jc);
    real("cp", &Options::cp_j_kg_k, "J/(kg K)", "specific heat of the workpiece (adiabatic heating)", "875",
         open_lo(0, 1e5), G_MAT, Use::Jc);
    real("taylor-quinney", &Options::taylor_quinney, "-", "fraction of plastic work turned into heat", "0.9",
         closed(0, 1), G_MAT, Use::Jc);
    real("jc-d1", &Options::jc_d1, "-", "Johnson-Cook damage D1", "0.13", closed(-10, 10), G_MAT, Use::JcDamage);
    real("jc-d2", &Options::jc_d2, "-", "Johnson-Cook damage D2", "0.13", closed(-10, 10), G_MAT, Use::JcDamage);
    real("jc-d3", &Options::jc_d3, "-", "Johnson-Cook damage D3 (triaxiality exponent)", "-1.5", closed(-100, 100),
         G_MAT, Use::JcDamage);
    real("jc-d4", &Options::jc_d4, "-", "Johnson-Cook damage D4 (strain rate)", "0.011", closed(-10, 10), G_MAT,
         Use::JcDamage);
    real("jc-d5", &Options::jc_d5, "-", "Johnson-Cook damage D5 (temperature)", "0", closed(-10, 10), G_MAT,
         Use::JcDamage);

    {
      Spec s;
      s.name = "threads";
      s.kind = Kind::Integer;
      s.unit = "count";
      s.what = "worker threads";
      s.default_text = "all cores";
      s.group = G_RUN;
      s.range = closed(1, 256);
      s.set = [](Options& o, const Value& v) {
        o.threads = static_cast<int>(std::get<long long>(v));
        o.threads_given = true;
      };
      s.toml = [](const Options& o) { return std::to_string(o.threads); };
      t.push_back(std::move(s));
    }
    flag("quiet", &Options::quiet, "no progress output", G_RUN);
    real("checkpoint-every-ms", &Options::checkpoint_every_ms, "ms",
         "write the restart file <out stem>.restart every this much simulated time; 0 = only when "
         "interrupted (SIGINT/SIGTERM)", "0", closed(0, 100), G_RUN);
    cli_only("restart", Kind::Path, "path", "continue the run saved in this restart file (same scene, tool and "
             "solver options; --tool sph or fem); the output goes to a new --out", G_RUN);
    real("max-particles", &Options::max_particles, "count",
         "refuse runs whose estimated particle count exceeds this", "2e7", closed(1, 1e12), G_RUN);
    cli_only("config", Kind::Path, "path", "TOML file with options (key = option name without dashes); "
             "command-line values override it", G_RUN);
    cli_only("print-config", Kind::Flag, "flag", "print the resolved options as TOML and exit", G_RUN);
    cli_only("version", Kind::Flag, "flag", "print the version and exit", G_RUN);
    return t;
  }();
  return table;
}

const Spec* find_spec(const std::string& name) {
  for (const auto& s : specs())
    if (s.name == name) return &s;
  return nullptr;
}

std::string help_description(const Spec& s) {
  std::string d = s.what + " [" + s.unit + "]; default " + s.default_text;
  if (s.kind == Kind::Real || s.kind == Kind::Integer || s.kind == Kind::CfList)
    d += "; range " + range_text(s.range) + unit_suffix(s);
  return d;
}

std::string type_name(const Spec& s) {
  switch (s.kind) {
    case Kind::Real: return "X";
    case Kind::Integer: return "N";
    case Kind::Choice: {
      std::string c;
      for (std::size_t i = 0; i < s.choices.size(); ++i) c += (i ? "|" : "") + s.choices[i];
      return c;
    }
    case Kind::Flag: return "";
    case Kind::CfList: return "X[,X...]";
    case Kind::Path: return "PATH";
  }
  return "";
}

// ---------------------------------------------------------------------------------------------------------------
// Conversion + range checks. `label` names the source: "--feed-mm" or "config file 'a.toml' line 3: 'feed-mm'".
// ---------------------------------------------------------------------------------------------------------------

std::string expectation(const Spec& s) {
  switch (s.kind) {
    case Kind::Real: return "a finite number in " + range_text(s.range) + unit_suffix(s);
    case Kind::Integer: return "an integer in " + range_text(s.range);
    case Kind::CfList:
      return "a coefficient in " + range_text(s.range) + " or a comma list of them (e.g. 0,0.17)";
    case Kind::Choice: {
      std::string c;
      for (std::size_t i = 0; i < s.choices.size(); ++i) c += (i ? " or " : "") + s.choices[i];
      return "one of " + c;
    }
    case Kind::Flag: return "true or false";
    case Kind::Path: return "a non-empty path";
  }
  return "";
}

void require_range(const std::string& label, const Spec& s, double v, const std::string& got) {
  if (!in_range(v, s.range)) fail(label + " must be " + expectation(s) + "; got " + got);
}

double checked_real(const std::string& label, const Spec& s, const std::string& text) {
  const auto v = parse_real_text(trim(text));
  if (!v) fail(label + " expects " + expectation(s) + "; got '" + text + "'");
  require_range(label, s, *v, "'" + text + "'");
  return *v;
}

long long checked_integer(const std::string& label, const Spec& s, long long v, const std::string& got) {
  require_range(label, s, static_cast<double>(v), got);
  return v;
}

std::vector<double> checked_cf_text(const std::string& label, const Spec& s, const std::string& text) {
  std::vector<double> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    if (trim(item).empty()) fail(label + " expects " + expectation(s) + "; got '" + text + "' (empty entry)");
    out.push_back(checked_real(label, s, item));
  }
  if (out.empty()) fail(label + " expects " + expectation(s) + "; got an empty value");
  return out;
}

// Index of the first byte of `s` at or after `from` that does not start a well-formed UTF-8 sequence
// (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF), or npos when the rest is valid UTF-8.
std::size_t first_invalid_utf8(const std::string& s, std::size_t from = 0) {
  const auto b = [&s](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const auto cont = [&](std::size_t i, unsigned char lo = 0x80, unsigned char hi = 0xBF) {
    return i < s.size() && b(i) >= lo && b(i) <= hi;
  };
  for (std::size_t i = from; i < s.size();) {
    const unsigned char c = b(i);
    std::size_t len = 0;
    if (c < 0x80) len = 1;
    else if (c >= 0xC2 && c <= 0xDF) len = cont(i + 1) ? 2 : 0;
    else if (c == 0xE0) len = cont(i + 1, 0xA0) && cont(i + 2) ? 3 : 0;
    else if (c == 0xED) len = cont(i + 1, 0x80, 0x9F) && cont(i + 2) ? 3 : 0;
    else if (c >= 0xE1 && c <= 0xEF) len = cont(i + 1) && cont(i + 2) ? 3 : 0;
    else if (c == 0xF0) len = cont(i + 1, 0x90) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    else if (c >= 0xF1 && c <= 0xF3) len = cont(i + 1) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    else if (c == 0xF4) len = cont(i + 1, 0x80, 0x8F) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    if (len == 0) return i;
    i += len;
  }
  return std::string::npos;
}

// `s` made safe for a TOML comment (UTF-8, no control characters but TAB): every other byte is kept,
// those are written as the text \xNN.
std::string toml_comment_text(const std::string& s) {
  std::string out;
  const auto hex = [&out](unsigned char c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", c);
    out += buf;
  };
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t bad = first_invalid_utf8(s, i);
    const std::size_t end = bad == std::string::npos ? s.size() : bad;
    for (std::size_t k = i; k < end; ++k) {
      const auto c = static_cast<unsigned char>(s[k]);
      if ((c < 0x20 && c != '\t') || c == 0x7f) hex(c);
      else out += s[k];
    }
    if (bad == std::string::npos) break;
    hex(static_cast<unsigned char>(s[end]));
    i = end + 1;
  }
  return out;
}

Value from_text(const Spec& s, const std::string& text, const std::string& label) {
  switch (s.kind) {
    case Kind::Real: return checked_real(label, s, text);
    case Kind::Integer: {
      const auto v = parse_integer_text(trim(text));
      if (!v) fail(label + " expects " + expectation(s) + "; got '" + text + "'");
      return checked_integer(label, s, *v, "'" + text + "'");
    }
    case Kind::CfList: return checked_cf_text(label, s, text);
    case Kind::Choice:
      if (std::find(s.choices.begin(), s.choices.end(), text) == s.choices.end())
        fail(label + " must be " + expectation(s) + "; got '" + text + "'");
      return text;
    case Kind::Path:
      if (trim(text).empty()) fail(label + " must be " + expectation(s) + "; got an empty value");
      // The path is recorded in the output's provenance (command_line, config_toml), which is UTF-8 text.
      if (const std::size_t k = first_invalid_utf8(text); k != std::string::npos)
        fail(label + " must be valid UTF-8 text (it is recorded in the output's provenance); byte " +
             std::to_string(k + 1) + " of the value is not");
      return text;
    case Kind::Flag: return true;
  }
  return {};
}

std::string toml_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "an unsupported value";
  }
}

std::optional<double> toml_number(const toml::node& n) {
  if (n.is_integer()) return static_cast<double>(n.as_integer()->get());
  if (n.is_floating_point()) return n.as_floating_point()->get();
  return std::nullopt;
}

Value from_toml(const Spec& s, const toml::node& n, const std::string& label) {
  const auto wrong = [&]() -> Value { fail(label + " must be " + expectation(s) + "; got " + toml_type_name(n)); };
  switch (s.kind) {
    case Kind::Real: {
      const auto v = toml_number(n);
      if (!v) return wrong();
      require_range(label, s, *v, num(*v));
      return *v;
    }
    case Kind::Integer: {
      if (!n.is_integer()) {
        if (n.is_floating_point())
          fail(label + " must be " + expectation(s) + "; got the float " + num(n.as_floating_point()->get()));
        return wrong();
      }
      const long long v = n.as_integer()->get();
      return checked_integer(label, s, v, std::to_string(v));
    }
    case Kind::CfList: {
      if (n.is_string()) return checked_cf_text(label, s, n.as_string()->get());
      if (const auto v = toml_number(n)) {
        require_range(label, s, *v, num(*v));
        return std::vector<double>{*v};
      }
      if (!n.is_array()) return wrong();
      std::vector<double> out;
      for (const auto& e : *n.as_array()) {
        const auto v = toml_number(e);
        if (!v) fail(label + " must be " + expectation(s) + "; the array holds " + toml_type_name(e));
        require_range(label, s, *v, num(*v));
        out.push_back(*v);
      }
      if (out.empty()) fail(label + " must be " + expectation(s) + "; got an empty array");
      return out;
    }
    case Kind::Choice:
      if (!n.is_string()) return wrong();
      return from_text(s, n.as_string()->get(), label);
    case Kind::Path:
      if (!n.is_string()) return wrong();
      return from_text(s, n.as_string()->get(), label);
    case Kind::Flag:
      if (!n.is_boolean()) return wrong();
      return n.as_boolean()->get();
  }
  return {};
}

// ---------------------------------------------------------------------------------------------------------------
// Config file
// ---------------------------------------------------------------------------------------------------------------

struct Given {
  Value value;
  bool from_cli = false;
  std::string where;  // "--feed-mm" or "config file 'x' line 3"
};

std::string config_label(const std::string& path, std::size_t line, const std::string& key) {
  return "config file '" + path + "' line " + std::to_string(line) + ": '" + key + "'";
}

void read_config(const std::string& path, std::map<std::string, Given>& given) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail("--config: '" + path + "' is a directory, not a TOML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("--config: cannot read config file '" + path + "' (" + std::strerror(errno) + ")");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();

  toml::table tbl;
  try {
    tbl = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto line = e.source().begin.line;
    // Name the key written on the offending line, when there is one.
    std::string key;
    {
      std::istringstream lines(text);
      std::string l;
      for (std::size_t i = 1; std::getline(lines, l); ++i)
        if (i == line) {
          const auto eq = l.find('=');
          if (eq != std::string::npos) key = trim(l.substr(0, eq));
          break;
        }
    }
    fail("config file '" + path + "' line " + std::to_string(line) + ", column " +
         std::to_string(e.source().begin.column) + (key.empty() ? "" : " (key '" + key + "')") +
         ": malformed TOML: " + std::string(e.description()));
  }

  for (auto&& [k, node] : tbl) {
    const std::string key(k.str());
    const auto line = k.source().begin.line;
    const Spec* s = find_spec(key);
    if (!s) {
      std::string msg = "config file '" + path + "' line " + std::to_string(line) + ": unknown key '" + key + "'";
      const Spec* best = nullptr;
      std::size_t best_d = 3;
      for (const auto& c : specs())
        if (c.use != Use::CliOnly) {
          const auto d = edit_distance(key, c.name);
          if (d < best_d) best_d = d, best = &c;
        }
      if (best) msg += " (did you mean '" + best->name + "'?)";
      fail(msg + "; keys are the option names without dashes, see --help");
    }
    if (s->use == Use::CliOnly)
      fail("config file '" + path + "' line " + std::to_string(line) + ": '" + key +
           "' can only be given on the command line");
    const std::string label = config_label(path, line, key);
    given[key] = Given{from_toml(*s, node, label), false, "config file '" + path + "' line " + std::to_string(line)};
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Cross-field checks (need only the options)
// ---------------------------------------------------------------------------------------------------------------

double simulated_time_ms(const Options& o) {
  if (std::isfinite(o.t_end_ms)) return o.t_end_ms;
  return rotational_engagement_ms(o);
}

void check_geometry(const Options& o, std::vector<std::string>& warnings) {
  const double wedge = 90.0 - o.rake_deg - o.clearance_deg;
  if (wedge <= 5.0)
    fail("--rake-deg " + num(o.rake_deg) + " and --clearance-deg " + num(o.clearance_deg) +
         " leave a tool wedge angle 90 - rake - clearance = " + num(wedge) + " deg; it must exceed 5 deg");

  const bool ortho = o.scene == Scene::Orthogonal;
  const double depth_mm = ortho ? o.feed_mm : o.radial_depth_mm;
  const std::string depth_name = ortho ? "--feed-mm" : "--radial-depth-mm";
  const double edge_mm = o.edge_radius_um * 1e-3;
  if (edge_mm >= depth_mm)
    fail("--edge-radius-um " + num(o.edge_radius_um) + " (" + num(edge_mm) + " mm) must be smaller than " +
         depth_name + " " + num(depth_mm));
  const double dx = o.dx_mm(), h = o.h_mm();
  // Whatever else contact::ToolProfile cannot build (e.g. an edge radius whose tangent length
  // r / tan(wedge / 2) exceeds a face) is refused here, naming the option.
  try {
    const cc::contact::ToolProfile prof(tool_profile_params(o));
    (void)prof;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::string opt = what.find("edge_radius") != std::string::npos     ? "--edge-radius-um " + num(o.edge_radius_um)
                            : what.find("rake_deg/") != std::string::npos     ? "--rake-deg " + num(o.rake_deg) +
                                                                                " and --clearance-deg " + num(o.clearance_deg)
                            : what.find("clearance_deg") != std::string::npos ? "--clearance-deg " + num(o.clearance_deg)
                            : what.find("rake_deg") != std::string::npos      ? "--rake-deg " + num(o.rake_deg)
                                                                              : "--rake-deg, --clearance-deg, --edge-radius-um";
    fail(opt + ": the tool profile cannot be built (" + what + ")");
  }
  if (edge_mm > 0 && edge_mm < dx)
    warnings.push_back("--edge-radius-um " + num(o.edge_radius_um) + " is smaller than the particle spacing dx = " +
                       approx(dx * 1e3) + " um; raise --resolution to resolve the edge");

  const double t_ms = simulated_time_ms(o);
  if (o.ramp_us >= t_ms * 1e3)
    fail("--ramp-us " + num(o.ramp_us) + " must be shorter than the simulated time (" +
         (std::isfinite(o.t_end_ms) ? "--t-end-ms " + num(o.t_end_ms) : std::string("the engagement")) + " = " +
         approx(t_ms * 1e3) + " us)");

  if (ortho) {
    if (o.feed_mm >= o.height_mm)
      fail("--feed-mm " + num(o.feed_mm) + " must be smaller than --height-mm " + num(o.height_mm) +
           " (the uncut chip must lie inside the workpiece)");
    // Material below the cut line: at least 4 particle layers and 2 smoothing lengths.
    const double below = o.height_mm - o.feed_mm;
    // (with --support right-bottom the 3 fixed bottom rows count: they are particles of the sums too)
    const double need_below = std::max(4.0 * dx, 2.0 * h);
    if (below < need_below - 1e-9 * dx)
      fail("--height-mm " + num(o.height_mm) + " leaves " + approx(below) + " mm of material below the cut at --feed-mm " +
           num(o.feed_mm) + "; at least max(4 dx, 2 h) = " + approx(need_below) + " mm is needed (dx = " +
           approx(dx * 1e3) + " um)");
    // The tool tip starts one dx left of the workpiece and, after the start ramp, moves at v: it travels
    // v (t - ramp/2). It must stay 3 h clear of the 3 fixed particle columns at the right end.
    const double v_m_s = o.speed_m_min / 60.0;
    const double travel_mm = v_m_s * std::max(0.0, t_ms - 0.5 * o.ramp_us * 1e-3);  // [m/s] x [ms] = [mm]
    const double tip_end_mm = travel_mm - dx - edge_mm;
    const double fixed_start_mm = (std::round(o.length_mm / dx) - 3.0) * dx;
    if (tip_end_mm > fixed_start_mm - 3.0 * h) {
      const double need_mm = tip_end_mm + 3.0 * h + 4.0 * dx;
      fail("--length-mm " + num(o.length_mm) + " is too short for the cut: the tool travels " + approx(travel_mm) +
           " mm in --t-end-ms " + num(t_ms) + " at --speed-m-min " + num(o.speed_m_min) +
           " and must stay 3 smoothing lengths clear of the fixed right boundary; use --length-mm >= " +
           approx(need_mm) + " or a shorter --t-end-ms");
    }
  } else {
    if (o.tool_radius_mm <= 2.0 * o.radial_depth_mm)
      fail("--tool-radius-mm " + num(o.tool_radius_mm) + " must exceed twice --radial-depth-mm " +
           num(o.radial_depth_mm) + " (the tip circle must dip in and leave the workpiece again)");
  }
}

std::uint64_t mem_available_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb) {
    std::getline(in, unit);
    if (key == "MemAvailable:") return kb * 1024ull;
  }
  return 0;  // unknown: no memory check
}

void check_size(Options& o) {
  const double n = estimate_particles(o);
  const double bytes = n * kBytesPerParticle;
  o.estimated_particles = n;
  o.estimated_memory_bytes = bytes;
  const auto gib = [](double b) { return approx(b / (1024.0 * 1024.0 * 1024.0), 3) + " GiB"; };
  if (n > o.max_particles)
    fail("the run would need about " + approx(n, 3) + " particles (about " + gib(bytes) +
         " at ~1 KiB per particle, dx = " + approx(o.dx_mm() * 1e3) + " um); the limit is --max-particles " +
         approx(o.max_particles, 3) + ". Lower --resolution (now " + std::to_string(o.resolution) +
         ") or the workpiece size, or raise --max-particles");
  const std::uint64_t avail = mem_available_bytes();
  if (avail > 0 && bytes > static_cast<double>(avail))
    fail("the run would need about " + gib(bytes) + " of memory for " + approx(n, 3) +
         " particles, but only " + gib(static_cast<double>(avail)) +
         " is available (MemAvailable in /proc/meminfo). Lower --resolution (now " + std::to_string(o.resolution) +
         ") or the workpiece size");
}

void check_outputs(const Options& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (o.tool == ToolChoice::All) {
    if (fs::path(o.out_path).extension() == ".h5")
      fail("--out '" + o.out_path + "': with --tool all, --out names a directory (one .h5 file per run), "
           "not a file");
    if (fs::exists(o.out_path, ec) && !fs::is_directory(o.out_path, ec))
      fail("--out '" + o.out_path + "' exists and is not a directory; with --tool all, --out names a directory");
  }
  for (const auto& run : planned_runs(o)) {
    if (fs::is_directory(run.out_path, ec))
      fail("--out '" + run.out_path + "' is a directory; with --tool " + to_string(o.tool) +
           " --out names the HDF5 file");
    if (fs::exists(run.out_path, ec) && !o.overwrite)
      fail("output file '" + run.out_path + "' exists; give --overwrite to replace it or choose another --out");
  }
}

std::string join_command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i] ? argv[i] : "";
    const bool plain = !a.empty() && a.find_first_of(" \t\n'\"\\$`*?;&|<>()[]{}") == std::string::npos;
    if (!plain) {
      std::string q = "'";
      for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
      a = q + "'";
    }
    out += (i ? " " : "") + a;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// The parser proper
// ---------------------------------------------------------------------------------------------------------------

ParseResult parse_impl(int argc, const char* const* argv) {
  ParseResult result;
  CLI::App app{"cutcompare " CUTCOMPARE_VERSION
               " - 2D plane-strain SPH metal cutting: SPH.NO.F particle tool versus FE tool with Coulomb friction "
               "(orthogonal and rotational scenes)",
               "cutcompare"};
  app.set_help_flag("-h,--help", "print this help and exit [flag]");
  app.get_formatter()->column_width(42);
  app.footer(
      "Every option can also be set in the --config TOML file under its name without dashes, e.g.\n"
      "  resolution = 12\n  t-end-ms = 0.1\n  cf = [0, 0.17]\n"
      "Command-line values override the file. Options of the other scene or of an unused tool are an error on\n"
      "the command line and ignored (with a warning) in a config file.\n"
      "Output: --tool sph|fem write one HDF5 file; --tool all writes <dir>/<scene>_sph.h5 and\n"
      "<dir>/<scene>_fem_cf<CF>.h5 for each CF. Existing files need --overwrite.\n"
      "Exit codes: 0 success, 2 bad input (nothing was simulated).");

  std::map<std::string, std::string> raw;   // stable addresses for CLI11's bindings
  std::map<std::string, bool> flags;
  std::map<std::string, CLI::Option*> cli;
  for (const auto& s : specs()) {
    CLI::Option* opt = nullptr;
    if (s.kind == Kind::Flag) {
      flags[s.name] = false;
      opt = app.add_flag("--" + s.name, flags[s.name], help_description(s));
    } else {
      opt = app.add_option("--" + s.name, raw[s.name], help_description(s));
      opt->type_name(type_name(s));
    }
    opt->group(s.group);
    cli[s.name] = opt;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    result.action = ParseResult::Action::Exit;
    result.exit_code = 0;
    result.message = app.help();
    return result;
  } catch (const CLI::CallForAllHelp&) {
    result.action = ParseResult::Action::Exit;
    result.exit_code = 0;
    result.message = app.help("", CLI::AppFormatMode::All);
    return result;
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
      what = "unknown option or stray argument: " + what;
    } else if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && what.find("At Most 1") != std::string::npos) {
      what = what.substr(0, what.find(':')) + " is given more than once; give each option once";
    }
    fail("command line: " + what + " (run with --help for the list of options)");
  }

  if (flags["version"]) {
    result.action = ParseResult::Action::Exit;
    result.exit_code = 0;
    result.message = "cutcompare " CUTCOMPARE_VERSION "\n";
    return result;
  }

  // Collect the given values: config first, then the command line on top.
  std::map<std::string, Given> given;
  Options o;
  if (cli["config"]->count() > 0) {
    o.config_path = raw["config"];
    if (trim(o.config_path).empty()) fail("--config must be a path to a TOML file; got an empty value");
    read_config(o.config_path, given);
  }
  if (cli["restart"]->count() > 0) {
    o.restart_path = raw["restart"];
    if (trim(o.restart_path).empty()) fail("--restart must be a path to a restart file; got an empty value");
  }
  for (const auto& s : specs()) {
    if (s.use == Use::CliOnly || cli[s.name]->count() == 0) continue;
    const std::string label = "--" + s.name;
    Value v = s.kind == Kind::Flag ? Value{flags[s.name]} : from_text(s, raw[s.name], label);
    given[s.name] = Given{std::move(v), true, label};
  }

  // Scene and tool first: they decide which of the other values apply.
  for (const char* key : {"scene", "tool", "material", "damage"})
    if (auto it = given.find(key); it != given.end()) find_spec(key)->set(o, it->second.value);

  for (const auto& s : specs()) {
    auto it = given.find(s.name);
    if (it == given.end()) continue;
    const Given& g = it->second;
    std::string unused;
    if (s.use == Use::Orthogonal && o.scene != Scene::Orthogonal)
      unused = "applies only to --scene orthogonal (the scene is rotational)";
    else if (s.use == Use::Rotational && o.scene != Scene::Rotational)
      unused = "applies only to --scene rotational (the scene is orthogonal)";
    else if (s.use == Use::FeTool && o.tool == ToolChoice::Sph && s.name == "cf")
      unused = "sets the Coulomb friction coefficient of the FE tool; it cannot be combined with --tool sph "
               "(the SPH.NO.F tool has no friction coefficient; use --tool fem or --tool all)";
    else if (s.use == Use::FeTool && o.tool == ToolChoice::Sph)
      unused = "applies only to the FE tool (--tool fem or --tool all); the SPH.NO.F tool has no contact "
               "penalty and no proximity query";
    else if (s.use == Use::SphTool && o.tool == ToolChoice::Fem)
      unused = "applies only to the SPH.NO.F tool (--tool sph or all; the tool is fem)";
    else if (s.use == Use::Jc && o.material != MaterialChoice::Jc)
      unused = "applies only to --material jc (the material is epp)";
    else if (s.use == Use::JcDamage && o.damage != DamageChoice::Jc)
      unused = "applies only to --damage jc (damage is none)";
    if (!unused.empty()) {
      if (g.from_cli) fail("--" + s.name + " " + unused);
      result.warnings.push_back(g.where + ": '" + s.name + "' ignored: it " + unused);
      continue;
    }
    s.set(o, g.value);
    o.explicit_options.push_back(s.name);
  }

  if (o.damage == DamageChoice::Jc && o.material != MaterialChoice::Jc)
    fail(given.at("damage").where + ": --damage jc requires --material jc (Johnson-Cook damage uses the JC "
         "strain rate and temperature)");
  if (o.material == MaterialChoice::Jc && !(o.jc_tmelt_c > o.jc_troom_c))
    fail("--jc-tmelt-c " + num(o.jc_tmelt_c) + " must exceed --jc-troom-c " + num(o.jc_troom_c));

  // Scene- and tool-dependent defaults.
  if (o.scene == Scene::Orthogonal && !o.length_given) o.length_mm = default_length_mm(o);
  if (o.scene == Scene::Rotational) {
    if (!o.width_given) o.width_mm = 0.1;
    if (!o.t_end_given) o.t_end_ms = std::numeric_limits<double>::quiet_NaN();
  }
  if (o.tool == ToolChoice::Sph) {
    o.cf_list.clear();
  } else if (!o.cf_given) {
    o.cf_list = o.tool == ToolChoice::Fem ? std::vector<double>{0.17} : std::vector<double>{0.0, 0.17};
  } else {
    const std::string& where = given.at("cf").where;
    if (o.tool == ToolChoice::Fem && o.cf_list.size() != 1)
      fail(where + ": --cf takes one coefficient in [0, 2] with --tool fem; got " +
           std::to_string(o.cf_list.size()) + " (use --tool all for a list)");
    for (std::size_t i = 0; i < o.cf_list.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (format_cf(o.cf_list[i]) == format_cf(o.cf_list[j]))
          fail(where + ": --cf lists " + format_cf(o.cf_list[i]) + " twice");
  }
  const unsigned hw_threads = std::thread::hardware_concurrency();  // 0 when unknown
  if (!o.threads_given) o.threads = static_cast<int>(std::clamp(hw_threads == 0 ? 1u : hw_threads, 1u, 256u));
  if (hw_threads > 0 && static_cast<unsigned>(o.threads) > hw_threads)
    result.warnings.push_back("--threads " + std::to_string(o.threads) + " exceeds the " +
                              std::to_string(hw_threads) + " hardware threads of this machine: the threads then "
                              "share cores and every step waits for the ones the system has set aside, so the run "
                              "is much slower (the results are the same)");
  if (!o.out_given) {
    switch (o.tool) {
      case ToolChoice::Sph: o.out_path = std::string("runs/") + to_string(o.scene) + "_sph.h5"; break;
      case ToolChoice::Fem:
        o.out_path = std::string("runs/") + to_string(o.scene) + "_fem_cf" + format_cf(o.cf_list.front()) + ".h5";
        break;
      case ToolChoice::All: o.out_path = "runs"; break;
    }
  }
  o.command_line = join_command_line(argc, argv);

  check_geometry(o, result.warnings);
  check_size(o);
  if (!o.restart_path.empty()) {
    if (o.tool == ToolChoice::All)
      fail("--restart continues one run: give --tool sph or --tool fem --cf <CF> as in the run that wrote '" +
           o.restart_path + "'");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(o.restart_path, ec))
      fail("--restart '" + o.restart_path + "': no such file (or not a regular file)");
  }
  if (!flags["print-config"]) check_outputs(o);

  result.options = std::move(o);
  if (flags["print-config"]) {
    result.action = ParseResult::Action::Exit;
    result.exit_code = 0;
    result.message = options_to_toml(result.options);
  }
  return result;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Public functions
// ---------------------------------------------------------------------------------------------------------------

ParseResult parse_options(int argc, const char* const* argv) {
  try {
    return parse_impl(argc, argv);
  } catch (const std::exception& e) {
    ParseResult r;
    r.action = ParseResult::Action::Exit;
    r.exit_code = kExitBadInput;
    r.message = std::string("cutcompare: error: ") + e.what() + "\n";
    return r;
  }
}

std::string format_cf(double cf) {
  std::ostringstream s;
  s.precision(6);
  s << cf;
  return s.str();
}

std::vector<PlannedRun> planned_runs(const Options& o) {
  std::vector<PlannedRun> runs;
  const std::string scene = to_string(o.scene);
  if (o.tool == ToolChoice::Sph) {
    runs.push_back({ToolChoice::Sph, 0.0, o.out_path});
  } else if (o.tool == ToolChoice::Fem) {
    runs.push_back({ToolChoice::Fem, o.cf_list.empty() ? 0.17 : o.cf_list.front(), o.out_path});
  } else {
    const std::filesystem::path dir(o.out_path);
    runs.push_back({ToolChoice::Sph, 0.0, (dir / (scene + "_sph.h5")).string()});
    for (double cf : o.cf_list)
      runs.push_back({ToolChoice::Fem, cf, (dir / (scene + "_fem_cf" + format_cf(cf) + ".h5")).string()});
  }
  return runs;
}

double default_length_mm(const Options& o) {
  const double dx = o.dx_mm(), h = o.h_mm();
  const double travel_mm = o.speed_m_min / 60.0 * std::max(0.0, o.t_end_ms - 0.5 * o.ramp_us * 1e-3);
  const double need = travel_mm - dx + 2.5 * o.feed_mm + 3.0 * h + 3.0 * dx;
  return std::max(0.1, std::ceil(need / 0.1 - 1e-9) * 0.1);
}

double rotational_engagement_ms(const Options& o) {
  const double R = o.tool_radius_mm, a = o.radial_depth_mm;
  if (!(R > a) || !(o.tip_speed_m_s > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double arc_mm = R * 2.0 * std::acos((R - a) / R);
  return arc_mm / o.tip_speed_m_s;  // mm / (m/s) = ms
}

double estimate_particles(const Options& o) {
  const double dx = o.dx_mm();
  const double tool = std::pow(3.0 * o.resolution + 3.0, 2);
  if (o.scene == Scene::Orthogonal)
    return (o.length_mm / dx + 6.0) * (o.height_mm / dx + 3.0) + tool;
  const double R = o.tool_radius_mm, a = o.radial_depth_mm;
  const double chord_mm = 2.0 * std::sqrt(std::max(0.0, 2.0 * R * a - a * a));
  return ((chord_mm + 4.0 * a) / dx + 6.0) * (2.0 * a / dx + 3.0) + tool;
}

std::string options_to_toml(const Options& o) {
  std::ostringstream out;
  out << "# cutcompare " CUTCOMPARE_VERSION " options; read back with --config FILE\n";
  // Comments carry the arguments as typed; control characters and non-UTF-8 bytes are escaped (TOML rule).
  if (!o.command_line.empty()) out << "# command line: " << toml_comment_text(o.command_line) << "\n";
  if (!o.config_path.empty()) out << "# config file: " << toml_comment_text(o.config_path) << "\n";
  std::string group;
  for (const auto& s : specs()) {
    if (!s.toml) continue;
    if (s.group != group) {
      group = s.group;
      out << "\n# " << group << "\n";
    }
    std::string note;
    if (s.use == Use::Orthogonal && o.scene != Scene::Orthogonal) note = "not used by scene rotational";
    if (s.use == Use::Rotational && o.scene != Scene::Rotational) note = "not used by scene orthogonal";
    if (s.use == Use::FeTool && o.tool == ToolChoice::Sph) note = "not used by tool sph";
    if (s.use == Use::SphTool && o.tool == ToolChoice::Fem) note = "not used by tool fem";
    if (s.use == Use::Jc && o.material != MaterialChoice::Jc) note = "not used by material epp";
    if (s.use == Use::JcDamage && o.damage != DamageChoice::Jc) note = "not used by damage none";
    if (s.name == "t-end-ms" && !std::isfinite(o.t_end_ms)) {
      const double e = rotational_engagement_ms(o);
      out << "# t-end-ms unset: the whole engagement (about " << approx(e) << " ms)\n";
      continue;
    }
    if (s.name == "cf" && o.tool == ToolChoice::Sph) {
      out << "# cf: " << note << "\n";
      continue;
    }
    const std::string line = s.name + " = " + s.toml(o);
    if (note.empty())
      out << line << "\n";
    else
      out << "# " << line << "  (" << note << ")\n";
  }
  out << "\n# estimate: " << approx(o.estimated_particles, 3) << " particles, "
      << approx(o.estimated_memory_bytes / (1024.0 * 1024.0), 3) << " MiB\n";
  return out.str();
}

}  // namespace cc::drivers
