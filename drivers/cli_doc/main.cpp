// cutcompare-cli-doc: prints docs/cli.md, the command-line reference, from the option table (the same
// table --help prints). Regenerate: build/drivers/cutcompare-cli-doc > docs/cli.md
#include <iostream>

#include "drivers/cli_help.hpp"
#include "drivers/tool_model.hpp"

int main() {
  std::cout << cc::drivers::cli_markdown(cc::drivers::option_table(cc::drivers::builtin_tool_models()));
  return 0;
}
