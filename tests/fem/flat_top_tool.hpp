#pragma once
// The FE tool tests' contact surface (tests/fem/test_fe_tool.cpp, test_tools3d.cpp).
#include "contact/tool_profile.hpp"

namespace cc::test {

// Zero-rake tool whose horizontal top edge y = kSurfaceY = 3e-4 m (outward normal exactly (0, 1) in binary)
// is the flat contact surface; the tool frame is the world frame.
inline constexpr double kSurfaceY = 3e-4;
inline cc::contact::ToolProfile flat_top_tool() {
  cc::contact::ToolProfileParams p;
  p.rake_deg = 0.0;
  p.clearance_deg = 7.0;
  p.rake_length = 3e-4;
  p.flank_length = 3e-4;
  return cc::contact::ToolProfile(p);
}

}  // namespace cc::test
