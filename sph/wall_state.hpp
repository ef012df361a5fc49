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
// default before issue 14) keeps the density from the continuity equation instead (sph/solver.cpp).
#include <cstddef>
#include <functional>
#include <vector>

#include "sph/kernel.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/particles.hpp"

namespace cc::sph {

// Adami et al. (2012) Eq. (27): p_w from the sums over the neighbours [Pa]; 0 when sum_w == 0.
inline double extrapolated_wall_pressure(double sum_pw, double sum_w, double ax, double ay, double sum_rrx_w,
                                         double sum_rry_w) {
  if (!(sum_w > 0.0)) return 0.0;
  const double p = (sum_pw - (ax * sum_rrx_w + ay * sum_rry_w)) / sum_w;
  return p > 0.0 ? p : 0.0;
}

// Arrays the solver derives from p and rho (each indexed by particle), rewritten for wall particles.
struct WallDerived {
  double* c = nullptr;     // sound speed sqrt(K / rho) [m/s]
  double* vol = nullptr;   // m / rho [m^2]
  double* sexx = nullptr;  // S_xx - p [Pa]
  double* seyy = nullptr;  // S_yy - p [Pa]
};

// Wall acceleration of particle i [m/s^2] (the tool's prescribed motion).
using WallAcceleration = std::function<void(std::size_t i, double& ax, double& ay)>;

// Rewrites p, rho (and S = 0) of every Body::Tool particle of `p` from its non-tool neighbours in
// `nl` (p.p of those must be current), and the derived arrays. Gathers only: particle i is written
// by one thread, in list order, so the result does not depend on the thread count.
// wall_index: the indices of the Body::Tool particles, kept by the caller between calls (the set of
// tool particles does not change during a run); filled here when empty, so a step allocates nothing.
void extrapolate_wall_state(Particles& p, const NeighbourList& nl, KernelType kernel, double h, double K,
                            double rho0, const WallAcceleration& accel, const WallDerived& out,
                            std::vector<std::size_t>& wall_index);

}  // namespace cc::sph
