#pragma once
// Builds the tool model of a planned run behind the one sph::Tool interface.
//   SPH tool (SPH.NO.F): 4 boundary-conforming particle layers at depths (k + 1/2) dx, spacing ~dx
//     along each face (contact/layered_fill.hpp), so every face is a straight row dx/2 inside the
//     profile; mass rho0 dx^2 (docs/numerics.md §5.2).
//   FE tool: the profile as a rigid surface mesh (FCL), penalty alpha_c = --penalty-alpha, Coulomb
//     mu = CF, contact offset r_c = dx/2, so that workpiece particle centres are held dx/2 off the
//     surface exactly like next to the SPH tool's outer layer (same effective depth of cut).
#include <cstddef>
#include <memory>

#include "drivers/options.hpp"
#include "drivers/scene.hpp"
#include "sph/material.hpp"
#include "sph/particles.hpp"
#include "sph/tool.hpp"

namespace cc::drivers {

struct ToolBuild {
  std::unique_ptr<cc::sph::Tool> tool;
  std::size_t n_tool_elements = 0;  // tool particles (SPH) or profile segments (FE)
};

ToolBuild make_tool(const Options& opt, const PlannedRun& plan, const SceneSetup& scene,
                    const cc::sph::ElasticPlastic& mat, cc::sph::Particles& p);

}  // namespace cc::drivers
