#pragma once
// Structure-of-arrays particle storage for 2D plane-strain solid SPH. SI units, double precision.
// Forces and masses are per unit out-of-plane thickness: m [kg/m], forces [N/m].
#include <cstddef>
#include <cstdint>
#include <vector>

namespace cc::sph {

// What a particle belongs to. The numeric values are part of the output contract (`body` dataset).
enum class Body : std::uint8_t { Workpiece = 0, Fixed = 1, Tool = 2 };

struct Particles {
  // --- state ---
  std::vector<double> x, y;            // position [m]
  std::vector<double> vx, vy;          // velocity [m/s]
  std::vector<double> rho;             // density [kg/m^3]
  std::vector<double> m;               // mass per unit thickness [kg/m]
  std::vector<double> sxx, syy, sxy, szz;  // deviatoric stress [Pa] (Szz carried: plane strain)
  std::vector<double> p;               // pressure [Pa], compression > 0
  std::vector<double> eps_p;           // equivalent plastic strain [-]
  std::vector<double> e;               // specific internal energy [J/kg] (energy bookkeeping)
  std::vector<std::uint8_t> body;      // Body as integer

  // --- optional material state: EMPTY (size 0, never allocated, never updated) unless the material
  //     model needs it; Solver::initialize() sizes them (Johnson-Cook: T, epsdot_p; JC damage: damage).
  //     add() leaves them alone. Test has_temperature()/has_damage() before indexing.
  std::vector<double> T;               // temperature [K]
  std::vector<double> epsdot_p;        // equivalent plastic strain rate of the last step [1/s]
  std::vector<double> damage;          // Johnson-Cook damage D [-]; D >= 1 = failed
  std::vector<double> qdot;            // heat flow into the particle [W/m] (--thermal conduction only): the
                                       //   pair loop's conduction plus what tools add, like ax/ay

  // --- rates, evaluated once per step by the solver; tools may add accelerations ---
  std::vector<double> ax, ay;          // acceleration [m/s^2]
  std::vector<double> drho;            // density rate [kg/m^3/s]
  std::vector<double> de;              // specific internal energy rate [W/kg]

  std::size_t size() const { return x.size(); }
  bool has_temperature() const { return !T.empty(); }
  bool has_damage() const { return !damage.empty(); }
  bool has_heat_flow() const { return !qdot.empty(); }
  Body body_of(std::size_t i) const { return static_cast<Body>(body[i]); }

  // Appends one particle at rest with zero stress; returns its index.
  std::size_t add(double px, double py, double mass, double density, Body b);
  // Number of particles of a given body.
  std::size_t count(Body b) const;
};

}  // namespace cc::sph
