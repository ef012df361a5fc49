#include "drivers/tool_model.hpp"

#include <cmath>
#include <stdexcept>

#include "drivers/options.hpp"
#include "drivers/scene.hpp"

namespace cc::drivers {

ToolModel sph_tool_model();  // tool_sph.cpp
ToolModel fem_tool_model();  // tool_fem.cpp

const ToolRegistry& builtin_tool_models() {
  static const ToolRegistry table = [] {
    ToolRegistry r;
    r.add(sph_tool_model()).add(fem_tool_model());
    return r;
  }();
  return table;
}

std::string ToolModel::run_label(double cf) const { return uses_cf ? label + " CF=" + format_cf(cf) : label; }

std::string ToolModel::progress_label(double cf) const {
  return uses_cf ? name + " cf=" + format_cf(cf) : name;
}

std::string ToolModel::file_stem(const std::string& scene, double cf) const {
  return scene + "_" + name + (uses_cf ? "_cf" + format_cf(cf) : std::string());
}

bool ToolModel::owns(const std::string& option) const {
  if (uses_cf && option == "cf") return true;
  for (const auto& o : options)
    if (o == option) return true;
  return false;
}

ToolRegistry& ToolRegistry::add(ToolModel m) {
  if (m.name.empty() || m.name == "all")
    throw std::invalid_argument("tool model name '" + m.name + "' is empty or reserved");
  if (find(m.name)) throw std::invalid_argument("tool model '" + m.name + "' is registered twice");
  if (!m.build) throw std::invalid_argument("tool model '" + m.name + "' has no factory");
  models_.push_back(std::move(m));
  return *this;
}

const ToolModel* ToolRegistry::find(const std::string& name) const {
  for (const auto& m : models_)
    if (m.name == name) return &m;
  return nullptr;
}

std::vector<std::string> ToolRegistry::names() const {
  std::vector<std::string> n;
  for (const auto& m : models_) n.push_back(m.name);
  return n;
}

std::vector<const ToolModel*> ToolRegistry::chosen(const std::string& choice) const {
  std::vector<const ToolModel*> out;
  if (choice == "all") {
    for (const auto& m : models_) out.push_back(&m);
  } else if (const ToolModel* m = find(choice)) {
    out.push_back(m);
  }
  return out;
}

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
  const ToolContext ctx{opt, placed, prof, mat, p, plan.model->uses_cf ? plan.cf : 0.0};
  return plan.model->build(ctx);
}

}  // namespace cc::drivers
