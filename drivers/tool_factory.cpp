#include "drivers/tool_factory.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "contact/layered_fill.hpp"
#include "contact/tool_profile.hpp"
#include "fem/fe_tool.hpp"
#include "sph/sph_tool.hpp"

namespace cc::drivers {

namespace {
contact::ToolProfile scene_profile(const SceneSetup& s) {
  contact::ToolProfileParams pp;
  pp.rake_deg = s.rake_deg;
  pp.clearance_deg = s.clearance_deg;
  pp.edge_radius = s.edge_radius_m;
  pp.rake_length = s.rake_length_m;
  pp.flank_length = s.flank_length_m;
  return contact::ToolProfile(pp);
}

// Particles of the SPH tool in the tool frame: 4 boundary-conforming layers (contact/layered_fill).
std::vector<contact::Vec2> sph_tool_points(const contact::ToolProfile& prof, double dx) {
  return contact::layered_fill(prof.polygon(), dx, 4);
}
}  // namespace

ToolBuild make_tool(const Options& opt, const PlannedRun& plan, const SceneSetup& scene,
                    const cc::sph::ElasticPlastic& mat, cc::sph::Particles& p) {
  const contact::ToolProfile prof = scene_profile(scene);
  // With an edge radius the profile's lowest point lies above the tool-frame origin: shift the
  // tool down so that its lowest point sits at the scene's depth of cut.
  const double lift = prof.bbox_min().y;
  SceneSetup placed = scene;
  placed.tool_x0_m += std::sin(scene.tool_angle0_rad) * lift;
  placed.tool_y0_m -= std::cos(scene.tool_angle0_rad) * lift;
  ToolBuild tb;
  if (plan.tool == ToolChoice::Sph) {
    const auto pts = sph_tool_points(prof, scene.dx_m);
    std::vector<double> X, Y;
    for (const auto& q : pts) {
      double x, y;
      placed.tool_to_world0(q.x, q.y, x, y);
      X.push_back(x);
      Y.push_back(y);
    }
    auto t = std::make_unique<cc::sph::SphTool>(X, Y, scene.motion, mat.rho0 * scene.dx_m * scene.dx_m,
                                                mat.rho0, scene.dx_m, scene.h_m, p);
    if (!scene.rotational()) t->set_torque_reference(placed.tool_x0_m, placed.tool_y0_m);
    t->set_wall_state(opt.sph_tool_state == SphToolState::Extrapolated ? cc::sph::ToolWallState::Extrapolated
                                                                       : cc::sph::ToolWallState::Evolved);
    std::vector<double> outline;  // the profile the particles fill, placed like them
    for (const auto& q : prof.vertices()) {
      double x, y;
      placed.tool_to_world0(q.x, q.y, x, y);
      outline.push_back(x);
      outline.push_back(y);
    }
    t->set_outline(std::move(outline));
    tb.n_tool_elements = X.size();
    tb.tool = std::move(t);
  } else {
    fem::FeToolParams fp;
    fp.cf = plan.cf;
    fp.alpha_c = opt.penalty_alpha;
    fp.r_c = 0.5 * scene.dx_m;
    fp.cache_horizon = 2.0 * scene.dx_m;  // exact distances (diagnostics) within 2.5 dx of the tool
    fp.use_fcl = opt.contact_fcl;
    contact::Pose2 ref = contact::Pose2::make(placed.tool_angle0_rad,
                                                    contact::Vec2{placed.tool_x0_m, placed.tool_y0_m});
    tb.n_tool_elements = prof.edge_count();
    tb.tool = std::make_unique<fem::FeTool>(prof, scene.motion, ref, fp);
  }
  return tb;
}

}  // namespace cc::drivers
