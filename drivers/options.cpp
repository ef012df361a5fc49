// Command-line and TOML options of the cutcompare driver (see options.hpp for the rules users see).
//
// Flow of parse_options():
//   CLI11 collects the raw command-line text of every option (no numeric conversion in CLI11, so every value
//   goes through the same checks) -> the config file, if any, is read with toml++ -> each value, from either
//   source, is converted and range-checked with a label naming where it came from -> command-line values
//   override config values (a value the chosen scene or tool model does not read is refused or ignored:
//   option_table.hpp unused_by) -> scene/tool defaults -> cross-field checks (the scene's geometry rules,
//   check_scene in scene.hpp; size guard, restart, output files). Any failure throws (OptionError here,
//   std::invalid_argument from a scene check), caught once at the top and turned into exit code 2.
#include "drivers/options.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <CLI/CLI.hpp>
#include <toml++/toml.h>

#include "cutcompare_version.hpp"
#include "drivers/cli_help.hpp"
#include "drivers/option_table.hpp"
#include "drivers/run_directory.hpp"
#include "drivers/scene.hpp"
#include "drivers/text.hpp"

namespace cc::drivers {

const char* to_string(Support s) { return s == Support::Right ? "right" : "right-bottom"; }
const char* to_string(Sides s) { return s == Sides::Free ? "free" : "periodic"; }
const char* to_string(cc::sph::ToolWallState s) {
  return s == cc::sph::ToolWallState::Evolved ? "evolved" : "extrapolated";
}

double Options::dx_mm() const { return scene_model(scene).depth_mm(*this) / static_cast<double>(resolution); }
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

// ---------------------------------------------------------------------------------------------------------------
// Conversion + range checks. `label` names the source: "--feed-mm" or "config file 'a.toml' line 3: 'feed-mm'".
// ---------------------------------------------------------------------------------------------------------------

std::string expectation(const OptionSpec& s) {
  switch (s.kind) {
    case OptionKind::Real: return "a finite number in " + range_text(s.range) + unit_suffix(s);
    case OptionKind::Integer: return "an integer in " + range_text(s.range);
    case OptionKind::CfList:
      return "a coefficient in " + range_text(s.range) + " or a comma list of them (e.g. 0,0.17)";
    case OptionKind::Choice: {
      std::string c;
      for (std::size_t i = 0; i < s.choices.size(); ++i) c += (i ? " or " : "") + s.choices[i];
      return "one of " + c;
    }
    case OptionKind::Flag: return "true or false";
    case OptionKind::Path: return "a non-empty path";
  }
  return "";
}

void require_range(const std::string& label, const OptionSpec& s, double v, const std::string& got) {
  if (!in_range(v, s.range)) fail(label + " must be " + expectation(s) + "; got " + got);
}

double checked_real(const std::string& label, const OptionSpec& s, const std::string& text) {
  const auto v = parse_real_text(trim(text));
  if (!v) fail(label + " expects " + expectation(s) + "; got '" + text + "'");
  require_range(label, s, *v, "'" + text + "'");
  return *v;
}

long long checked_integer(const std::string& label, const OptionSpec& s, long long v, const std::string& got) {
  require_range(label, s, static_cast<double>(v), got);
  return v;
}

std::vector<double> checked_cf_text(const std::string& label, const OptionSpec& s, const std::string& text) {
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

OptionValue from_text(const OptionSpec& s, const std::string& text, const std::string& label) {
  switch (s.kind) {
    case OptionKind::Real: return checked_real(label, s, text);
    case OptionKind::Integer: {
      const auto v = parse_integer_text(trim(text));
      if (!v) fail(label + " expects " + expectation(s) + "; got '" + text + "'");
      return checked_integer(label, s, *v, "'" + text + "'");
    }
    case OptionKind::CfList: return checked_cf_text(label, s, text);
    case OptionKind::Choice:
      if (std::find(s.choices.begin(), s.choices.end(), text) == s.choices.end())
        fail(label + " must be " + expectation(s) + "; got '" + text + "'");
      return text;
    case OptionKind::Path:
      if (trim(text).empty()) fail(label + " must be " + expectation(s) + "; got an empty value");
      // The path is recorded in the output's provenance (command_line, config_toml), which is UTF-8 text.
      if (const std::size_t k = first_invalid_utf8(text); k != std::string::npos)
        fail(label + " must be valid UTF-8 text (it is recorded in the output's provenance); byte " +
             std::to_string(k + 1) + " of the value is not");
      return text;
    case OptionKind::Flag: return true;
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

OptionValue from_toml(const OptionSpec& s, const toml::node& n, const std::string& label) {
  const auto wrong = [&]() -> OptionValue { fail(label + " must be " + expectation(s) + "; got " + toml_type_name(n)); };
  switch (s.kind) {
    case OptionKind::Real: {
      const auto v = toml_number(n);
      if (!v) return wrong();
      require_range(label, s, *v, num(*v));
      return *v;
    }
    case OptionKind::Integer: {
      if (!n.is_integer()) {
        if (n.is_floating_point())
          fail(label + " must be " + expectation(s) + "; got the float " + num(n.as_floating_point()->get()));
        return wrong();
      }
      const long long v = n.as_integer()->get();
      return checked_integer(label, s, v, std::to_string(v));
    }
    case OptionKind::CfList: {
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
    case OptionKind::Choice:
      if (!n.is_string()) return wrong();
      return from_text(s, n.as_string()->get(), label);
    case OptionKind::Path:
      if (!n.is_string()) return wrong();
      return from_text(s, n.as_string()->get(), label);
    case OptionKind::Flag:
      if (!n.is_boolean()) return wrong();
      return n.as_boolean()->get();
  }
  return {};
}

// ---------------------------------------------------------------------------------------------------------------
// Config file
// ---------------------------------------------------------------------------------------------------------------

struct Given {
  OptionValue value;
  bool from_cli = false;
  std::string where;  // "--feed-mm" or "config file 'x' line 3"
};

std::string config_label(const std::string& path, std::size_t line, const std::string& key) {
  return "config file '" + path + "' line " + std::to_string(line) + ": '" + key + "'";
}

void read_config(const std::string& path, const std::vector<OptionSpec>& table, std::map<std::string, Given>& given) {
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
    const OptionSpec* s = find_option(table, key);
    if (!s) {
      std::string msg = "config file '" + path + "' line " + std::to_string(line) + ": unknown key '" + key + "'";
      const OptionSpec* best = nullptr;
      std::size_t best_d = 3;
      for (const auto& c : table)
        if (c.use != OptionUse::CliOnly) {
          const auto d = edit_distance(key, c.name);
          if (d < best_d) best_d = d, best = &c;
        }
      if (best) msg += " (did you mean '" + best->name + "'?)";
      fail(msg + "; keys are the option names without dashes, see --help");
    }
    if (s->use == OptionUse::CliOnly)
      fail("config file '" + path + "' line " + std::to_string(line) + ": '" + key +
           "' can only be given on the command line");
    const std::string label = config_label(path, line, key);
    given[key] = Given{from_toml(*s, node, label), false, "config file '" + path + "' line " + std::to_string(line)};
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Cross-field checks (need only the options)
// ---------------------------------------------------------------------------------------------------------------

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
  if (o.tool == "all") {
    if (fs::path(o.out_path).extension() == ".h5")
      fail("--out '" + o.out_path + "': with --tool all, --out names a directory (one .h5 file per run), "
           "not a file");
    if (fs::exists(o.out_path, ec) && !fs::is_directory(o.out_path, ec))
      fail("--out '" + o.out_path + "' exists and is not a directory; with --tool all, --out names a directory");
  }
  for (const auto& run : planned_runs(o)) {
    if (fs::is_directory(run.out_path, ec))
      fail("--out '" + run.out_path + "' is a directory; with --tool " + o.tool +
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

// The raw command-line text of every option as CLI11 collected it (stable addresses for its bindings).
struct CliValues {
  std::map<std::string, std::string> raw;
  std::map<std::string, bool> flags;
  std::map<std::string, CLI::Option*> option;
  bool given(const std::string& name) { return option.at(name)->count() > 0; }
};

void configure_cli(CLI::App& app, const std::vector<OptionSpec>& table, CliValues& cli) {
  app.set_help_flag("-h,--help", "print this help and exit [flag]");
  for (const auto& s : table) {
    CLI::Option* opt = nullptr;
    if (s.kind == OptionKind::Flag) {
      cli.flags[s.name] = false;
      opt = app.add_flag("--" + s.name, cli.flags[s.name], option_description(s));
    } else {
      opt = app.add_option("--" + s.name, cli.raw[s.name], option_description(s));
      opt->type_name(option_value_name(s));
    }
    opt->group(s.group);
    cli.option[s.name] = opt;
  }
}

ParseResult exit_with(int code, std::string message) {
  ParseResult r;
  r.action = ParseResult::Action::Exit;
  r.exit_code = code;
  r.message = std::move(message);
  return r;
}

// Runs CLI11 on argv; returns the help text (cli_help.hpp, wrapped to the terminal) as an exit, throws OptionError for a parse error.
std::optional<ParseResult> run_cli(CLI::App& app, const std::vector<OptionSpec>& table, int argc,
                                   const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    return exit_with(0, help_text(table, terminal_width()));
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
      what = "unknown option or stray argument: " + what;
    } else if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && what.find("At Most 1") != std::string::npos) {
      what = what.substr(0, what.find(':')) + " is given more than once; give each option once";
    }
    fail("command line: " + what + " (run with --help for the list of options)");
  }
  return std::nullopt;
}

// The given values: the config file first, then the command line on top. Sets the paths of
// --config and --restart in `o`.
std::map<std::string, Given> collect_given(const std::vector<OptionSpec>& table, CliValues& cli, Options& o) {
  std::map<std::string, Given> given;
  if (cli.given("config")) {
    o.config_path = cli.raw["config"];
    if (trim(o.config_path).empty()) fail("--config must be a path to a TOML file; got an empty value");
    read_config(o.config_path, table, given);
  }
  if (cli.given("restart")) {
    o.restart_path = cli.raw["restart"];
    if (trim(o.restart_path).empty()) fail("--restart must be a path to a restart file; got an empty value");
  }
  for (const auto& s : table) {
    if (s.use == OptionUse::CliOnly || !cli.given(s.name)) continue;
    const std::string label = "--" + s.name;
    OptionValue v = s.kind == OptionKind::Flag ? OptionValue{cli.flags[s.name]} : from_text(s, cli.raw[s.name], label);
    given[s.name] = Given{std::move(v), true, label};
  }
  return given;
}

// Sets every given value the run uses; one it does not use is an error on the command line and a
// warning from a config file.
void apply_given(const std::vector<OptionSpec>& table, const std::map<std::string, Given>& given, Options& o,
                 std::vector<std::string>& warnings) {
  // Scene and tool first: they decide which of the other values apply.
  for (const char* key : {"scene", "tool", "material", "damage", "thermal", "dimension"})
    if (auto it = given.find(key); it != given.end()) find_option(table, key)->set(o, it->second.value);
  // --thermal's default follows the material: Johnson-Cook heats (its flow stress softens with T), EPP does not
  const bool jc = o.material == cc::sph::MaterialModel::JohnsonCook;
  if (given.find("thermal") == given.end()) o.thermal = jc ? cc::sph::ThermalMode::Adiabatic : cc::sph::ThermalMode::Off;
  if (jc && o.thermal == cc::sph::ThermalMode::Off)
    fail(given.at("thermal").where + ": --thermal off cannot be combined with --material jc (the Johnson-Cook flow "
         "stress softens with the temperature, which needs --thermal adiabatic or conduction)");
  for (const auto& s : table) {
    auto it = given.find(s.name);
    if (it == given.end()) continue;
    const Given& g = it->second;
    const std::string unused = unused_by(s, o).reason;
    if (!unused.empty()) {
      if (g.from_cli) fail("--" + s.name + " " + unused);
      warnings.push_back(g.where + ": '" + s.name + "' ignored: it " + unused);
      continue;
    }
    s.set(o, g.value);
    o.explicit_options.push_back(s.name);
  }
  if (o.damage == cc::sph::DamageModel::JohnsonCook && o.material != cc::sph::MaterialModel::JohnsonCook)
    fail(given.at("damage").where + ": --damage jc requires --material jc (Johnson-Cook damage uses the JC "
         "strain rate and temperature)");
  if (o.material == cc::sph::MaterialModel::JohnsonCook && !(o.jc_tmelt_c > o.jc_troom_c))
    fail("--jc-tmelt-c " + num(o.jc_tmelt_c) + " must exceed --jc-troom-c " + num(o.jc_troom_c));
}

// The Coulomb coefficients: none without a model that uses one; default 0.17 for one model, 0 and
// 0.17 for all; a single model takes one coefficient, a list holds no value twice.
void resolve_cf(const std::map<std::string, Given>& given, Options& o) {
  const auto chosen = o.chosen_tools();
  const bool any_cf = std::any_of(chosen.begin(), chosen.end(), [](const ToolModel* m) { return m->uses_cf; });
  if (!any_cf) {
    o.cf_list.clear();
  } else if (!o.cf_given) {
    o.cf_list = o.tool != "all" ? std::vector<double>{0.17} : std::vector<double>{0.0, 0.17};
  } else {
    const std::string& where = given.at("cf").where;
    if (o.tool != "all" && o.cf_list.size() != 1)
      fail(where + ": --cf takes one coefficient in [0, 2] with --tool " + o.tool + "; got " +
           std::to_string(o.cf_list.size()) + " (use --tool all for a list)");
    for (std::size_t i = 0; i < o.cf_list.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (format_cf(o.cf_list[i]) == format_cf(o.cf_list[j]))
          fail(where + ": --cf lists " + format_cf(o.cf_list[i]) + " twice");
  }
}

// The defaults that depend on other values: the scene's, the coefficients, the threads, the output.
void resolve_defaults(const std::map<std::string, Given>& given, Options& o, std::vector<std::string>& warnings) {
  scene_model(o.scene).apply_defaults(o);
  resolve_cf(given, o);
  const unsigned hw_threads = std::thread::hardware_concurrency();  // 0 when unknown
  if (!o.threads_given) o.threads = static_cast<int>(std::clamp(hw_threads == 0 ? 1u : hw_threads, 1u, 256u));
  if (hw_threads > 0 && static_cast<unsigned>(o.threads) > hw_threads)
    warnings.push_back("--threads " + std::to_string(o.threads) + " exceeds the " + std::to_string(hw_threads) +
                       " hardware threads of this machine: the threads then share cores and every step waits for "
                       "the ones the system has set aside, so the run is much slower (the results are the same)");
  if (!o.out_given) {  // a new directory for this run (run_directory.hpp); main creates it
    o.run_dir = new_run_directory(kRunsRoot, o.scene, std::time(nullptr));
    if (o.tool == "all") {
      o.out_path = o.run_dir;
    } else {
      const ToolModel& m = *o.chosen_tools().front();
      o.out_path = o.run_dir + "/" + m.file_stem(o.scene, m.uses_cf ? o.cf_list.front() : 0.0) + ".h5";
    }
  }
}

// 3D (--dimension 3): the defaults that follow the dimension, and what 3D does not run yet, refused with
// the option's name (docs/numerics.md §11).
void resolve_dimension(const std::map<std::string, Given>& given, Options& o) {
  if (o.dimension != 3) return;
  if (!o.resolution_given) o.resolution = kThreeDResolution;
  const auto refuse = [&](const std::string& what, const std::string& why) {
    const auto it = given.find(what);
    fail((it != given.end() ? it->second.where : "--" + what) + " cannot be combined with --dimension 3 (" + why + ")");
  };
  if (o.pair_list == cc::sph::PairList::Half) refuse("pair-list", "the half list is not built in 3D; cluster or full");
  if (o.sides == Sides::Periodic && o.scene != "orthogonal")
    refuse("sides", "periodic sides are the orthogonal scene's plane-strain check; the rotational cut has free sides");
  // the periodic cell grid needs three layers of cells of the Verlet radius (2 + skin) h in the period
  const double min_mm = periodic_min_width_mm(o);
  if (o.sides == Sides::Periodic && o.width_given && o.width_mm < min_mm * (1.0 - 1e-9))
    fail("--width-mm " + num(o.width_mm) + " is too narrow for --sides periodic: the period must hold three "
         "cells of the neighbour list's radius, at least " + approx(min_mm) + " mm at this resolution (dx = " +
         approx(o.dx_mm() * 1e3) + " um)");
}

void check_restart(const Options& o) {
  if (o.restart_path.empty()) return;
  if (o.tool == "all")
    fail("--restart continues one run: give --tool sph or --tool fem --cf <CF> as in the run that wrote '" +
         o.restart_path + "'");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(o.restart_path, ec))
    fail("--restart '" + o.restart_path + "': no such file (or not a regular file)");
}

ParseResult parse_impl(int argc, const char* const* argv, const ToolRegistry& tools) {
  const std::vector<OptionSpec> table = option_table(tools);
  CLI::App app{"cutcompare " CUTCOMPARE_VERSION
               " - 2D plane-strain SPH metal cutting: SPH.NO.F particle tool versus FE tool with Coulomb friction "
               "(orthogonal and rotational scenes)",
               "cutcompare"};
  CliValues cli;
  configure_cli(app, table, cli);
  if (auto help = run_cli(app, table, argc, argv)) return *help;
  if (cli.flags["version"]) return exit_with(0, version_text());

  ParseResult result;
  Options o;
  o.tool_models = &tools;
  const std::map<std::string, Given> given = collect_given(table, cli, o);
  apply_given(table, given, o, result.warnings);
  resolve_dimension(given, o);
  resolve_defaults(given, o, result.warnings);
  o.command_line = join_command_line(argc, argv);
  check_scene(o, result.warnings);  // the geometry rules live with the scenes (scene.hpp)
  check_size(o);
  check_restart(o);
  const bool print_config = cli.flags["print-config"];
  if (!print_config) check_outputs(o);
  result.options = std::move(o);
  if (print_config) {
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

ParseResult parse_options(int argc, const char* const* argv, const ToolRegistry& tools) {
  try {
    return parse_impl(argc, argv, tools);
  } catch (const std::exception& e) {
    return exit_with(kExitBadInput, std::string("cutcompare: error: ") + e.what() + "\n");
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
  const auto chosen = o.chosen_tools();
  if (o.tool != "all") {
    const ToolModel* m = chosen.front();
    runs.push_back({m, m->uses_cf ? (o.cf_list.empty() ? 0.17 : o.cf_list.front()) : 0.0, o.out_path});
    return runs;
  }
  const std::filesystem::path dir(o.out_path);
  const auto add = [&](const ToolModel* m, double cf) {
    runs.push_back({m, cf, (dir / (m->file_stem(o.scene, cf) + ".h5")).string()});
  };
  for (const ToolModel* m : chosen) {
    if (!m->uses_cf) add(m, 0.0);
    else
      for (double cf : o.cf_list) add(m, cf);
  }
  return runs;
}

double estimate_particles(const Options& o) {
  const double tool = std::pow(3.0 * o.resolution + 3.0, 2);
  if (o.dimension != 3) return scene_model(o.scene).workpiece_particles(o) + tool;
  // 3D: every site a column of b / dx layers; the tool wider by max(4 h, feed) on each side (SceneSetup::set_slab)
  const double dx = o.dx_mm(), layers = std::max(1.0, std::round(o.width_mm / dx));
  const double side = o.sides == Sides::Periodic ? 0.0 : std::ceil(std::max(4.0 * o.h_mm(), scene_model(o.scene).depth_mm(o)) / dx);
  return scene_model(o.scene).workpiece_particles(o) * layers + tool * (layers + 2.0 * side);
}

std::string options_to_toml(const Options& o) {
  std::ostringstream out;
  out << "# cutcompare " CUTCOMPARE_VERSION " options; read back with --config FILE\n";
  // Comments carry the arguments as typed; control characters and non-UTF-8 bytes are escaped (TOML rule).
  if (!o.command_line.empty()) out << "# command line: " << toml_comment_text(o.command_line) << "\n";
  if (!o.config_path.empty()) out << "# config file: " << toml_comment_text(o.config_path) << "\n";
  std::string group;
  for (const auto& s : option_table(*o.tool_models)) {
    if (!s.toml) continue;
    if (s.group != group) {
      group = s.group;
      out << "\n# " << group << "\n";
    }
    const std::string note = unused_by(s, o).note;
    if (s.name == "t-end-ms" && !std::isfinite(o.t_end_ms)) {
      out << "# t-end-ms unset: the whole engagement (about " << approx(simulated_time_ms(o)) << " ms)\n";
      continue;
    }
    if (s.name == "cf" && !note.empty()) {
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
