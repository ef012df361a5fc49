#pragma once
// Constitutive update for the workpiece: linear equation of state, Jaumann stress rate (plane strain and
// 3D), von Mises radial return (elastic - perfectly plastic). SI units.
#include <cmath>

#include "sph/small_tensor.hpp"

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

// The deviatoric stress S a particle carries (issue 33): plane strain (Dim = 2) the in-plane xx, yy, xy and the
// out-of-plane zz (S_xz = S_yz = 0); 3D all six. Its rate has the same components.
template <int Dim> struct Deviator;
template <> struct Deviator<2> { double xx, yy, xy, zz; };
template <> struct Deviator<3> { double xx, yy, zz, xy, xz, yz; };
using StressRate = Deviator<2>;

// Jaumann rate dS/dt = 2G dev(D) + W S - S W, docs/numerics.md §2.5, D = (L + L^T)/2, W = (L - L^T)/2,
// L = velocity gradient, L_ab = dv_a/dx_b. Dim = 2 is plane strain (L_az = L_za = 0, so D_zz = 0 and only the
// in-plane spin W_xy acts); it is the 3D expression with those zeros, written out.
template <int Dim>
inline Deviator<Dim> jaumann_rate(double G, const TensorT<double, Dim>& L, const Deviator<Dim>& S) {
  if constexpr (Dim == 2) {
    const double trD = L.xx + L.yy;
    const double Dxy = 0.5 * (L.xy + L.yx);
    const double Wxy = 0.5 * (L.xy - L.yx);
    Deviator<2> r;
    r.xx = 2.0 * G * (L.xx - trD / 3.0) + 2.0 * Wxy * S.xy;
    r.yy = 2.0 * G * (L.yy - trD / 3.0) - 2.0 * Wxy * S.xy;
    r.xy = 2.0 * G * Dxy + Wxy * (S.yy - S.xx);
    r.zz = 2.0 * G * (-trD / 3.0);
    return r;
  } else {
    const double trD = L.xx + L.yy + L.zz;
    const double Dxy = 0.5 * (L.xy + L.yx), Dxz = 0.5 * (L.xz + L.zx), Dyz = 0.5 * (L.yz + L.zy);
    const double Wxy = 0.5 * (L.xy - L.yx), Wxz = 0.5 * (L.xz - L.zx), Wyz = 0.5 * (L.yz - L.zy);
    Deviator<3> r;
    r.xx = 2.0 * G * (L.xx - trD / 3.0) + 2.0 * (Wxy * S.xy + Wxz * S.xz);
    r.yy = 2.0 * G * (L.yy - trD / 3.0) + 2.0 * (Wyz * S.yz - Wxy * S.xy);
    r.zz = 2.0 * G * (L.zz - trD / 3.0) - 2.0 * (Wxz * S.xz + Wyz * S.yz);
    r.xy = 2.0 * G * Dxy + Wxy * (S.yy - S.xx) + Wxz * S.yz + Wyz * S.xz;
    r.xz = 2.0 * G * Dxz + Wxz * (S.zz - S.xx) + Wxy * S.yz - Wyz * S.xy;
    r.yz = 2.0 * G * Dyz + Wyz * (S.zz - S.yy) - Wxy * S.xz - Wxz * S.xy;
    return r;
  }
}
// The plane-strain rate on components (the pair loops' form).
inline StressRate jaumann_rate(double G, double Lxx, double Lxy, double Lyx, double Lyy,
                               double sxx, double syy, double sxy) {
  return jaumann_rate<2>(G, Tensor2T<double>{Lxx, Lxy, Lyx, Lyy}, Deviator<2>{sxx, syy, sxy, 0.0});
}

// von Mises equivalent stress sqrt(3/2 S:S), each shear component counted twice (docs/numerics.md §2.6).
template <int Dim>
inline double von_mises(const Deviator<Dim>& S) {
  if constexpr (Dim == 2) {
    return std::sqrt(1.5 * (S.xx * S.xx + S.yy * S.yy + S.zz * S.zz + 2.0 * S.xy * S.xy));
  } else {
    return std::sqrt(1.5 * (S.xx * S.xx + S.yy * S.yy + S.zz * S.zz +
                            2.0 * (S.xy * S.xy + S.xz * S.xz + S.yz * S.yz)));
  }
}
inline double von_mises(double sxx, double syy, double sxy, double szz) {
  return von_mises<2>(Deviator<2>{sxx, syy, sxy, szz});
}

// S *= f, every component a Dim-D particle carries (the radial returns' scaling onto the yield surface).
template <int Dim>
inline void scale_deviator(Deviator<Dim>& S, double f) {
  S.xx *= f;
  S.yy *= f;
  S.xy *= f;
  S.zz *= f;
  if constexpr (Dim == 3) {
    S.xz *= f;
    S.yz *= f;
  }
}

// Radial return for perfect plasticity, docs/numerics.md §2.6. Scales S onto the yield surface and returns
// the plastic strain increment (sigma_eq - sigma_y)/(3G), or 0 when the trial state is elastic.
// Branch-free (selects, multiplication by exactly 1 when elastic) so that the corrector vectorises.
template <int Dim>
inline double radial_return_perfect(double G, double sigma_y, Deviator<Dim>& S) {
  const double seq = von_mises<Dim>(S);
  const bool plastic = !(seq <= sigma_y);
  scale_deviator<Dim>(S, plastic ? sigma_y / seq : 1.0);
  return plastic ? (seq - sigma_y) / (3.0 * G) : 0.0;
}
inline double radial_return_perfect(double G, double sigma_y, double& sxx, double& syy, double& sxy,
                                    double& szz) {
  Deviator<2> S{sxx, syy, sxy, szz};
  const double d = radial_return_perfect<2>(G, sigma_y, S);
  sxx = S.xx;
  syy = S.yy;
  sxy = S.xy;
  szz = S.zz;
  return d;
}

}  // namespace cc::sph
