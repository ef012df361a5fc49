#pragma once
// Structure-of-arrays particle storage for 2D plane-strain solid SPH. SI units, double precision.
// Forces and masses are per unit out-of-plane thickness: m [kg/m], forces [N/m].
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sph/aligned.hpp"

namespace cc::sph {

// What a particle belongs to. The numeric values are part of the output contract (`body` dataset).
enum class Body : std::uint8_t { Workpiece = 0, Fixed = 1, Tool = 2 };

struct Particles {
  // --- state ---
  Field x, y;            // position [m]
  Field vx, vy;          // velocity [m/s]
  Field rho;             // density [kg/m^3]
  Field m;               // mass per unit thickness [kg/m]
  Field sxx, syy, sxy, szz;  // deviatoric stress [Pa] (Szz carried: plane strain)
  Field p;               // pressure [Pa], compression > 0
  Field eps_p;           // equivalent plastic strain [-]
  Field e;               // specific internal energy [J/kg] (energy bookkeeping)
  std::vector<std::uint8_t> body;      // Body as integer

  // --- optional material state: EMPTY (size 0, never allocated, never updated) unless the material
  //     model needs it; Solver::initialize() sizes them (Johnson-Cook: T, epsdot_p; JC damage: damage).
  //     add() leaves them alone. Test has_temperature()/has_damage() before indexing.
  Field T;               // temperature [K]
  Field epsdot_p;        // equivalent plastic strain rate of the last step [1/s]
  Field damage;          // Johnson-Cook damage D [-]; D >= 1 = failed
  Field qdot;            // heat flow into the particle [W/m] (--thermal conduction only): the
                                       //   pair loop's conduction plus what tools add, like ax/ay

  // --- rates, evaluated once per step by the solver; tools may add accelerations ---
  Field ax, ay;          // acceleration [m/s^2]
  Field drho;            // density rate [kg/m^3/s]
  Field de;              // specific internal energy rate [W/kg]

  // --- 3D only (a Solver on a 3D domain, issue 33): EMPTY in 2D; the add() with pz sizes them. In 3D the
  //     masses are [kg] and the forces [N], not per unit thickness. Not in the field table (yet): a 3D run
  //     has no restart and no frame output so far.
  Field z, vz;           // position [m], velocity [m/s]
  Field sxz, syz;        // out-of-plane deviatoric shear stress [Pa]
  Field az;              // acceleration [m/s^2]

  std::size_t size() const { return x.size(); }
  bool has_temperature() const { return !T.empty(); }
  bool has_damage() const { return !damage.empty(); }
  bool has_heat_flow() const { return !qdot.empty(); }
  Body body_of(std::size_t i) const { return static_cast<Body>(body[i]); }

  // Appends one particle at rest with zero stress; returns its index.
  std::size_t add(double px, double py, double mass, double density, Body b);
  // The same in 3D (all particles of a 3D set are added so; mass [kg]).
  std::size_t add(double px, double py, double pz, double mass, double density, Body b);
  // Number of particles of a given body.
  std::size_t count(Body b) const;
};

}  // namespace cc::sph
