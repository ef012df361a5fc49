// The orthogonal scene's neighbour-grid box holds everything the cut can reach (issue 18, item 4): a
// particle outside the box stops the run, and before this box was widened the resolution-28 sweep runs
// of a 3.3 mm piece stopped 2 us before the end when the chip's curled top passed the piece's right
// end, and the paper set-up's r14 FE run stopped when the swinging free end dipped below it.
// The reach is a geometric bound, not a simulated chip: a chip is never longer than the cut that made
// it (compression ratio >= 1), so each chip point lies within the tool's travel of the tip's final
// position, in any direction above the cut surface; the clamped workpiece's free end moves by at most
// about a feed (issue 14, finding 6).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "drivers/options.hpp"
#include "run_options.hpp"
#include "drivers/scene.hpp"

namespace {
using namespace cc::drivers;

struct BoxCase {
  std::vector<std::string> args;
};
void PrintTo(const BoxCase& c, std::ostream* os) {
  for (const auto& a : c.args) *os << a << ' ';
}

class SceneBox : public ::testing::TestWithParam<BoxCase> {};

TEST_P(SceneBox, HoldsAChipAsLongAsTheCutAndTheSwing) {
  // (the parser refuses an existing output file; nothing is written here)
  std::vector<std::string> args{"--scene", "orthogonal", "--tool", "fem", "--overwrite", "--out",
                                std::string(CC_BINARY_DIR) + "/test-output/scene_box/not_written.h5"};
  for (const auto& a : GetParam().args) args.push_back(a);
  const Options o = cc::test::run_options(args);
  const SceneSetup s = build_scene(o);
  const double travel = s.v_ref_m_s * s.motion.ramp_integral(s.t_end_s);
  const double f = o.feed_mm * 1e-3, H = o.height_mm * 1e-3;
  const double tip_x = s.tool_x0_m + travel, tip_y = H - f;  // the tip at the end of the cut
  // exact to round-off of the box arithmetic (values of order mm)
  const double tol = 1e-12;
  for (int k = 0; k <= 180; ++k) {
    const double th = k * M_PI / 180.0;
    const double x = tip_x + travel * std::cos(th), y = tip_y + travel * std::sin(th);
    EXPECT_LE(x, s.xmax_m + tol) << "chip point at " << k << " deg beyond the box's right edge";
    EXPECT_GE(x, s.xmin_m - tol) << "chip point at " << k << " deg beyond the box's left edge";
    EXPECT_LE(y, s.ymax_m + tol) << "chip point at " << k << " deg above the box";
  }
  // the free end swung down by a feed, with the h-wide band the grid keeps around every particle
  EXPECT_LE(s.ymin_m, -f - 6.0 * s.h_m + tol) << "a swing of one feed leaves the box";
}

INSTANTIATE_TEST_SUITE_P(
    Orthogonal, SceneBox,
    ::testing::Values(BoxCase{{}},                                                // defaults (length follows the cut)
                      BoxCase{{"--resolution", "28", "--length-mm", "3.3", "--t-end-ms", "0.2"}},  // the sweep's r28 jobs
                      BoxCase{{"--support", "right", "--resolution", "14"}},      // the paper's clamp
                      BoxCase{{"--rake-deg", "-20", "--t-end-ms", "0.3", "--length-mm", "5"}}));
}  // namespace
