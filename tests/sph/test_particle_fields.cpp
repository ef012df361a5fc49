// The per-particle field table (sph/particle_fields.hpp) is what particle creation, the restart state and
// the memory accounting read: a row missing from any of them would silently break restarts or the
// memory figure, so each use is checked against the table here.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "sph/particle_fields.hpp"
#include "sph/solver.hpp"
#include "sph_test_util.hpp"

using namespace cc::sph;

namespace {
Solver jc_block(int n) {  // a small JC block: the optional fields (T, epsdot_p, damage) are allocated
  SolverConfig cfg;
  cfg.material = MaterialModel::JohnsonCook;
  cfg.damage = DamageModel::JohnsonCook;
  const double dx = 1e-5;
  Solver s(cfg, testutil::aluminium(), dx, -5 * dx, (n + 5) * dx, -5 * dx, (n + 5) * dx);
  testutil::add_block(s.particles(), n, n, dx, 0.0, 0.0, 2700.0, Body::Workpiece);
  s.initialize();
  return s;
}
}  // namespace

TEST(ParticleFields, NamesAndFrameNamesAreUniqueAndEveryFieldHasAUnit) {
  std::set<std::string> names, frames;
  for (const ParticleField& f : kParticleFields) {
    EXPECT_TRUE(names.insert(f.name).second) << "duplicate field " << f.name;
    if (f.frame_name) {
      EXPECT_TRUE(frames.insert(f.frame_name).second) << "duplicate frame name " << f.frame_name;
    }
    EXPECT_GT(std::string(f.unit).size(), 0u) << f.name;
  }
}

// add(): every required field gets one entry (position, density and mass as given, the rest 0); the
// optional fields stay empty (never allocated for EPP).
TEST(ParticleFields, AddSizesEveryRequiredFieldAndLeavesOptionalFieldsEmpty) {
  Particles p;
  p.add(1.0, 2.0, 3.0, 4.0, Body::Tool);
  p.add(5.0, 6.0, 7.0, 8.0, Body::Workpiece);
  for (const ParticleField& f : kParticleFields) {
    const auto& v = p.*f.member;
    EXPECT_EQ(v.size(), f.optional ? 0u : 2u) << f.name;
  }
  EXPECT_EQ(p.x[1], 5.0);
  EXPECT_EQ(p.y[1], 6.0);
  EXPECT_EQ(p.m[1], 7.0);
  EXPECT_EQ(p.rho[1], 8.0);
  EXPECT_EQ(p.vx[1], 0.0);
  EXPECT_EQ(p.sxy[1], 0.0);
  EXPECT_EQ(p.body_of(0), Body::Tool);
}

// The restart state holds every field marked `restart`, once, by its table name and pointing at the array.
TEST(ParticleFields, RestartStateHoldsEveryRestartField) {
  Solver s = jc_block(6);
  const auto arrays = s.state_arrays();
  for (const ParticleField& f : kParticleFields) {
    int found = 0;
    for (const auto& [name, v] : arrays)
      if (std::string(name) == f.name) {
        ++found;
        EXPECT_EQ(v, &(s.particles().*f.member)) << f.name;
      }
    EXPECT_EQ(found, f.restart ? 1 : 0) << f.name;
  }
}

// memory_bytes() counts every field: growing one field's capacity by 1000 doubles raises it by 8000 B.
TEST(ParticleFields, MemoryAccountingCountsEveryField) {
  Solver s = jc_block(6);
  for (const ParticleField& f : kParticleFields) {
    auto& v = s.particles().*f.member;
    const std::size_t before = s.memory_bytes(), cap = v.capacity();
    v.reserve(cap + 1000);
    EXPECT_EQ(s.memory_bytes() - before, (v.capacity() - cap) * sizeof(double)) << f.name;
    EXPECT_GE(v.capacity() - cap, 1000u) << f.name;
  }
}
