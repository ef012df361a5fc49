#pragma once
// The user's text of the command line, all generated from the option table (option_table.hpp): --help
// wrapped to a width, docs/cli.md (Markdown, written by the cutcompare-cli-doc program), the exit codes
// and --version. One source, so the help, the reference page and the code never drift apart (the test
// front_door_clidoc fails when docs/cli.md differs from what the table gives).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "drivers/option_table.hpp"

namespace cc::drivers {

// One process exit code of cutcompare: its number, the run file's `status` attribute, what it means.
struct ExitCode {
  const char* code;
  const char* status;
  const char* meaning;
};
std::span<const ExitCode> exit_codes();

// "<what> [unit]; default D; range R unit" for one option row.
std::string option_description(const OptionSpec& s);
// The value placeholder after the name: "X", "N", "a|b|c", "X[,X...]", "PATH", "" for a flag.
std::string option_value_name(const OptionSpec& s);

// The width --help wraps to: COLUMNS when it holds a number, else the terminal of stdout, else 100;
// at least 40.
std::size_t terminal_width();

// --help: the table by group, each description wrapped to `width` columns, then the config-file
// rules, the output naming and the exit codes.
std::string help_text(const std::vector<OptionSpec>& table, std::size_t width);
// docs/cli.md: the same content as Markdown tables.
std::string cli_markdown(const std::vector<OptionSpec>& table);
// --version: version, git commit, build type, compiler, instruction set of the solver.
std::string version_text();

}  // namespace cc::drivers
