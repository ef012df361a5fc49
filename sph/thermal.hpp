#pragma once
// Heat in the workpiece and the tool, only when asked (issue 17; docs/numerics.md §2.8). A runtime switch:
//   Off        no temperature at all (EPP default): no thermal arrays, no thermal work per step;
//   Adiabatic  plastic work heats the particle where it is done, chi sigma_y d_eps / (rho c_p)
//              (docs/numerics.md §2.7; the Johnson-Cook default); nothing carries heat away;
//   Conduction adiabatic + conduction between all particles by the SPH Laplacian of Cleary & Monaghan
//              (1999, J. Comput. Phys. 148:227), with the tool's own conductivity and heat capacity on
//              SPH-tool particles, and the heat exchange of a mesh tool (interface conductance, friction heat).
// Units SI, temperatures in kelvin. Defaults and their sources: validation/data/materials.csv.
#include <algorithm>

namespace cc::sph {

enum class ThermalMode { Off, Adiabatic, Conduction };
const char* to_string(ThermalMode m);

struct ThermalParams {
  double k_wp = 121.0;       // workpiece conductivity [W/(m K)]          (csv thermal_conductivity, A2024)
  double c_wp = 875.0;       // workpiece specific heat [J/(kg K)]        (csv specific_heat, A2024)
  double chi = 0.9;          // Taylor-Quinney fraction of plastic work turned into heat [-] (csv taylor_quinney)
  double k_tool = 50.0;      // tool conductivity [W/(m K)]               (csv thermal_conductivity, tool)
  double rho_tool = 11900.0; // tool density for its heat capacity [kg/m^3] (csv rho, tool; paper Table 2)
  double c_tool = 400.0;     // tool specific heat [J/(kg K)]             (csv specific_heat, tool)
  double T0 = 298.15;        // initial temperature of workpiece and tool [K]
  double eta = 0.1;          // eta / h of the Laplacian's r^2 + eta^2 guard [-] (Cleary & Monaghan 1999: 0.1)
};

namespace pair {
// Cleary-Monaghan conductivity of a pair, 4 k_i k_j / (k_i + k_j) (Cleary & Monaghan 1999): 2k for equal
// conductivities, and the series (harmonic) value across a material interface.
inline double pair_conductivity(double k_i, double k_j) { return 4.0 * k_i * k_j / (k_i + k_j); }

// Heat flow into particle i from particle j [W/m]: the conduction equation of Cleary & Monaghan (1999)
// times m_i c_i,
//   Q_ij = V_i V_j k_ij (T_i - T_j) (r_ij . grad_i W_ij) / (r_ij^2 + eta^2),
// with r_ij . grad_i W_ij = F r^2 (F = W'(r)/r <= 0), so heat flows from hot to cold. Antisymmetric:
// Q_ji = -Q_ij exactly (the loops give j minus the same number), so conduction conserves sum m c T.
inline double conduction_heat_flow(double vol_i, double vol_j, double k_ij, double T_i, double T_j, double F,
                                   double r2, double eta2) {
  return vol_i * vol_j * k_ij * (T_i - T_j) * F * r2 / (r2 + eta2);
}
}  // namespace pair

// Temperature rise of plastic work, docs/numerics.md §2.7: dT = chi sigma_y d_eps / (rho c_p) [K].
inline double plastic_heating(double chi, double sigma_y, double d_eps, double rho, double c_p) {
  return chi * sigma_y * d_eps / (rho * c_p);
}

// Largest stable explicit step of the conduction term [s]: dt <= 0.1 rho c h^2 / k (a conservative form of
// the diffusion number limit alpha dt / h^2 <= 1/8 of Cleary & Monaghan 1999; 0.1 leaves a margin).
inline double conduction_dt_limit(double rho, double c, double k, double h) {
  return 0.1 * rho * c * h * h / k;
}

}  // namespace cc::sph
