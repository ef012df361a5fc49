// Johnson-Cook plasticity, adiabatic heating and JC damage (sph/material_jc.hpp, issue 8).
// Every tolerance states why it is what it is.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "drivers/output_h5.hpp"
#include "sph/material.hpp"
#include "sph/material_jc.hpp"
#include "sph/rigid_motion.hpp"
#include "sph/solver.hpp"
#include "sph/sph_tool.hpp"

using namespace cc::sph;

namespace {

const ElasticPlastic kAl{};  // E 73 GPa, nu 0.33, rho0 2700 (paper Table 2)

struct Trial { double sxx, syy, sxy, szz; };

// Deviatoric trial states (trace 0) well past yield: pure shear, plane-strain compression, mixed.
std::vector<Trial> trial_states() {
  return {{0, 0, 600e6, 0},
          {-700e6, 350e6, 0, 350e6},
          {900e6, -300e6, 400e6, -600e6},
          {380e6, -190e6, 50e6, -190e6},  // just past A
          {2.0e9, -1.0e9, 1.2e9, -1.0e9}};
}

// Compressed block (as bench/bench_solver.cpp): n x n aluminium particles pushed at 20 m/s by an SPH
// wall against 3 fixed columns; plasticity is active at the wall within ~100 steps.
struct Block {
  std::unique_ptr<Solver> s;
  std::unique_ptr<SphTool> wall;
  Block(const SolverConfig& cfg, int n, const std::vector<double>* damage0 = nullptr) {
    const double dx = 1e-5, h = cfg.h_over_dx * dx;
    s = std::make_unique<Solver>(cfg, kAl, dx, -10 * dx, (n + 10) * dx, -10 * dx, (n + 10) * dx);
    auto& p = s->particles();
    const double m = kAl.rho0 * dx * dx;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n + 3; ++i)
        p.add((i + 0.5) * dx, (j + 0.5) * dx, m, kAl.rho0, i >= n ? Body::Fixed : Body::Workpiece);
    std::vector<double> X, Y;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < 3; ++i) {
        X.push_back(-(i + 0.5) * dx);
        Y.push_back((j + 0.5) * dx);
      }
    wall = std::make_unique<SphTool>(X, Y, RigidMotion::translation(20.0, 0.0, 20 * h / kAl.c_p_wave()), m,
                                     kAl.rho0, dx, h, p);
    s->add_tool(wall.get());
    if (damage0) {
      p.damage.assign(damage0->begin(), damage0->end());
      p.damage.resize(p.size(), 0.0);  // the tool particles were appended after the block
    }
    s->initialize();
  }
};

}  // namespace

TEST(JohnsonCookFlowStress, MatchesTheFormulaAndCsvDefaults) {
  const JohnsonCookParams jc;  // defaults of validation/data/materials.csv
  EXPECT_EQ(jc.A, 352e6);
  EXPECT_EQ(jc.B, 440e6);
  EXPECT_EQ(jc.n, 0.42);
  EXPECT_EQ(jc.C, 0.0083);
  EXPECT_EQ(jc.m, 1.0);
  EXPECT_EQ(jc.epsdot0, 1.0);
  EXPECT_DOUBLE_EQ(jc.T_melt, 793.15);
  EXPECT_DOUBLE_EQ(jc.T_room, 298.15);
  EXPECT_EQ(jc.c_p, 875.0);
  EXPECT_EQ(jc.chi, 0.9);
  // eps 0.5, rate 1e4/s, T* = 0.2; hand value; 1e-14 relative: a few roundings of pow/log.
  const double T = jc.T_room + 0.2 * (jc.T_melt - jc.T_room);
  const double expect = (352e6 + 440e6 * std::pow(0.5, 0.42)) * (1 + 0.0083 * std::log(1e4)) * 0.8;
  EXPECT_NEAR(jc.flow_stress(0.5, 1e4, T), expect, 1e-14 * expect);
  // rate below epsdot0: the max(., 1) guard, no softening of the rate term
  EXPECT_EQ(jc.flow_stress(0.0, 0.1, jc.T_room), 352e6);
  // T* clamps: above melt the flow stress is 0, below room it is the room value
  EXPECT_EQ(jc.flow_stress(0.1, 0.0, 2000.0), 0.0);
  EXPECT_EQ(jc.flow_stress(0.1, 0.0, 100.0), jc.flow_stress(0.1, 0.0, jc.T_room));
}

// Single point: the return satisfies the consistency condition and lands on the yield surface of
// the converged state to 1e-8 sigma_y (the stopping rule, docs/numerics.md §2.6) in a few iterations.
TEST(JohnsonCookReturn, LandsOnYieldSurfaceInFewIterations) {
  const JohnsonCookParams jc;
  const double G = kAl.G();
  int max_iter = 0, total_iter = 0, count = 0;
  for (double dt : {1e-9, 1e-6, 1e-2}) {        // d/dt from far above to below epsdot0
    for (double eps0 : {0.0, 1e-4, 0.3, 2.0}) {  // includes the singular eps^(n-1) at eps_p = 0
      for (double T : {jc.T_room, 450.0, 700.0}) {
        for (const Trial& tr : trial_states()) {
          double sxx = tr.sxx, syy = tr.syy, sxy = tr.sxy, szz = tr.szz;
          const double seq_tr = von_mises(sxx, syy, sxy, szz);
          const JcReturn r = radial_return_jc(jc, G, dt, eps0, T, sxx, syy, sxy, szz);
          if (seq_tr <= jc.flow_stress(eps0, 0.0, T)) {
            EXPECT_EQ(r.d_eps, 0.0);
            continue;
          }
          const double sy = jc.flow_stress(eps0 + r.d_eps, r.d_eps / dt, T);  // independent evaluation
          ASSERT_GT(r.d_eps, 0.0);
          EXPECT_LE(r.d_eps, seq_tr / (3 * G));
          // consistency f(d) = sigma_eq_tr - 3G d - sigma_y(d) = 0 to 1e-8 sigma_y (stopping rule)
          EXPECT_LT(std::abs(seq_tr - 3 * G * r.d_eps - sy), 1e-8 * sy)
              << "dt " << dt << " eps " << eps0 << " T " << T << " seq " << seq_tr;
          // the returned deviator is on the yield surface (1e-13: it is scaled to it, round-off only)
          EXPECT_NEAR(von_mises(sxx, syy, sxy, szz), sy, 1e-13 * sy);
          EXPECT_NEAR(sxx + syy + szz, 0.0, 1e-6);  // radial: the trace stays 0 (round-off of 1e9 Pa terms)
          EXPECT_LE(r.iterations, 8);
          max_iter = std::max(max_iter, r.iterations);
          total_iter += r.iterations;
          ++count;
        }
      }
    }
  }
  ASSERT_GT(count, 100);
  std::printf("[ JC return ] %d plastic states: max %d, mean %.2f Newton iterations\n", count, max_iter,
              static_cast<double>(total_iter) / count);
  RecordProperty("max_iterations", max_iter);
}

// B = C = m = 0, A = 440 MPa is the perfectly plastic material: bitwise identical returns (the
// same arithmetic: d0 = (seq - sy)/(3G) already satisfies |f| < 1e-8 sy, and S *= sy/seq).
TEST(JohnsonCookReturn, ReducesToPerfectPlasticityBitwise) {
  JohnsonCookParams jc;
  jc.A = 440e6;
  jc.B = jc.C = jc.m = 0.0;
  const double G = kAl.G();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.5e9, 1.5e9);
  int plastic = 0;
  for (int k = 0; k < 10000; ++k) {
    const double a = u(rng), b = u(rng), c = u(rng);
    double s1[4] = {a, b, c, -a - b}, s2[4] = {a, b, c, -a - b};
    const double d_epp = radial_return_perfect(G, 440e6, s1[0], s1[1], s1[2], s1[3]);
    const JcReturn r = radial_return_jc(jc, G, 1e-8, 0.37, 600.0, s2[0], s2[1], s2[2], s2[3]);
    ASSERT_EQ(d_epp, r.d_eps);
    for (int q = 0; q < 4; ++q) ASSERT_EQ(s1[q], s2[q]);
    plastic += d_epp > 0;
  }
  EXPECT_GT(plastic, 5000);
}

// The same at solver level: 150 steps of the compressed block, EPP vs JC(A 440, B = C = m = 0),
// every stress, strain and position bitwise equal; only JC carries (and heats) T.
TEST(JohnsonCookSolver, ReducedJcRunEqualsEppRunBitwise) {
  SolverConfig epp;
  SolverConfig jcc;
  jcc.material = MaterialModel::JohnsonCook;
  jcc.jc.A = 440e6;
  jcc.jc.B = jcc.jc.C = jcc.jc.m = 0.0;
  Block a(epp, 16), b(jcc, 16);
  for (int k = 0; k < 150; ++k) {
    a.s->step();
    b.s->step();
  }
  const auto& pa = a.s->particles();
  const auto& pb = b.s->particles();
  ASSERT_EQ(pa.size(), pb.size());
  double eps_max = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa.x[i], pb.x[i]);
    ASSERT_EQ(pa.vx[i], pb.vx[i]);
    ASSERT_EQ(pa.sxx[i], pb.sxx[i]);
    ASSERT_EQ(pa.sxy[i], pb.sxy[i]);
    ASSERT_EQ(pa.eps_p[i], pb.eps_p[i]);
    eps_max = std::max(eps_max, pa.eps_p[i]);
  }
  EXPECT_GT(eps_max, 1e-4) << "the block must have yielded for the comparison to mean anything";
  // memory: EPP allocates no temperature, rate or damage; JC allocates T and epsdot_p only
  EXPECT_EQ(pa.T.capacity(), 0u);
  EXPECT_EQ(pa.epsdot_p.capacity(), 0u);
  EXPECT_EQ(pa.damage.capacity(), 0u);
  EXPECT_EQ(pb.T.size(), pb.size());
  EXPECT_EQ(pb.epsdot_p.size(), pb.size());
  EXPECT_EQ(pb.damage.capacity(), 0u);
  EXPECT_GT(b.s->memory_bytes(), a.s->memory_bytes());
  std::printf("[ memory ] EPP %zu B, JC %zu B for %zu particles\n", a.s->memory_bytes(), b.s->memory_bytes(),
              pa.size());
}

// Adiabatic heating on a single point: dT = chi sigma_y d_eps / (rho c_p), and 167.6 K per unit strain
// at 440 MPa (docs/numerics.md §2.7).
TEST(JohnsonCookHeating, SinglePointRiseEqualsPlasticWorkOverHeatCapacity) {
  const JohnsonCookParams jc;
  double s[4] = {-900e6, 450e6, 300e6, 450e6};
  const double T0 = jc.T_room, rho = 2712.0, dt = 1e-8;
  const JcReturn r = radial_return_jc(jc, kAl.G(), dt, 0.2, T0, s[0], s[1], s[2], s[3]);
  ASSERT_GT(r.d_eps, 0.0);
  const double dT = adiabatic_temperature_rise(jc, r.sigma_y, r.d_eps, rho);
  const double expect = 0.9 * jc.flow_stress(0.2 + r.d_eps, r.d_eps / dt, T0) * r.d_eps / (rho * 875.0);
  EXPECT_NEAR(dT, expect, 1e-14 * expect);  // same formula, independent sigma_y evaluation: round-off
  EXPECT_NEAR(adiabatic_temperature_rise(jc, 440e6, 1.0, 2700.0), 167.619, 1e-3);  // docs/numerics.md §2.7
}

// ... and inside the solver: over one step every plastic particle heats by exactly that amount, with
// sigma_y of its converged state and the start-of-step temperature; elastic ones do not heat.
TEST(JohnsonCookHeating, SolverStepHeatsEachParticleByItsPlasticWork) {
  SolverConfig cfg;
  cfg.material = MaterialModel::JohnsonCook;
  Block b(cfg, 16);
  auto& p = b.s->particles();
  for (int k = 0; k < 120; ++k) b.s->step();
  const std::vector<double> T0(p.T.begin(), p.T.end()), e0(p.eps_p.begin(), p.eps_p.end());
  b.s->step();
  int plastic = 0;
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body_of(i) == Body::Tool) continue;
    if (p.eps_p[i] == e0[i]) {
      EXPECT_EQ(p.T[i], T0[i]);
      EXPECT_EQ(p.epsdot_p[i], 0.0);
      continue;
    }
    ++plastic;
    // the step's increment, d = epsdot_p dt (two roundings); the difference of the accumulated
    // strains agrees with it only to eps_p/d * 1e-16 (cancellation), checked loosely
    const double de = p.epsdot_p[i] * b.s->dt();
    EXPECT_NEAR(p.eps_p[i] - e0[i], de, 1e-12 * std::max(1.0, p.eps_p[i]));
    const double sy = cfg.jc.flow_stress(p.eps_p[i], p.epsdot_p[i], T0[i]);
    const double expect = 0.9 * sy * de / (p.rho[i] * 875.0);
    // 1e-12 relative: same formula with an independent sigma_y; round-off of pow/log and of d
    // 1e-12 relative (independent sigma_y: pow/log round-off) plus 4 ulp of T ~ 300 K: T_new - T0
    // cancels (dT down to 1e-7 K here against T ~ 298 K with ulp 6e-14 K)
    const double tol = 1e-12 * expect + 4.0 * std::numeric_limits<double>::epsilon() * p.T[i];
    EXPECT_NEAR(p.T[i] - T0[i], expect, tol) << "particle " << i;
    worst = std::max(worst, std::abs((p.T[i] - T0[i]) - expect) / tol);
  }
  EXPECT_GT(plastic, 5);
  std::printf("[ heating ] %d plastic particles, worst error %.2f of the tolerance\n", plastic, worst);
}

// Damage on a prescribed strain path at constant triaxiality, rate and temperature: D = eps / eps_f
// with eps_f from the JC formula written out by hand.
TEST(JohnsonCookDamage, AccumulatesAsTheFormulaOnAConstantTriaxialityPath) {
  const JohnsonCookParams jc;
  const JcDamageParams jd;  // 0.13, 0.13, -1.5, 0.011, 0
  struct Path { double triax, rate, T; };
  for (const Path& path : {Path{1.0 / 3.0, 1e4, jc.T_room}, Path{-1.0 / 3.0, 1e4, 450.0},
                           Path{0.0, 0.5, 600.0}, Path{2.0 / 3.0, 3e5, 350.0}}) {
    const double sigma_eq = 500e6, p = -path.triax * sigma_eq;  // sigma_m = -p
    const double ef = (0.13 + 0.13 * std::exp(-1.5 * path.triax)) *
                      (1.0 + 0.011 * std::log(std::max(path.rate, 1.0))) * (1.0 + 0.0 * jc.t_star(path.T));
    double D = 0.0, eps = 0.0;
    const double de = 1e-4;
    int steps = 0;
    while (D < 1.0) {
      D += jc_damage_increment(jd, jc, de, path.rate, p, sigma_eq, path.T);
      eps += de;
      ++steps;
      // D = eps/eps_f along the path; 1e-12: summation of up to ~1e4 equal terms
      ASSERT_NEAR(D, eps / ef, 1e-12) << "triax " << path.triax << " step " << steps;
    }
    // failure after eps_f / de increments (the step that crosses D = 1)
    EXPECT_EQ(steps, static_cast<int>(std::ceil(ef / de - 1e-9)));
    std::printf("[ damage ] triax %+.3f rate %.0e/s: eps_f = %.5f, failed after %d increments\n", path.triax,
                path.rate, ef, steps);
  }
  // D5 enters through T*: (1 + D5 T*) with T* = 0.5
  JcDamageParams jd5 = jd;
  jd5.D5 = 0.6;
  const double Th = jc.T_room + 0.5 * (jc.T_melt - jc.T_room);
  EXPECT_NEAR(jc_damage_increment(jd5, jc, 1.0, 0.0, 0.0, 1.0, Th) * (0.26 * 1.3), 1.0, 1e-14);
}

// Failed material in the solver: S = 0 and no tension; intact neighbours keep working; damage grows
// only where there is plastic flow.
TEST(JohnsonCookDamage, FailedParticlesCarryNoDeviatorNoTension) {
  SolverConfig cfg;
  cfg.material = MaterialModel::JohnsonCook;
  cfg.damage = DamageModel::JohnsonCook;
  const int n = 16;
  std::vector<double> d0(static_cast<std::size_t>(n * (n + 3)), 0.0);
  for (std::size_t i = 0; i < d0.size(); i += 7) d0[i] = 1.0;  // every 7th particle failed at the start
  Block b(cfg, n, &d0);
  auto& p = b.s->particles();
  ASSERT_EQ(p.damage.size(), p.size());
  for (int k = 0; k < 150; ++k) {
    b.s->step();
    for (std::size_t i = 0; i < d0.size(); ++i)
      if (p.damage[i] >= 1.0) {
        ASSERT_EQ(p.sxx[i], 0.0);
        ASSERT_EQ(p.syy[i], 0.0);
        ASSERT_EQ(p.sxy[i], 0.0);
        ASSERT_EQ(p.szz[i], 0.0);
        ASSERT_GE(p.p[i], 0.0);
      }
  }
  double dmax_intact = 0;
  for (std::size_t i = 0; i < d0.size(); ++i) {
    if (d0[i] >= 1.0) continue;
    if (p.eps_p[i] == 0.0) {
      EXPECT_EQ(p.damage[i], 0.0);
    }
    dmax_intact = std::max(dmax_intact, p.damage[i]);
  }
  EXPECT_GT(dmax_intact, 0.0);
}

// End to end: a short, coarse orthogonal run with --material jc completes and writes T_K in every
// frame, at or above room temperature, heated somewhere; EPP frames have no T_K.
TEST(JohnsonCookEndToEnd, CoarseOrthogonalRunWritesTemperature) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(CC_BINARY_DIR) / "test-output" / "material_jc_e2e";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bin = std::string(CC_BINARY_DIR) + "/drivers/cutcompare";
  auto run = [&](const std::string& args) {
    const std::string cmd = bin + " --scene orthogonal --resolution 4 --length-mm 1.2 --height-mm 0.8 "
                                  "--ramp-us 2 --frames 2 --quiet --threads 2 " + args + " > /dev/null";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  const std::string jc = (dir / "jc.h5").string(), epp = (dir / "epp.h5").string();
  ASSERT_EQ(run("--tool sph --t-end-ms 0.012 --material jc --damage jc --out " + jc), 0);
  ASSERT_EQ(run("--tool sph --t-end-ms 0.004 --out " + epp), 0);
  cc::drivers::RunReader r(jc);
  EXPECT_EQ(r.attribute_string("status"), "completed");
  EXPECT_EQ(r.attribute_string("material"), "jc");
  EXPECT_EQ(r.attribute_string("damage"), "jc");
  EXPECT_EQ(r.attribute_double("jc_A_Pa"), 352e6);
  const auto frames = r.frame_groups();
  ASSERT_EQ(frames.size(), 3u);  // the t = 0 frame and --frames 2
  double tmax = 0;
  for (const auto& f : frames) {
    const auto T = r.read_doubles("/frames/" + f + "/T_K");
    const auto x = r.read_doubles("/frames/" + f + "/eps_p");
    ASSERT_EQ(T.size(), x.size());
    ASSERT_EQ(r.read_doubles("/frames/" + f + "/damage").size(), x.size());
    for (double t : T) {
      ASSERT_TRUE(std::isfinite(t));
      ASSERT_GE(t, 298.15 - 1e-9);
      tmax = std::max(tmax, t);
    }
  }
  EXPECT_GT(tmax, 298.15 + 1.0) << "the primary shear zone must heat";
  std::printf("[ e2e ] max T = %.1f K\n", tmax);
  cc::drivers::RunReader e(epp);
  EXPECT_EQ(e.attribute_string("material"), "epp");
  EXPECT_THROW(e.read_doubles("/frames/" + e.frame_groups().back() + "/T_K"), std::exception);
}
