// The FE tool model: the profile as a rigid surface mesh with penalty contact and Coulomb friction
// (fem/fe_tool.hpp; see tool_model.hpp).
#include "drivers/options.hpp"
#include "drivers/output_h5.hpp"
#include "drivers/scene.hpp"
#include "drivers/tool_model.hpp"
#include "fem/fe_tool.hpp"

namespace cc::drivers {

namespace {

ToolBuild build_fe_tool(const ToolContext& c) {
  const SceneSetup& s = c.placed;
  fem::FeToolParams fp;
  fp.cf = c.cf;
  fp.alpha_c = c.options.penalty_alpha;
  fp.r_c = 0.5 * s.dx_m;
  fp.cache_horizon = 2.0 * s.dx_m;  // exact distances (diagnostics) within 2.5 dx of the tool
  fp.use_fcl = c.options.contact_fcl;
  const contact::Pose2 ref = contact::Pose2::make(s.tool_angle0_rad, contact::Vec2{s.tool_x0_m, s.tool_y0_m});
  ToolBuild tb;
  tb.n_tool_elements = c.profile.edge_count();
  tb.tool = std::make_unique<fem::FeTool>(c.profile, s.motion, ref, fp);
  return tb;
}

void write_fe_attributes(RunWriter& out, const Options& o) {
  out.set_attribute("contact_query", o.contact_fcl ? "fcl" : "exact");
  out.set_attribute("penalty_alpha", o.penalty_alpha);
}

}  // namespace

ToolModel fem_tool_model() {
  return {.name = "fem",
          .label = "FE",
          .description = "FE tool with Coulomb friction",
          .long_name = "the FE tool",
          .uses_cf = true,
          .options = {"penalty-alpha", "contact-query"},  // and cf (uses_cf)
          .element_count_attribute = "n_tool_segments",
          .build = build_fe_tool,
          .write_attributes = write_fe_attributes};
}

}  // namespace cc::drivers
