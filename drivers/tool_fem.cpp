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
  // 3D: the prism over the tool's width; periodic sides: the particles keep their raw z (the solver takes the
  // minimum image), so the prism reaches a period beyond the slab on each side
  fp.half_width_m = s.dimension != 3 ? 0.0 : s.periodic_z ? 1.5 * s.width_m : s.tool_half_width_m;
  const Options& o = c.options;
  fp.tool_T0 = o.jc_troom_c + cc::sph::kCelsiusToKelvin;  // the tool's temperature without heat exchange too
  if (o.thermal == cc::sph::ThermalMode::Conduction) {  // lumped tool body: rho c times the profile's area
    fp.heat = true;
    fp.conductance = o.interface_conductance;
    fp.friction_to_tool = o.friction_heat_to_tool;
    // 2D per unit width [J/(m K)]; 3D the whole tool [J/K]: times its width (periodic sides: the period b,
    // the plane-strain tool's share; free sides: the extruded tool, 2 x its half width)
    const double length = s.dimension != 3 ? 1.0 : s.periodic_z ? s.width_m : 2.0 * s.tool_half_width_m;
    fp.tool_heat_capacity = o.tool_density_kg_m3 * o.tool_cp_j_kg_k * c.profile.polygon().area() * length;
  }
  const contact::Pose2 ref = contact::Pose2::make(s.tool_angle0_rad, contact::Vec2{s.tool_x0_m, s.tool_y0_m});
  ToolBuild tb;
  tb.n_tool_elements = c.profile.edge_count();
  tb.tool = std::make_unique<fem::FeTool>(c.profile, s.motion, ref, fp);
  return tb;
}

void write_fe_attributes(RunWriter& out, const Options& o) {
  out.set_attribute("contact_query", o.contact_fcl ? "fcl" : "exact");
  out.set_attribute("penalty_alpha", o.penalty_alpha);
  if (o.thermal == cc::sph::ThermalMode::Conduction) {
    out.set_attribute("interface_conductance_W_m2K", o.interface_conductance);
    out.set_attribute("friction_heat_to_tool", o.friction_heat_to_tool);
    out.set_attribute("tool_body", "lumped");
  }
}

}  // namespace

ToolModel fem_tool_model() {
  return {.name = "fem",
          .label = "FE",
          .description = "FE tool with Coulomb friction",
          .long_name = "the FE tool",
          .uses_cf = true,
          .options = {"penalty-alpha", "contact-query", "interface-conductance", "friction-heat-to-tool"},  // and cf
          .element_count_attribute = "n_tool_segments",
          .build = build_fe_tool,
          .write_attributes = write_fe_attributes};
}

}  // namespace cc::drivers
