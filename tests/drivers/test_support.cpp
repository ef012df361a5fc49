// Workpiece support (issue 14, item 1): with --support right-bottom the bottom row of the
// orthogonal workpiece does not move at all, and the first free row above the clamp moves less than
// the unclamped bottom row does with --support right (the paper's condition), which swings by a
// visible fraction of dx. Coarse and short: resolution 4, 0.04 ms (the golden set-up).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "drivers/options.hpp"
#include "drivers/output_h5.hpp"
#include "drivers/run.hpp"
#include "drivers/scene.hpp"

namespace {
namespace fs = std::filesystem;
using namespace cc::drivers;

struct Motion {
  double bottom_max_m = 0;   // largest displacement of a particle of the bottom row
  double above_max_m = 0;    // largest displacement of the first free row (row 3), left half
  double dx = 0;
};

Motion run_support(const std::string& support) {
  const fs::path dir = fs::path(CC_BINARY_DIR) / "test-output" / "support";
  fs::create_directories(dir);
  const std::string out = (dir / (support + ".h5")).string();
  std::vector<std::string> args{"cutcompare", "--tool", "fem", "--cf", "0.17", "--support", support,
                                "--resolution", "4", "--t-end-ms", "0.04", "--frames", "1", "--threads", "1",
                                "--quiet", "--overwrite", "--out", out};
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  const ParseResult pr = parse_options(static_cast<int>(argv.size()), argv.data());
  EXPECT_EQ(pr.action, ParseResult::Action::Run) << pr.message;
  const SceneSetup s = build_scene(pr.options);
  omp_set_num_threads(1);
  const RunResult r = run_simulation(pr.options, planned_runs(pr.options).front());
  EXPECT_EQ(r.status, "completed");
  RunReader rd(out);
  const auto frames = rd.frame_groups();
  EXPECT_EQ(frames.size(), 2u);  // --frames 1: the t = 0 frame and the end state
  const auto x = rd.read_doubles("/frames/" + frames.back() + "/x_m");
  Motion m;
  m.dx = s.dx_m;
  for (std::size_t i = 0; i < s.x.size(); ++i) {  // workpiece and fixed particles come first, in order
    const double d = std::hypot(x[2 * i] - s.x[i], x[2 * i + 1] - s.y[i]);
    const int row = static_cast<int>(std::floor(s.y[i] / s.dx_m));
    if (row == 0) m.bottom_max_m = std::max(m.bottom_max_m, d);
    if (row == 3 && s.x[i] < 0.5 * s.x.back()) m.above_max_m = std::max(m.above_max_m, d);
  }
  return m;
}

TEST(Support, RightBottomHoldsTheBottomRightAloneLetsItSwing) {
  const Motion held = run_support("right-bottom");
  // the clamped rows are held at their initial positions exactly
  EXPECT_EQ(held.bottom_max_m, 0.0);
  // the first free row above the clamp (left half, under the tool's path) moves less than the
  // unclamped bottom row of the paper's condition (measured: 0.094 dx here, 0.37 dx there)
  const Motion free = run_support("right");
  // the paper's condition: the unclamped bottom row swings by a visible fraction of dx (measured
  // 0.37 dx at r4, 0.04 ms); 0.1 dx is far above round-off and below the measured swing
  EXPECT_GT(free.bottom_max_m, 0.1 * free.dx) << free.bottom_max_m / free.dx << " dx";
  EXPECT_LT(held.above_max_m, free.bottom_max_m) << held.above_max_m / held.dx << " dx";
}

}  // namespace
