#pragma once
// The tool-model registry: one entry per tool model, the one place the driver, the options, the
// checkpoint, the output and the comparison table ask what a tool model is called, which options it
// owns, whether it runs once per Coulomb coefficient and how it is built.
//
// Built-in models (builtin_tool_models(), in this order = the run order of --tool all):
//   sph  SPH.NO.F (tool_sph.cpp): 4 boundary-conforming particle layers at depths (k + 1/2) dx,
//        spacing ~dx along each face (contact/layered_fill.hpp), so every face is a straight row dx/2
//        inside the profile; mass rho0 dx^2 (docs/numerics.md §5.2).
//   fem  FE tool (tool_fem.cpp): the profile as a rigid surface mesh (FCL), penalty alpha_c =
//        --penalty-alpha, Coulomb mu = CF, contact offset r_c = dx/2, so that workpiece particle centres
//        are held dx/2 off the surface exactly like next to the SPH tool's outer layer (same effective
//        depth of cut).
// Adding a model: its own file with a function returning its ToolModel, and one line in the table of
// builtin_tool_models() (tool_model.cpp). A test may build its own registry (ToolRegistry::add) and
// hand it to parse_options(); the runs it plans then build that model (tests/drivers/test_tool_registry.cpp).
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "contact/tool_profile.hpp"
#include "sph/material.hpp"
#include "sph/particles.hpp"
#include "sph/tool.hpp"

namespace cc::drivers {

struct Options;
struct PlannedRun;
struct SceneSetup;
class RunWriter;

// What a model's factory gets. `placed` is the scene with the tool pose shifted so that the
// profile's lowest point sits at the scene's depth of cut (an edge radius lifts it above the
// tool-frame origin); `profile` is the tool profile of the scene.
struct ToolContext {
  const Options& options;
  const SceneSetup& placed;
  const cc::contact::ToolProfile& profile;
  const cc::sph::ElasticPlastic& material;
  cc::sph::Particles& particles;  // a particle tool adds its particles here
  double cf = 0.0;                // Coulomb coefficient of the run [-]; 0 for a model without one
};

struct ToolBuild {
  std::unique_ptr<cc::sph::Tool> tool;
  std::size_t n_tool_elements = 0;  // what ToolModel::element_count_attribute counts
};

struct ToolModel {
  std::string name;         // --tool value, file-name part and root attribute "tool": "sph", "fem"
  std::string label;        // comparison-table model: "SPH.NO.F"; with a CF "FE" becomes "FE CF=0.17"
  std::string description;  // --help: "SPH.NO.F particle tool"
  std::string long_name;    // in messages: "the SPH.NO.F tool", "the FE tool"
  bool uses_cf = false;     // one run per --cf coefficient; the CF is in the label, file name, attribute cf
  std::vector<std::string> options;     // option names (no dashes) that only this model reads (cf: uses_cf)
  std::string element_count_attribute;  // root attribute of ToolBuild::n_tool_elements
  std::function<ToolBuild(const ToolContext&)> build;
  // Root attributes of the options the model owns (may be empty).
  std::function<void(RunWriter&, const Options&)> write_attributes;

  std::string run_label(double cf) const;                            // "SPH.NO.F", "FE CF=0.17"
  std::string progress_label(double cf) const;                       // "sph", "fem cf=0.17"
  std::string file_stem(const std::string& scene, double cf) const;  // "orthogonal_fem_cf0.17"
  bool owns(const std::string& option) const;  // listed in `options`, or "cf" with uses_cf
};

// Tool models by name, in registration order. Entries keep their address when others are added.
class ToolRegistry {
 public:
  // Throws std::invalid_argument for an empty, duplicate or reserved ("all") name or a missing factory.
  ToolRegistry& add(ToolModel m);
  const ToolModel* find(const std::string& name) const;  // nullptr when unknown
  const std::deque<ToolModel>& models() const { return models_; }
  std::vector<std::string> names() const;
  // The models `choice` (a name or "all") runs, in run order; empty for an unknown name.
  std::vector<const ToolModel*> chosen(const std::string& choice) const;

 private:
  std::deque<ToolModel> models_;
};

// The table of the built-in tool models (sph, fem).
const ToolRegistry& builtin_tool_models();

// Builds the tool of one planned run: places the scene's profile (see ToolContext) and calls the
// run's model.
ToolBuild make_tool(const Options& opt, const PlannedRun& plan, const SceneSetup& scene,
                    const cc::sph::ElasticPlastic& mat, cc::sph::Particles& p);

}  // namespace cc::drivers
