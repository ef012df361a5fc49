#pragma once
// State of rigid wall (tool) particles, rule "extrapolated" (issue 14): the generalised wall boundary
// condition of Adami, Hu & Adams (2012, J. Comput. Phys. 231:7057, Eq. (27)) with zero body force:
//   p_w = ( sum_f p_f W_wf  -  a_w . sum_f rho_f (x_w - x_f) W_wf ) / sum_f W_wf,
// f over the wall particle's non-wall neighbours within the support 2h (workpiece and fixed
// particles), a_w the wall particle's prescribed acceleration. Then
//   p_w = max(0, p_w)             (no adhesion: the wall never pulls),
//   rho_w = rho0 (1 + p_w / K)    (inverse of the linear EOS p = K (rho/rho0 - 1)),
//   S_w = 0,                      (the wall carries no deviatoric stress)
// and a wall particle without such a neighbour has p_w = 0, rho_w = rho0. Rule "evolved" (A1, the
// default) keeps the density from the continuity equation instead (the solver's state, sph/solver.cpp).
// The rule belongs to the particle tool (SphTool::set_wall_state), which calls this through
// Tool::update_particle_state.
#include <cstddef>
#include <functional>
#include <vector>

#include "sph/tool.hpp"

namespace cc::sph {

// State rule of rigid tool particles (--sph-tool-state).
enum class ToolWallState {
  Evolved,      // rule A1: density from the continuity equation, p = max(0, K (rho/rho0 - 1)), S = 0
  Extrapolated  // Adami, Hu & Adams (2012) Eq. (27) from the non-tool neighbours, p >= 0, S = 0
};

// Adami et al. (2012) Eq. (27): p_w from the sums over the neighbours [Pa]; 0 when sum_w == 0.
inline double extrapolated_wall_pressure(double sum_pw, double sum_w, double ax, double ay, double sum_rrx_w,
                                         double sum_rry_w) {
  if (!(sum_w > 0.0)) return 0.0;
  const double p = (sum_pw - (ax * sum_rrx_w + ay * sum_rry_w)) / sum_w;
  return p > 0.0 ? p : 0.0;
}

// Wall acceleration of particle i [m/s^2] (the tool's prescribed motion).
using WallAcceleration = std::function<void(std::size_t i, double& ax, double& ay)>;

// Rewrites p, rho (and S = 0) of the wall particles first ... first + count - 1 of ctx.p (Body::Tool) from their
// non-tool neighbours in ctx.neighbours (p.p of those must be current), and the derived arrays of ctx.
// Gathers only: particle i is written by one thread, in list order, so the result does not depend on
// the thread count.
void extrapolate_wall_state(const ParticleStateContext& ctx, const WallAcceleration& accel,
                            std::size_t first, std::size_t count);

}  // namespace cc::sph
