// The SPH.NO.F tool model: the profile filled with 4 boundary-conforming particle layers
// (contact/layered_fill.hpp), particles of the workpiece's material and spacing (see tool_model.hpp).
#include <vector>

#include "contact/layered_fill.hpp"
#include "drivers/options.hpp"
#include "drivers/output_h5.hpp"
#include "drivers/scene.hpp"
#include "drivers/tool_model.hpp"
#include "sph/sph_tool.hpp"

namespace cc::drivers {

namespace {

// Tool-frame points mapped to world coordinates at t = 0, flattened x0, y0, x1, y1, ...
std::vector<double> placed_flat(const SceneSetup& placed, const std::vector<contact::Vec2>& pts) {
  std::vector<double> out;
  for (const auto& q : pts) {
    double x, y;
    placed.tool_to_world0(q.x, q.y, x, y);
    out.push_back(x);
    out.push_back(y);
  }
  return out;
}

ToolBuild build_sph_tool(const ToolContext& c) {
  const SceneSetup& s = c.placed;
  const std::vector<double> xy = placed_flat(s, contact::layered_fill(c.profile.polygon(), s.dx_m, 4));
  std::vector<double> X, Y;
  for (std::size_t k = 0; k < xy.size(); k += 2) {
    X.push_back(xy[k]);
    Y.push_back(xy[k + 1]);
  }
  std::unique_ptr<cc::sph::SphTool> t;
  if (s.dimension == 3) {  // the 2D fill in every layer z = -w + (k + 1/2) dx of the tool's half width w
    const int layers = s.nz + 2 * s.tool_side_layers;
    std::vector<double> X3, Y3, Z3;
    for (int k = 0; k < layers; ++k)
      for (std::size_t q = 0; q < X.size(); ++q) {
        X3.push_back(X[q]);
        Y3.push_back(Y[q]);
        Z3.push_back(-s.tool_half_width_m + (k + 0.5) * s.dx_m);
      }
    X.swap(X3);
    Y.swap(Y3);
    t = std::make_unique<cc::sph::SphTool>(X, Y, Z3, s.motion, c.material.rho0 * s.dx_m * s.dx_m * s.dx_m,
                                           c.material.rho0, s.dx_m, s.h_m, c.particles);
  } else {
    t = std::make_unique<cc::sph::SphTool>(X, Y, s.motion, c.material.rho0 * s.dx_m * s.dx_m, c.material.rho0,
                                           s.dx_m, s.h_m, c.particles);
  }
  // a translating tool reports its torque about its own tip; a rotating one about the rotation centre
  if (!s.motion.is_rotation()) t->set_torque_reference(s.tool_x0_m, s.tool_y0_m);
  t->set_wall_state(c.options.sph_tool_state);  // --sph-tool-state (sph/wall_state.hpp)
  t->set_outline(placed_flat(s, c.profile.vertices()));  // the profile the particles fill, placed like them
  ToolBuild tb;
  tb.n_tool_elements = X.size();
  tb.tool = std::move(t);
  return tb;
}

void write_sph_attributes(RunWriter& out, const Options& o) {
  out.set_attribute("sph_tool_state", to_string(o.sph_tool_state));
  out.set_attribute("sph_tool_viscosity", o.sph_tool_viscosity ? "on" : "off");
}

}  // namespace

ToolModel sph_tool_model() {
  return {.name = "sph", .label = "SPH.NO.F", .description = "SPH.NO.F particle tool",
          .long_name = "the SPH.NO.F tool", .uses_cf = false, .options = {"sph-tool-state", "sph-tool-viscosity"},
          .element_count_attribute = "n_tool_particles", .build = build_sph_tool,
          .write_attributes = write_sph_attributes};
}

}  // namespace cc::drivers
