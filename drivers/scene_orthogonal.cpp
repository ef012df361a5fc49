// The orthogonal scene (paper Fig. 2a; see scene.hpp): a straight cut of depth feed through a
// rectangular workpiece clamped at its right end (and, with --support right-bottom, its bottom).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "contact/tool_profile.hpp"
#include "drivers/scene.hpp"
#include "drivers/text.hpp"

namespace cc::drivers {

namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

void orthogonal_defaults(Options& o) {
  if (!o.length_given) o.length_mm = default_length_mm(o);
  if (o.dimension == 3 && !o.width_given) {
    o.width_mm = kThreeDWidthOverFeed * o.feed_mm;
    // periodic sides: the narrowest period the cell grid takes, 3 (2 + skin) h, in whole layers
    const double dx = o.dx_mm();
    if (o.sides == Sides::Periodic)
      o.width_mm = std::max(o.width_mm, std::ceil(periodic_min_width_mm(o) / dx - 1e-9) * dx);
  }
}

void check_orthogonal(const Options& o, std::vector<std::string>&) {
  const double dx = o.dx_mm(), h = o.h_mm(), t_ms = simulated_time_ms(o), edge_mm = o.edge_radius_um * 1e-3;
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
  // the same in whole particle rows, as the lattice is built
  const double dx_m = o.feed_mm * 1e-3 / o.resolution;
  if (std::lround(o.height_mm * 1e-3 / dx_m) < static_cast<long>(std::ceil(o.feed_mm * 1e-3 / dx_m)) + 4)
    fail("--height-mm: the workpiece must be at least the feed plus 4 particles high");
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
}

// (L/dx + 6) (H/dx + 3)
double orthogonal_particles(const Options& o) {
  const double dx = o.dx_mm();
  return (o.length_mm / dx + 6.0) * (o.height_mm / dx + 3.0);
}

SceneSetup build_orthogonal(const Options& o) {
  SceneSetup s;
  s.name = "orthogonal";
  const double f = o.feed_mm * 1e-3, L = o.length_mm * 1e-3, H = o.height_mm * 1e-3;
  const double V = o.speed_m_min / 60.0;
  s.dx_m = f / o.resolution;
  s.h_m = o.h_over_dx * s.dx_m;
  s.width_m = o.width_mm * 1e-3;  // (orthogonal_defaults: 4 mm in 2D, the feed in 3D)
  s.feed_m = f;
  s.y_surface_m = H;
  s.v_ref_m_s = V;
  s.t_end_s = (o.t_end_given ? o.t_end_ms : kOrthogonalTEndMs) * 1e-3;
  const cc::contact::ToolProfileParams pp = tool_profile_params(o);
  s.set_tool_profile(pp);
  const int nx = static_cast<int>(std::lround(L / s.dx_m)), ny = static_cast<int>(std::lround(H / s.dx_m));
  // clamp: the last 3 columns (the paper's right boundary), with --support right-bottom also the 3 bottom rows
  s.set_slab(o);  // 3D: the slab's layers (before add_block)
  const bool bottom = o.support == Support::RightBottom;
  s.add_block(0.0, 0.0, nx, ny, [nx, bottom](int i, int j) { return i >= nx - 3 || (bottom && j < 3); });
  // tool at depth f below the surface, its whole profile >= 1 dx clear of the workpiece (for a
  // positive rake: the tip 1 dx left of it; a negative rake face leans forward and moves it back)
  s.tool_angle0_rad = 0.0;
  s.tool_y0_m = H - f;
  s.tool_x0_m = orthogonal_tool_start_x(cc::contact::ToolProfile(pp), s.dx_m, nx * s.dx_m, ny * s.dx_m, s.tool_y0_m);
  s.motion = cc::sph::RigidMotion::translation(V, 0.0, o.ramp_us * 1e-6);
  const double travel = V * s.motion.ramp_integral(s.t_end_s);
  const double m = 6.0 * s.h_m;
  // Neighbour-grid box: a particle outside it stops the run, so it holds everything the cut can reach.
  // The chip is never longer than the cut that made it (compression ratio >= 1), so its far end stays
  // within `travel` of the tool ahead (the chip curls forward past the workpiece's right end at fine
  // resolutions: r28 reached 0.16 mm beyond a 3.3 mm piece) and above the surface; with the paper's
  // right-end clamp the free end may swing down by about a feed (issue 14: r14 left the old box by 0.5 um).
  const double tip_end = s.tool_x0_m + travel;
  s.xmin_m = s.tool_x0_m - s.flank_length_m - s.rake_length_m - m;
  s.xmax_m = std::max(nx * s.dx_m, tip_end + travel) + m;
  s.ymin_m = -m - f;
  s.ymax_m = H + std::max(s.rake_length_m, travel) + f + m;
  s.t_window0_s = 0.5 * s.t_end_s;
  s.t_window1_s = s.t_end_s;
  s.parameters = {{"speed_m_min", o.speed_m_min},       {"feed_mm", o.feed_mm},
                  {"rake_deg", o.rake_deg},             {"clearance_deg", o.clearance_deg},
                  {"edge_radius_um", o.edge_radius_um}, {"width_mm", s.width_m * 1e3},
                  {"length_mm", o.length_mm},           {"height_mm", o.height_mm},
                  {"t_end_ms", s.t_end_s * 1e3},        {"ramp_us", o.ramp_us}};
  s.text_parameters = {{"support", to_string(o.support)}};
  return s;
}

// e_c = +x (the cutting direction), e_f = +y (from the workpiece into the tool)
void orthogonal_directions(const SceneSetup&, double, double& ecx, double& ecy, double& efx, double& efy) {
  ecx = 1.0;
  ecy = 0.0;
  efx = 0.0;
  efy = 1.0;
}

}  // namespace

double default_length_mm(const Options& o) {
  const double dx = o.dx_mm(), h = o.h_mm();
  const double travel_mm = o.speed_m_min / 60.0 * std::max(0.0, o.t_end_ms - 0.5 * o.ramp_us * 1e-3);
  const double need = travel_mm - dx + 2.5 * o.feed_mm + 3.0 * h + 3.0 * dx;
  return std::max(0.1, std::ceil(need / 0.1 - 1e-9) * 0.1);
}

double orthogonal_tool_start_x(const cc::contact::ToolProfile& prof, double dx, double length, double height,
                               double tip_y) {
  // Today's placement (tip 1 dx left of the workpiece, an edge radius further) is kept where it is
  // clear already; otherwise the tool moves left until the whole profile is >= 1 dx clear.
  const double lift = prof.bbox_min().y;
  const auto distance_at = [&](double x0) {
    std::vector<cc::contact::Vec2> w;
    for (const auto& v : prof.vertices()) w.push_back({x0 + v.x, tip_y - lift + v.y});
    return profile_box_distance(w, 0.0, length, 0.0, height);
  };
  double hi = -dx - prof.params().edge_radius;
  if (distance_at(hi) >= dx * (1.0 - 1e-9)) return hi;  // round-off of the sharp tip at exactly dx
  // lo: the whole bounding box 2 dx left of the workpiece, clear; hi: not clear. distance_at is
  // non-increasing in x0 (moving a point left never brings it closer to a box on its right or below).
  double lo = -2.0 * dx - prof.bbox_max().x;
  for (int it = 0; it < 200 && hi - lo > 1e-9 * dx; ++it) {
    const double mid = 0.5 * (lo + hi);
    (distance_at(mid) >= dx ? lo : hi) = mid;
  }
  return lo;
}

SceneModel orthogonal_scene_model() {
  return {.name = "orthogonal",
          .options = {"speed-m-min", "feed-mm", "length-mm", "height-mm", "support", "ramp-us"},
          .depth_mm = [](const Options& o) { return o.feed_mm; },
          .depth_option = "feed-mm",
          .apply_defaults = orthogonal_defaults,
          .unset_time_ms = [](const Options&) { return std::numeric_limits<double>::quiet_NaN(); },
          .check = check_orthogonal,
          .workpiece_particles = orthogonal_particles,
          .build = build_orthogonal,
          .directions = orthogonal_directions,
          .force_xy_torque = false,
          .chip_metrics = true};
}

}  // namespace cc::drivers
