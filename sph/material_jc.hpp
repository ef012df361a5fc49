#pragma once
// Johnson-Cook plasticity, adiabatic heating and Johnson-Cook damage for the workpiece (docs/numerics.md §2.6,
// §2.7). The material is a runtime switch (MaterialModel, DamageModel in SolverConfig); the solver's
// corrector calls radial_return_perfect (material.hpp) for EPP and radial_return_jc (here) for JC.
//
// Flow stress (Johnson & Cook 1983), with the rate term guarded by max(., 1) (docs/numerics.md §2.6):
//   sigma_y = (A + B eps_p^n) (1 + C ln max(epsdot_p/epsdot0, 1)) (1 - T*^m),
//   T* = clamp((T - Tr)/(Tm - Tr), 0, 1).
// Convention: m = 0 switches thermal softening off (factor 1); the literal T*^0 = 1 would give
// sigma_y = 0 at every temperature, which no one means.
// Damage (Johnson & Cook 1985):
//   eps_f = (D1 + D2 exp(D3 triax)) (1 + D4 ln max(epsdot_p/epsdot0, 1)) (1 + D5 T*),
//   D += d_eps / eps_f, triax = sigma_m / sigma_eq = -p / sigma_eq.
// Failed material (D >= 1) carries no deviatoric stress and no tension: S = 0 and p = max(p, 0)
// (it still resists compression through the EOS, like the rigid-tool particles of rule A1).
//
// Default constants: A2024-T351 as listed in validation/data/materials.csv (rows jc_*,
// specific_heat, taylor_quinney). Flow-stress set: "read in public code; attribution to Mabrouki et al.
// 2008 recalled" (not checked against the original); T_melt 520 degC recalled (another source: 502 degC);
// damage D1-D5: Johnson & Cook 1985 set read in public code; c_p 875 J/(kg K) generic 2024 value;
// Taylor-Quinney 0.9 common default. SI units throughout, temperatures in kelvin.
#include <algorithm>
#include <cmath>

#include "sph/material.hpp"

namespace cc::sph {

enum class MaterialModel { ElasticPerfectlyPlastic, JohnsonCook };
enum class DamageModel { None, JohnsonCook };

const char* to_string(MaterialModel m);
const char* to_string(DamageModel d);

inline constexpr double kCelsiusToKelvin = 273.15;

struct JohnsonCookParams {
  double A = 352e6;        // initial yield stress [Pa]            (csv jc_A)
  double B = 440e6;        // hardening modulus [Pa]               (csv jc_B)
  double n = 0.42;         // hardening exponent [-]               (csv jc_n)
  double C = 0.0083;       // strain-rate coefficient [-]          (csv jc_C)
  double m = 1.0;          // thermal-softening exponent [-]; 0 = no softening (csv jc_m)
  double epsdot0 = 1.0;    // reference plastic strain rate [1/s]  (csv jc_epsdot0)
  double T_melt = 520.0 + kCelsiusToKelvin;  // melting temperature [K]  (csv jc_T_melt, 520 degC)
  double T_room = 25.0 + kCelsiusToKelvin;   // reference (room) temperature [K] (csv jc_T_room, 25 degC)
  double c_p = 875.0;      // specific heat [J/(kg K)]             (csv specific_heat)
  double chi = 0.9;        // Taylor-Quinney fraction of plastic work turned into heat [-] (csv taylor_quinney)

  // Homologous temperature T* in [0, 1].
  double t_star(double T) const { return std::clamp((T - T_room) / (T_melt - T_room), 0.0, 1.0); }
  // Thermal factor 1 - T*^m (1 when m == 0, see the header comment).
  double thermal_factor(double T) const {
    if (m == 0.0) return 1.0;
    const double ts = t_star(T);
    return m == 1.0 ? 1.0 - ts : 1.0 - std::pow(ts, m);  // m = 1 (A2024 set) without pow
  }
  // Flow stress sigma_y(eps_p, epsdot_p, T) [Pa].
  double flow_stress(double eps_p, double epsdot_p, double T) const {
    const double hard = A + B * std::pow(std::max(eps_p, 0.0), n);
    const double rate = 1.0 + C * std::log(std::max(epsdot_p / epsdot0, 1.0));
    return hard * rate * thermal_factor(T);
  }
};

struct JcDamageParams {
  double D1 = 0.13, D2 = 0.13, D3 = -1.5, D4 = 0.011, D5 = 0.0;  // csv jc_D1..jc_D5 [-]
  // Failure strain eps_f(triax, epsdot_p, T*) [-] for the rate reference epsdot0 [1/s].
  double failure_strain(double triax, double epsdot_p, double epsdot0, double t_star) const {
    return (D1 + D2 * std::exp(D3 * triax)) * (1.0 + D4 * std::log(std::max(epsdot_p / epsdot0, 1.0))) *
           (1.0 + D5 * t_star);
  }
};

// Outcome of one Johnson-Cook radial return.
struct JcReturn {
  double d_eps = 0.0;    // plastic strain increment [-] (0: elastic)
  double sigma_y = 0.0;  // flow stress at the converged state [Pa] (elastic: a lower bound, A (1 - T*^m)
                         //   when the trial stress is below it, else sigma_y(eps_p, 0, T))
  int iterations = 0;    // Newton/bisection iterations after the start value d0
  double residual = 0.0; // |f(d)| / sigma_y at exit [-]
};

// Safeguarded Newton radial return for J2 plasticity with Johnson-Cook hardening (docs/numerics.md §2.6):
//   f(d) = sigma_eq_tr - 3G d - sigma_y(eps_p + d, d/dt, T) = 0 on d in [0, sigma_eq_tr/(3G)],
//   start d0 = (sigma_eq_tr - sigma_y(eps_p, 0, T))/(3G), stop at |f| < 1e-8 sigma_y. A Newton step
//   that leaves the current bracket is replaced by bisection; f is decreasing in d, so the bracket
//   [lo, hi] with f(lo) > 0 > f(hi) shrinks every iteration. The trial deviator S is scaled onto the
//   yield surface of the converged state, S *= sigma_y/sigma_eq_tr (for B = C = 0 this is exactly the
//   perfectly plastic return). T is held at its start-of-step value. Dim: plane strain (2) or 3D (3), which
//   only sets the components of S (sph/material.hpp, Deviator).
template <int Dim>
inline JcReturn radial_return_jc(const JohnsonCookParams& jc, double G, double dt, double eps_p, double T,
                                 Deviator<Dim>& S) {
  JcReturn r;
  const double seq = von_mises<Dim>(S);
  // Cheap elastic test first (no pow): sigma_y(eps_p, 0, T) >= A (1 - T*^m) since B eps^n >= 0.
  const double therm = jc.thermal_factor(T);
  if (seq <= jc.A * therm) {
    r.sigma_y = jc.A * therm;  // a lower bound of the flow stress; exact where eps_p == 0
    return r;
  }
  const double sy0 = jc.flow_stress(eps_p, 0.0, T);
  if (seq <= sy0) {
    r.sigma_y = sy0;
    return r;
  }
  const double three_g = 3.0 * G;
  const double inv_rate0 = 1.0 / (dt * jc.epsdot0);  // d/dt/epsdot0 = d * inv_rate0
  // f(d) and f'(d)
  auto eval = [&](double d, double& sy, double& df) {
    const double e = std::max(eps_p + d, 1e-12);  // eps^(n-1) is singular at 0 for n < 1
    const double en = std::pow(e, jc.n);
    const double hard = jc.A + jc.B * en;
    const double x = d * inv_rate0;
    const double rate = x > 1.0 ? 1.0 + jc.C * std::log(x) : 1.0;
    sy = hard * rate * therm;
    const double dsy_de = jc.B * jc.n * en / e * rate * therm;
    const double dsy_dd_rate = x > 1.0 ? hard * jc.C / d * therm : 0.0;  // (1/dt) dsy/depsdot
    df = -three_g - dsy_de - dsy_dd_rate;
    return seq - three_g * d - sy;
  };
  double lo = 0.0, hi = seq / three_g;
  double d = (seq - sy0) / three_g;
  double sy = 0.0, df = 0.0;
  double f = eval(d, sy, df);
  constexpr int kMaxIter = 60;
  while (std::abs(f) > 1e-8 * sy && r.iterations < kMaxIter) {
    if (f > 0.0) lo = d; else hi = d;
    double dn = d - f / df;
    if (!(dn > lo && dn < hi)) dn = 0.5 * (lo + hi);  // safeguard: bisection inside the bracket
    if (dn == d) break;                               // bracket collapsed to round-off
    d = dn;
    f = eval(d, sy, df);
    ++r.iterations;
  }
  scale_deviator<Dim>(S, sy / seq);
  r.d_eps = d;
  r.sigma_y = sy;
  r.residual = sy > 0.0 ? std::abs(f) / sy : std::abs(f);
  return r;
}

// The plane-strain return on components (the corrector's form).
inline JcReturn radial_return_jc(const JohnsonCookParams& jc, double G, double dt, double eps_p, double T,
                                 double& sxx, double& syy, double& sxy, double& szz) {
  Deviator<2> S{sxx, syy, sxy, szz};
  const JcReturn r = radial_return_jc<2>(jc, G, dt, eps_p, T, S);
  sxx = S.xx;
  syy = S.yy;
  sxy = S.xy;
  szz = S.zz;
  return r;
}

// Damage increment d_eps / eps_f for one plastic increment (Johnson & Cook 1985), with the
// triaxiality sigma_m/sigma_eq = -p/sigma_eq (p = pressure, compression > 0; 0 where sigma_eq = 0)
// and T* of temperature T. eps_f is floored at 1e-12 so that user constants cannot divide by <= 0.
inline double jc_damage_increment(const JcDamageParams& jd, const JohnsonCookParams& jc, double d_eps,
                                  double epsdot_p, double pressure, double sigma_eq, double T) {
  const double triax = sigma_eq > 0.0 ? -pressure / sigma_eq : 0.0;
  const double ef = jd.failure_strain(triax, epsdot_p, jc.epsdot0, jc.t_star(T));
  return d_eps / std::max(ef, 1e-12);
}

// Adiabatic temperature rise from plastic work, docs/numerics.md §2.7: dT = chi sigma_y d_eps / (rho c_p) [K].
inline double adiabatic_temperature_rise(const JohnsonCookParams& jc, double sigma_y, double d_eps,
                                         double rho) {
  return jc.chi * sigma_y * d_eps / (rho * jc.c_p);
}

}  // namespace cc::sph
