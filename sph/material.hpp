#pragma once
// Constitutive update for the workpiece: linear equation of state, Jaumann stress rate in plane
// strain, von Mises radial return (elastic - perfectly plastic). SI units.
#include <cmath>

namespace cc::sph {

struct ElasticPlastic {
  double E = 73e9;        // Young's modulus [Pa] (paper Table 2)
  double nu = 0.33;       // Poisson ratio [-]
  double rho0 = 2700.0;   // reference density [kg/m^3]
  double sigma_y = 440e6; // yield stress [Pa]

  double G() const { return E / (2.0 * (1.0 + nu)); }               // shear modulus [Pa]
  double K() const { return E / (3.0 * (1.0 - 2.0 * nu)); }         // bulk modulus [Pa]
  double c_bulk() const { return std::sqrt(K() / rho0); }            // sqrt(K/rho0) [m/s]
  double c_p_wave() const { return std::sqrt((K() + 4.0 * G() / 3.0) / rho0); }  // [m/s]
};

// Linear EOS p = K (rho/rho0 - 1), docs/numerics.md §2.4.
inline double pressure_linear(double K, double rho0, double rho) { return K * (rho / rho0 - 1.0); }

struct StressRate { double xx, yy, xy, zz; };

// Jaumann rate dS/dt = 2G dev(D) + W S - S W in plane strain, docs/numerics.md §2.5 (Dzz = 0).
// L = velocity gradient, L_ab = dv_a/dx_b.
inline StressRate jaumann_rate(double G, double Lxx, double Lxy, double Lyx, double Lyy,
                               double sxx, double syy, double sxy) {
  const double trD = Lxx + Lyy;
  const double Dxy = 0.5 * (Lxy + Lyx);
  const double Wxy = 0.5 * (Lxy - Lyx);
  StressRate r;
  r.xx = 2.0 * G * (Lxx - trD / 3.0) + 2.0 * Wxy * sxy;
  r.yy = 2.0 * G * (Lyy - trD / 3.0) - 2.0 * Wxy * sxy;
  r.xy = 2.0 * G * Dxy + Wxy * (syy - sxx);
  r.zz = 2.0 * G * (-trD / 3.0);
  return r;
}

// von Mises equivalent stress sqrt(3/2 S:S), with the factor 2 on Sxy^2 (docs/numerics.md §2.6).
inline double von_mises(double sxx, double syy, double sxy, double szz) {
  return std::sqrt(1.5 * (sxx * sxx + syy * syy + szz * szz + 2.0 * sxy * sxy));
}

// Radial return for perfect plasticity, docs/numerics.md §2.6. Scales S onto the yield surface and returns
// the plastic strain increment (sigma_eq - sigma_y)/(3G), or 0 when the trial state is elastic.
// Branch-free (selects, multiplication by exactly 1 when elastic) so that the corrector vectorises.
inline double radial_return_perfect(double G, double sigma_y, double& sxx, double& syy, double& sxy,
                                    double& szz) {
  const double seq = von_mises(sxx, syy, sxy, szz);
  const bool plastic = !(seq <= sigma_y);
  const double f = plastic ? sigma_y / seq : 1.0;
  sxx *= f;
  syy *= f;
  sxy *= f;
  szz *= f;
  return plastic ? (seq - sigma_y) / (3.0 * G) : 0.0;
}

}  // namespace cc::sph
