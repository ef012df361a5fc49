#pragma once
// The driver's options from a command line given as words (without the program name), as main() would
// parse them; a test fails if the parser does not ask for a run (the message says why).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drivers/options.hpp"

namespace cc::test {

inline drivers::Options run_options(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"cutcompare"};
  for (const auto& a : args) argv.push_back(a.c_str());
  const drivers::ParseResult r = drivers::parse_options(static_cast<int>(argv.size()), argv.data());
  EXPECT_EQ(r.action, drivers::ParseResult::Action::Run) << r.message;
  return r.options;
}

}  // namespace cc::test
