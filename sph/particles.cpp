#include "sph/particles.hpp"

#include "sph/particle_fields.hpp"

#include <algorithm>

namespace cc::sph {

std::size_t Particles::add(double px, double py, double mass, double density, Body b) {
  for (const ParticleField& f : kParticleFields)
    if (!f.optional) (this->*f.member).push_back(0.0);  // optional fields stay empty (particles.hpp)
  const std::size_t i = x.size() - 1;
  x[i] = px;
  y[i] = py;
  rho[i] = density;
  m[i] = mass;
  body.push_back(static_cast<std::uint8_t>(b));
  return i;
}

std::size_t Particles::add(double px, double py, double pz, double mass, double density, Body b) {
  const std::size_t i = add(px, py, mass, density, b);
  z.push_back(pz);
  for (Field* f : {&vz, &sxz, &syz, &az}) f->push_back(0.0);
  return i;
}

std::size_t Particles::count(Body b) const {
  return static_cast<std::size_t>(
      std::count(body.begin(), body.end(), static_cast<std::uint8_t>(b)));
}

}  // namespace cc::sph
