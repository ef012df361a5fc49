#include "drivers/cli_help.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "cutcompare_git.hpp"
#include "cutcompare_version.hpp"
#include "drivers/text.hpp"

namespace cc::drivers {

namespace {

constexpr ExitCode kExitCodes[] = {
    {"0", "completed", "done; every health check passed"},
    {"2", "-",
     "bad input: an option, the config file, the geometry, the size, the output location or a restart file; "
     "the message names the field and the allowed range; nothing was simulated and no file was changed"},
    {"3", "unstable: <check>",
     "a health check (NaN/Inf, density ratio outside --rho-ratio-min/--rho-ratio-max, stress trace, a particle "
     "left the grid, CFL) stopped the run; the file holds the forces up to then (docs/stability.md)"},
    {"4", "interrupted", "output error: an HDF5 or restart-file write failed (disk full, permissions)"},
    {"130", "interrupted",
     "SIGINT (Ctrl-C): the step was finished, everything flushed and <out stem>.restart written; continue "
     "with --restart"},
    {"143", "interrupted", "SIGTERM: as 130"},
    {"killed", "running",
     "kill -9, a crash or a second Ctrl-C: the file is readable up to the last flush (at most about 2 s of "
     "work lost); continue from the last --checkpoint-every-ms restart file, if any"},
};

struct Note {
  const char* heading;
  const char* text;
};

constexpr Note kNotes[] = {
    {"Config file",
     "Every option except --config, --restart, --print-config and --version can be set in the --config TOML "
     "file under its name without dashes (resolution = 12, t-end-ms = 0.1, cf = [0, 0.17]). Precedence: "
     "default < config file < command line. An option of the other scene or of an unused tool model is an "
     "error on the command line and ignored with a warning in a config file. --print-config prints the "
     "resolved options in this form."},
    {"Output",
     "Without --out every run gets a new directory runs/<scene>-<UTC time>/ (for example "
     "runs/orthogonal-20261224T104512Z/, a suffix -2, -3 ... where that name is taken), and runs/latest is "
     "a symbolic link to the newest, so the same command can run again and keeps every earlier result. In "
     "it: <scene>_sph.h5 and <scene>_fem_cf<CF>.h5 (one per --cf), each with <stem>.xmf and "
     "<stem>_force.csv; --tool all also writes <scene>_comparison.csv and .md. --out PATH names the HDF5 "
     "file (--tool sph or fem) or the directory (--tool all); an existing result there is refused (exit 2) "
     "unless --overwrite is given."},
    {"Exit codes", "With --tool all, the code of the last run that did not complete."},
};

// "| a\|b |": a table cell with its pipes escaped.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string option_head(const OptionSpec& s) {
  const std::string value = option_value_name(s);
  return "--" + s.name + (value.empty() ? "" : " " + value);
}

std::string range_or_blank(const OptionSpec& s) {
  if (s.kind == OptionKind::Real || s.kind == OptionKind::Integer || s.kind == OptionKind::CfList)
    return range_text(s.range) + unit_suffix(s);
  return "";
}

// One option of --help: the name (and value) from column 2, the description from `column`, on the
// same line where the name leaves room, else on the next.
std::string help_entry(const std::string& head, const std::string& description, std::size_t width,
                       std::size_t column) {
  std::string out = "  " + head;
  if (out.size() + 2 > column) {
    out.append(1, '\n').append(column, ' ');
  } else {
    out += std::string(column - out.size(), ' ');
  }
  return out + wrap(description, width, column, column) + "\n";
}

}  // namespace

std::span<const ExitCode> exit_codes() { return kExitCodes; }

std::string option_description(const OptionSpec& s) {
  std::string d = s.what + " [" + s.unit + "]; default " + s.default_text;
  const std::string range = range_or_blank(s);
  if (!range.empty()) d += "; range " + range;
  return d;
}

std::string option_value_name(const OptionSpec& s) {
  switch (s.kind) {
    case OptionKind::Real: return "X";
    case OptionKind::Integer: return "N";
    case OptionKind::Choice: {
      std::string c;
      for (std::size_t i = 0; i < s.choices.size(); ++i) c += (i ? "|" : "") + s.choices[i];
      return c;
    }
    case OptionKind::Flag: return "";
    case OptionKind::CfList: return "X[,X...]";
    case OptionKind::Path: return "PATH";
  }
  return "";
}

std::size_t terminal_width() {
  std::size_t width = 100;
  if (const char* env = std::getenv("COLUMNS"); env && *env) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end && *end == '\0' && v > 0) width = static_cast<std::size_t>(v);
  } else if (winsize ws{}; ::isatty(STDOUT_FILENO) && ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) {
    width = ws.ws_col;
  }
  return std::max<std::size_t>(width, 40);
}

std::string help_text(const std::vector<OptionSpec>& table, std::size_t width) {
  const std::size_t column = std::min<std::size_t>(34, width / 3);
  std::string out = wrap("cutcompare " CUTCOMPARE_VERSION " - 2D plane-strain SPH metal cutting: the SPH.NO.F "
                         "particle tool versus an FE tool with Coulomb friction, orthogonal and rotational scenes. "
                         "Reference: docs/cli.md.", width, 0) + "\n\nUsage: cutcompare [OPTIONS]\n\n";
  out += help_entry("-h, --help", "print this help and exit [flag]", width, column);
  std::string group;
  for (const OptionSpec& s : table) {
    if (s.group != group) {
      group = s.group;
      out.append(1, '\n').append(wrap(group + ":", width, 2)).append(1, '\n');
    }
    out += help_entry(option_head(s), option_description(s), width, column);
  }
  for (const Note& n : kNotes) {
    out.append(1, '\n').append(n.heading).append(":\n  ").append(wrap(n.text, width, 2, 2)).append(1, '\n');
    if (std::string(n.heading) != "Exit codes") continue;
    for (const ExitCode& e : kExitCodes)
      out += help_entry(e.code, std::string(e.meaning) + (e.status == std::string("-") ? "" : std::string(" (status ") + e.status + ")"),
                        width, std::min<std::size_t>(10, column));
  }
  return out;
}

std::string cli_markdown(const std::vector<OptionSpec>& table) {
  std::string out =
      "# cutcompare command line\n\n"
      "<!-- Generated from the option table (drivers/option_table.cpp) by build/drivers/cutcompare-cli-doc; "
      "do not edit. Regenerate: build/drivers/cutcompare-cli-doc > docs/cli.md (the test front_door_clidoc "
      "fails when this file differs from the table). -->\n\n"
      "`cutcompare [OPTIONS]`: the same list as `cutcompare --help`. Units in [brackets]; `-` is "
      "dimensionless, `count` a number of things, `flag` an option without a value. A range `(a, b]` excludes "
      "a and includes b.\n\n"
      "| option | meaning [unit] | default |\n|---|---|---|\n"
      "| `-h`, `--help` | print this help and exit [flag] | |\n";
  std::string group;
  for (const OptionSpec& s : table) {
    if (s.group != group) {
      group = s.group;
      out += "\n## " + group + "\n\n| option | meaning [unit] | default | range |\n|---|---|---|---|\n";
    }
    out += "| `" + cell(option_head(s)) + "` | " + cell(s.what) + " [" + cell(s.unit) + "] | " +
           cell(s.default_text) + " | " + cell(range_or_blank(s)) + " |\n";
  }
  for (const Note& n : kNotes) out += "\n## " + std::string(n.heading) + "\n\n" + n.text + "\n";
  out += "\n| exit | status in the .h5 | meaning |\n|---|---|---|\n";
  for (const ExitCode& e : kExitCodes)
    out += "| " + std::string(e.code) + " | `" + cell(e.status) + "` | " + cell(e.meaning) + " |\n";
  return out;
}

std::string version_text() {
  const std::string isa = CUTCOMPARE_SOLVER_ISA[0] ? CUTCOMPARE_SOLVER_ISA : "the compiler's default";
  return "cutcompare " CUTCOMPARE_VERSION "\ncommit " CUTCOMPARE_GIT_COMMIT "\nbuild " CUTCOMPARE_BUILD_TYPE
         ", " CUTCOMPARE_COMPILER "\ninstruction set " + isa + " (solver, sph/; the rest the compiler's default)\n";
}

}  // namespace cc::drivers
