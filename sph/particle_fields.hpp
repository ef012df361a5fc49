#pragma once
// The table of per-particle fields (issue 16 item 2): one row per double array of Particles, with its
// unit, whether a restart must carry it, its frame output name, and whether it is optional (allocated only
// when the material model needs it). Particle creation (Particles::add), the restart state
// (Solver::state_arrays), memory accounting (Solver::memory_bytes) and the frame output
// (drivers/output_h5.cpp, which also gives the XDMF attributes) all read this table, so a new field is one
// row here plus the member in sph/particles.hpp. `body` (uint8) is not a double array and is kept apart.
#include <array>
#include <vector>

#include "sph/particles.hpp"

namespace cc::sph {

struct ParticleField {
  const char* name;                       // member name; the dataset name in restart files
  Field Particles::*member;
  const char* unit;                       // SI unit ("1" = dimensionless)
  bool restart;                           // read by the next step: a restart must save it
  const char* frame_name;                 // dataset name in output frames, nullptr = not written per frame
  bool optional;                          // empty unless the material model needs it (Particles::T etc.)
};

// Frame datasets of derived or vector quantities (x_m, v_m_s, von_mises_Pa) are written by the output
// code from these fields; the rows below with a frame_name are written as they are.
inline constexpr std::array<ParticleField, 26> kParticleFields{{
    // name   member            unit        restart frame name   optional
    // kinematics
    {"x",     &Particles::x,     "m",        true,  nullptr,     false},
    {"y",     &Particles::y,     "m",        true,  nullptr,     false},
    {"vx",    &Particles::vx,    "m/s",      true,  nullptr,     false},
    {"vy",    &Particles::vy,    "m/s",      true,  nullptr,     false},
    // density and mass
    {"rho",   &Particles::rho,   "kg/m^3",   true,  "rho_kg_m3", false},
    {"m",     &Particles::m,     "kg/m",     true,  nullptr,     false},
    // deviatoric stress, pressure, plastic strain, specific internal energy
    {"sxx",   &Particles::sxx,   "Pa",       true,  nullptr,     false},
    {"syy",   &Particles::syy,   "Pa",       true,  nullptr,     false},
    {"sxy",   &Particles::sxy,   "Pa",       true,  nullptr,     false},
    {"szz",   &Particles::szz,   "Pa",       true,  nullptr,     false},
    {"p",     &Particles::p,     "Pa",       true,  "p_Pa",      false},
    {"eps_p", &Particles::eps_p, "1",        true,  "eps_p",     false},
    {"e",     &Particles::e,     "J/kg",     true,  nullptr,     false},
    // rates of the last step (the corrector of the next step starts from them)
    {"ax",    &Particles::ax,    "m/s^2",    true,  nullptr,     false},
    {"ay",    &Particles::ay,    "m/s^2",    true,  nullptr,     false},
    {"drho",  &Particles::drho,  "kg/m^3/s", true,  nullptr,     false},
    {"de",    &Particles::de,    "W/kg",     true,  nullptr,     false},
    // optional material state (Johnson-Cook, or any --thermal mode for T; sph/material_jc.hpp, sph/thermal.hpp)
    {"T",        &Particles::T,        "K",   true, "T_K",    true},
    {"epsdot_p", &Particles::epsdot_p, "1/s", true, nullptr,  true},
    {"damage",   &Particles::damage,   "1",   true, "damage", true},
    // optional heat flow (--thermal conduction; sph/thermal.hpp), the lagged rate of the temperature
    {"qdot",     &Particles::qdot,     "W/m", true, nullptr,  true},
    // 3D only (issue 33; empty in 2D, sized by the 3D Particles::add): the out-of-plane kinematics and shear
    {"z",        &Particles::z,        "m",     true, nullptr, true},
    {"vz",       &Particles::vz,       "m/s",   true, nullptr, true},
    {"sxz",      &Particles::sxz,      "Pa",    true, nullptr, true},
    {"syz",      &Particles::syz,      "Pa",    true, nullptr, true},
    {"az",       &Particles::az,       "m/s^2", true, nullptr, true},
}};

}  // namespace cc::sph
