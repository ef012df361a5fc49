#pragma once
// The option table behind options.hpp: one row per option (name = TOML key, kind, unit, help text,
// default, range, setter, TOML writer). The CLI11 parser, the config reader, --help and
// options_to_toml() all read it. Which scene or tool model an option belongs to is not in the row:
// the scene table and the tool-model registry list the options they own (unused_by()).
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "drivers/options.hpp"

namespace cc::drivers {

enum class OptionKind { Real, Integer, Choice, Flag, CfList, Path };
// Who reads an option beyond the scene/tool ownership: every run, the command line only (never in
// a config file, never written), Johnson-Cook runs, Johnson-Cook damage runs.
enum class OptionUse { Any, CliOnly, Jc, JcDamage, Thermal, Conduction, ThreeD };

// Allowed interval; open ends are excluded. Integers use the same notation, e.g. [4, 200].
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
};
std::string range_text(const Range& r);
bool in_range(double v, const Range& r);

using OptionValue = std::variant<double, long long, std::string, bool, std::vector<double>>;

struct OptionSpec {
  std::string name;          // without dashes; the TOML key
  OptionKind kind = OptionKind::Real;
  std::string unit;          // shown in [brackets]
  std::string what;          // one-line description
  std::string default_text;  // shown in --help
  std::string group;         // --help section
  Range range{};
  std::vector<std::string> choices{};
  OptionUse use = OptionUse::Any;
  std::function<void(Options&, const OptionValue&)> set{};
  std::function<std::string(const Options&)> toml{};  // value as TOML text (empty function: not written)
};

// The table in --help order; the --tool choices and help come from `tools`.
std::vector<OptionSpec> option_table(const ToolRegistry& tools);
const OptionSpec* find_option(const std::vector<OptionSpec>& table, const std::string& name);
// " mm" for unit "mm"; "" for dimensionless, counts, flags and paths.
std::string unit_suffix(const OptionSpec& s);
// A double written so that TOML reads it back as a float: "800.0", "0.17", "1e-05".
std::string toml_real(double v);

// Why option `s` does not apply to the run `o`: `reason` completes "--<name> ..." in an error,
// `note` is the options_to_toml() comment. Both empty when it applies.
struct Unused {
  std::string reason, note;
};
Unused unused_by(const OptionSpec& s, const Options& o);

}  // namespace cc::drivers
