#pragma once
// Contact laws of a particle against a rigid surface (pure functions, no SPH), docs/numerics.md §6.1-§6.3.
// Conventions: n = outward unit normal of the tool surface at the nearest point; s = signed distance
// of the particle centre (< 0 inside the tool); g = s - r_c is the gap (< 0: penetration). r_c = 0
// puts the contact at the particle centre (Röthlin); r_c = dx/2 at the particle's surface.
// Forces are per unit thickness [N/m] in 2D and [N] in 3D, acting ON THE PARTICLE. Each vector law is one
// template over the vector type V (Vec2, or Vec3 for 3D, issue 33): the friction force lies in the tangent
// plane in 3D, as on the tangent line in 2D.
#include <cmath>

#include "contact/vec2.hpp"
#include "contact/vec3.hpp"

namespace cc::contact {

// gap g = s - r_c, docs/numerics.md §6.1
inline double gap(double signed_distance, double r_c) { return signed_distance - r_c; }

// penalty stiffness k = alpha m / dt^2, docs/numerics.md §6.2 (Nianfei 2009)
inline double penalty_stiffness(double alpha, double m, double dt) { return alpha * m / (dt * dt); }

// penalty normal force f_N = -alpha m g n / dt^2 for g < 0, else 0, docs/numerics.md §6.2 (Nianfei 2009)
template <class V>
inline V penalty_normal_force(double alpha, double m, double dt, double g, V n) {
  if (!(g < 0.0)) return {};
  return (-penalty_stiffness(alpha, m, dt) * g) * n;
}

// approach damping f_d = -xi 2 sqrt(k m) v_n n, only while approaching (v_n < 0), docs/numerics.md §6.2
template <class V>
inline V approach_damping_force(double xi, double k, double m, double v_n, V n) {
  if (!(v_n < 0.0) || xi == 0.0) return {};
  return (-xi * 2.0 * std::sqrt(k * m) * v_n) * n;
}

// tangential part v - (v.n) n, docs/numerics.md §6.3
template <class V>
inline V tangential_part(V v, V n) { return v - dot(v, n) * n; }

template <class V>
struct FrictionResultT {
  V force{};          // tangential force on the particle [N/m] (2D), [N] (3D)
  bool slip = false;  // true when the trial force was returned to the Coulomb limit
};
using FrictionResult = FrictionResultT<Vec2>;

// Coulomb return mapping, docs/numerics.md §6.3 (LS-DYNA style, Röthlin):
//   v_t = v_rel - (v_rel.n) n;  f_old <- f_old - (f_old.n) n;  f* = f_old - k_t v_t dt;
//   F_y = mu |f_N|;  f = f* if |f*| <= F_y (stick) else F_y f*/|f*| (slip).
// v_rel = v_particle - v_tool(p). mu = 0 returns exactly zero.
template <class V>
inline FrictionResultT<V> coulomb_return_map(V f_old, V v_rel, V n, double k_t, double dt, double mu,
                                             double fn_magnitude) {
  if (mu == 0.0) return {};
  const V v_t = tangential_part(v_rel, n);
  const V f_proj = tangential_part(f_old, n);
  const V f_trial = f_proj - (k_t * dt) * v_t;
  const double f_yield = mu * std::abs(fn_magnitude);
  const double f_mag = norm(f_trial);
  if (f_mag <= f_yield) return {f_trial, false};
  return {(f_yield / f_mag) * f_trial, true};
}

}  // namespace cc::contact
