// Cell-linked list (docs/numerics.md §1.4): neighbour sets equal to brute force, out-of-grid and NaN particles
// raise ParticleOutsideGrid (never dropped), candidate order deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "sph/neighbour_grid.hpp"
#include "one_thread.hpp"
#include "sph/neighbour_list.hpp"
#include "sph_test_util.hpp"

using namespace cc::sph;

namespace {

std::vector<std::size_t> grid_neighbours(const NeighbourGrid& g, const std::vector<double>& x,
                                         const std::vector<double>& y, std::size_t i, double s) {
  std::vector<std::size_t> out;
  g.for_each_candidate(i, [&](std::size_t j) {
    const double dx = x[i] - x[j], dy = y[i] - y[j];
    if (dx * dx + dy * dy < s * s) out.push_back(j);
  });
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::size_t> brute_neighbours(const std::vector<double>& x, const std::vector<double>& y,
                                          std::size_t i, double s) {
  std::vector<std::size_t> out;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double dx = x[i] - x[j], dy = y[i] - y[j];
    if (dx * dx + dy * dy < s * s) out.push_back(j);
  }
  return out;
}

}  // namespace

// For random particle sets (4 seeds x 3 densities, particles also on the domain edges) the grid finds
// exactly the brute-force neighbour set of every particle (no pair lost, none invented).
TEST(NeighbourGrid, MatchesBruteForce) {
  const double s = 0.1;  // support radius = cell size
  for (unsigned seed : {1u, 2u, 3u, 42u})
    for (int n : {50, 400, 3000}) {
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> ux(-0.3, 0.7), uy(0.1, 0.55);
      std::vector<double> x(n), y(n);
      for (int i = 0; i < n; ++i) {
        x[i] = ux(rng);
        y[i] = uy(rng);
      }
      x[0] = -0.3;  // exactly on the lower domain corner (inside: [xmin, xmax))
      y[0] = 0.1;
      x[1] = std::nextafter(0.7, 0.0);  // just inside the upper edge
      y[1] = std::nextafter(0.55, 0.0);
      NeighbourGrid g(-0.3, 0.7, 0.1, 0.55, s);
      g.build(x, y);
      ASSERT_EQ(g.sorted().size(), static_cast<std::size_t>(n)) << "every particle is sorted once";
      long pairs = 0;
      for (int i = 0; i < n; ++i) {
        const auto a = grid_neighbours(g, x, y, i, s), b = brute_neighbours(x, y, i, s);
        ASSERT_EQ(a, b) << "seed " << seed << " n " << n << " particle " << i;
        pairs += static_cast<long>(a.size());
      }
      EXPECT_GT(pairs, n);  // non-trivial: more than the self-pairs
    }
}

// A particle outside the domain (or exactly on its upper edge) throws ParticleOutsideGrid naming it.
TEST(NeighbourGrid, OutsideParticleThrows) {
  NeighbourGrid g(0.0, 1.0, 0.0, 1.0, 0.1);
  // The grid is ceil((xmax - xmin)/cell) cells wide: with these numbers exactly [0, 1).
  const double bad[][2] = {{-1e-9, 0.5}, {0.5, -1e-9}, {1.0 + 1e-9, 0.5}, {0.5, 1.5}, {g.xmax(), 0.5}};
  for (const auto& b : bad) {
    std::vector<double> x = {0.2, 0.4, b[0]}, y = {0.2, 0.4, b[1]};
    try {
      g.build(x, y);
      FAIL() << "no exception for (" << b[0] << ", " << b[1] << ")";
    } catch (const ParticleOutsideGrid& e) {
      EXPECT_EQ(e.particle(), 2u);
      EXPECT_EQ(e.x(), b[0]);
      EXPECT_NE(std::string(e.what()).find("particle 2"), std::string::npos) << e.what();
    }
  }
}

// A NaN or infinite coordinate is not sorted into any cell: it throws.
TEST(NeighbourGrid, NonFiniteCoordinateThrows) {
  NeighbourGrid g(0.0, 1.0, 0.0, 1.0, 0.1);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const auto& b : {std::pair{nan, 0.5}, std::pair{0.5, nan}, std::pair{inf, 0.5}, std::pair{0.5, -inf}}) {
    std::vector<double> x = {0.5, b.first}, y = {0.5, b.second};
    EXPECT_THROW(g.build(x, y), ParticleOutsideGrid);
  }
}

// Candidate order is a pure function of the positions: ascending particle index inside each cell,
// cells in a fixed order, identical after rebuilding and after a rebuild from scratch.
TEST(NeighbourGrid, DeterministicOrder) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x(2000), y(2000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  NeighbourGrid g1(0.0, 1.0, 0.0, 1.0, 0.05), g2(0.0, 1.0, 0.0, 1.0, 0.05);
  g1.build(x, y);
  const auto first = g1.sorted();
  g1.build(x, y);
  g2.build(x, y);
  EXPECT_EQ(first, g1.sorted());
  EXPECT_EQ(first, g2.sorted());
  for (int c = 0; c < g1.nx() * g1.ny(); ++c)
    for (std::uint32_t k = g1.start(c); k + 1 < g1.start(c + 1); ++k)
      EXPECT_LT(g1.sorted()[k], g1.sorted()[k + 1]) << "cell " << c;
  for (std::size_t i = 0; i < x.size(); i += 97) {
    std::vector<std::size_t> a, b;
    g1.for_each_candidate(i, [&](std::size_t j) { a.push_back(j); });
    g2.for_each_candidate(i, [&](std::size_t j) { b.push_back(j); });
    EXPECT_EQ(a, b);
  }
}

// The pair loop's thread split (NeighbourList::balanced_split): contiguous ranges that cover every
// particle once, each holding its share of the work (list entries + 8 per particle) to within one
// particle's work. Uneven lists: a dense half (radius 0.06) and a sparse half of the unit square.
TEST(NeighbourList, BalancedSplitCoversAllAndEqualisesWork) {
  std::vector<double> x, y;  // index order: sparse left half first, then the dense right half
  const NeighbourList nl = testutil::sparse_then_dense_list(x, y);
  const std::uint32_t c = 8;
  const double total = static_cast<double>(nl.total()) + c * static_cast<double>(x.size());
  for (std::size_t parts : {1u, 2u, 3u, 7u}) {
    EXPECT_EQ(nl.balanced_split(0, parts, c), 0u);
    EXPECT_EQ(nl.balanced_split(parts, parts, c), x.size());
    double max_particle = 0;
    for (std::size_t i = 0; i < x.size(); ++i) max_particle = std::max(max_particle, double(nl.count(i) + c));
    for (std::size_t k = 0; k < parts; ++k) {
      const std::size_t lo = nl.balanced_split(k, parts, c), hi = nl.balanced_split(k + 1, parts, c);
      ASSERT_LE(lo, hi);
      double w = 0;
      for (std::size_t i = lo; i < hi; ++i) w += nl.count(i) + c;
      EXPECT_NEAR(w, total / parts, max_particle) << parts << " parts, part " << k;
    }
  }
  // the dense half holds more entries per particle, so two equal-work parts do not split at n/2
  EXPECT_GT(nl.balanced_split(1, 2, c), 1500u);
}

// The 3 x 3 cells around a particle hold its neighbours within one cell size only: a list asked for a
// larger radius would miss pairs two cells apart, so the build refuses it (the Verlet list's 2h + skin
// radius once exceeded the solver's 2h cells; tests/sph/test_verlet_rebuild.cpp shows the lost pair).
TEST(NeighbourList, RefusesARadiusBeyondTheCellSize) {
  const std::vector<double> x{0.05, 0.24}, y{0.05, 0.05};  // 0.19 apart, cells 0 and 2 of size 0.1
  NeighbourGrid g(0.0, 1.0, 0.0, 1.0, 0.1);
  g.build(x, y);
  NeighbourList nl;
  const auto none = [](std::size_t, std::size_t) { return false; };
  EXPECT_THROW(nl.build(g, x.data(), y.data(), 2, 0.2, none), std::invalid_argument);
  nl.build(g, x.data(), y.data(), 2, 0.1, none);  // radius = cell size: allowed, and the pair is beyond it
  EXPECT_EQ(nl.total(), 0u);
}

// Cluster rows (PairList::Cluster): row i is exactly the sorted set of clusters j / 8 over the brute-force
// neighbours j != i within the radius that the skip rule keeps, for random points with a short last
// cluster (403 = 50 x 8 + 3), and the same rows with 1 and 2 threads and from a list rebuilt. A cluster missing from a row drops
// all of its pairs in the pair loop; one too many only costs time, so both directions are checked.
TEST(NeighbourList, ClusterRowsMatchBruteForce) {
  const double s = 0.1;
  const int n = 403;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 1.0), uy(0.0, 0.6);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) x[i] = ux(rng), y[i] = uy(rng);
  NeighbourGrid g(0.0, 1.0, 0.0, 0.6, s);
  g.build(x, y);
  const auto skip = [](std::size_t i, std::size_t j) { return i % 3 == 0 && j % 3 == 0; };  // like tool-tool
  std::vector<std::vector<std::uint32_t>> rows[3];
  for (int threads : {1, 2}) {
    const cc::test::Threads use(threads);
    NeighbourList nl;
    nl.build_clusters(g, x.data(), y.data(), n, s, skip);
    ASSERT_EQ(nl.size(), static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) rows[threads - 1].emplace_back(nl.list(i), nl.list(i) + nl.count(i));
  }
  {  // a list built before, on other positions and with another thread count, and built again: its kept
     // per-thread scratch (the rows and the marks of the clusters taken) must not leak into the new rows.
     // The first positions are all within s/4 of one point, so every row takes every cluster: the
     // scratch is as full as it gets.
    NeighbourList nl;
    std::vector<double> xs(n), ys(n);
    for (int i = 0; i < n; ++i) xs[i] = 0.5 + 0.25 * s * (x[i] - 0.5), ys[i] = 0.3 + 0.25 * s * (y[i] - 0.3);
    NeighbourGrid gs(0.0, 1.0, 0.0, 0.6, s);
    gs.build(xs, ys);
    {
      const cc::test::Threads use(2);
      nl.build_clusters(gs, xs.data(), ys.data(), n, s, skip);
    }
    const cc::test::Threads use(1);
    nl.build_clusters(g, x.data(), y.data(), n, s, skip);
    for (int i = 0; i < n; ++i) rows[2].emplace_back(nl.list(i), nl.list(i) + nl.count(i));
  }
  long entries = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<std::uint32_t> want;
    for (std::size_t j : brute_neighbours(x, y, i, s))
      if (j != static_cast<std::size_t>(i) && !skip(i, j)) want.push_back(static_cast<std::uint32_t>(j / 8));
    std::sort(want.begin(), want.end());
    want.erase(std::unique(want.begin(), want.end()), want.end());
    ASSERT_EQ(rows[0][i], want) << "particle " << i;
    ASSERT_EQ(rows[1][i], rows[0][i]) << "particle " << i << ": thread count changed the row";
    ASSERT_EQ(rows[2][i], rows[0][i]) << "particle " << i << ": a rebuilt list differs";
    entries += static_cast<long>(want.size());
  }
  EXPECT_GT(entries, n);  // non-trivial: more than one cluster per row on average
}

// 3D (issue 33): for random particles in a box (some on its faces), the 3D grid's candidates hold every
// brute-force neighbour within the cell size; the full list's rows are exactly the brute-force sets (j != i,
// the skip rule applied, in three dimensions) and the cluster rows exactly the clusters of those sets, with
// 1 and 2 threads alike. Particles outside the box in z, or a 2D build of a 3D grid, are refused.
// Checked: with dz left out of the list's distance, or the candidates taken from one z layer only, the
// first row compared differs.
TEST(NeighbourGrid3D, ListsMatchBruteForce) {
  const double s = 0.1;
  const int n = 1203;  // 150 clusters of 8 and a short one
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> ux(0.0, 0.6), uy(-0.2, 0.3), uz(0.0, 0.35);
  std::vector<double> x(n), y(n), z(n);
  for (int i = 0; i < n; ++i) x[i] = ux(rng), y[i] = uy(rng), z[i] = uz(rng);
  z[0] = 0.0;
  z[1] = std::nextafter(0.35, 0.0);
  NeighbourGrid g(0.0, 0.6, -0.2, 0.3, 0.0, 0.35, s);
  ASSERT_EQ(g.dimension(), 3);
  ASSERT_EQ(g.nz(), 4);
  g.build(x, y, z);
  const auto brute = [&](int i) {
    std::vector<std::uint32_t> out;
    for (int j = 0; j < n; ++j) {
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      if (j != i && dx * dx + dy * dy + dz * dz < s * s && !(i % 3 == 0 && j % 3 == 0))
        out.push_back(static_cast<std::uint32_t>(j));
    }
    return out;
  };
  const auto skip = [](std::size_t i, std::size_t j) { return i % 3 == 0 && j % 3 == 0; };
  std::vector<std::vector<std::uint32_t>> full[2], clusters[2];
  for (int threads : {1, 2}) {
    const cc::test::Threads use(threads);
    NeighbourList nl, nc;
    nl.build(g, x.data(), y.data(), z.data(), n, s, skip);
    nc.build_clusters(g, x.data(), y.data(), z.data(), n, s, skip);
    for (int i = 0; i < n; ++i) {
      full[threads - 1].emplace_back(nl.list(i), nl.list(i) + nl.count(i));
      clusters[threads - 1].emplace_back(nc.list(i), nc.list(i) + nc.count(i));
    }
  }
  long pairs = 0;
  for (int i = 0; i < n; ++i) {
    const std::vector<std::uint32_t> want = brute(i);
    std::vector<std::uint32_t> got = full[0][i];
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, want) << "particle " << i;
    std::vector<std::uint32_t> wc;
    for (const std::uint32_t j : want) wc.push_back(j / NeighbourList::kClusterLanes);
    wc.erase(std::unique(wc.begin(), wc.end()), wc.end());
    ASSERT_EQ(clusters[0][i], wc) << "particle " << i;
    ASSERT_EQ(full[1][i], full[0][i]) << "particle " << i << ": the list depends on the thread count";
    ASSERT_EQ(clusters[1][i], clusters[0][i]) << "particle " << i;
    pairs += static_cast<long>(want.size());
  }
  EXPECT_GT(pairs, 20 * n) << "the test should see a dense 3D cloud";
  std::vector<double> zo = z;
  zo[5] = 0.41;  // beyond the grid's zmax, 0.4 (the box rounded up to whole cells)
  EXPECT_THROW(g.build(x, y, zo), ParticleOutsideGrid);
  EXPECT_THROW(g.build(x, y), std::invalid_argument);
  NeighbourGrid g2(0.0, 0.6, -0.2, 0.3, s);
  g2.build(x, y);
  NeighbourList nl;
  EXPECT_THROW(nl.build(g2, x.data(), y.data(), z.data(), n, s, skip), std::invalid_argument);
}

// Periodic z (SolverConfig::periodic_z, docs/numerics.md §11): on a grid periodic in z with period
// Lz = 0.35 (3 layers of cells of 0.35 / 3 >= 0.1), for random particles, some of them beyond [0, Lz) in z
// (the grid takes the layer of their image), the full list's rows are exactly the brute-force sets under the
// minimum image dz - Lz rint(dz / Lz), and the cluster rows exactly their clusters. A period below 3 cells is
// refused, naming the width and the minimum.
// Checked: with the layers not wrapped (the candidates of the first and last layers taken from two layers)
// or the minimum image left out of the list's distance, the first row compared differs.
TEST(NeighbourGrid3D, PeriodicZListsMatchMinimumImage) {
  const double s = 0.1, lz = 0.35;
  const int n = 1003;
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> ux(0.0, 0.6), uy(-0.2, 0.3), uz(0.0, lz);
  std::vector<double> x(n), y(n), z(n);
  for (int i = 0; i < n; ++i) x[i] = ux(rng), y[i] = uy(rng), z[i] = uz(rng);
  z[0] = 0.0;
  z[1] = std::nextafter(lz, 0.0);
  z[2] = -0.02;      // images at 0.33 ...
  z[3] = lz + 0.01;  // ... and at 0.01
  z[4] = 3 * lz + 0.2;
  NeighbourGrid g(0.0, 0.6, -0.2, 0.3, 0.0, lz, s, true);
  ASSERT_EQ(g.nz(), 3);
  ASSERT_DOUBLE_EQ(g.period_z(), lz);
  g.build(x, y, z);
  const auto skip = [](std::size_t, std::size_t) { return false; };
  NeighbourList nl, nc;
  nl.build(g, x.data(), y.data(), z.data(), n, s, skip);
  nc.build_clusters(g, x.data(), y.data(), z.data(), n, s, skip);
  long pairs = 0, wrapped = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<std::uint32_t> want;
    for (int j = 0; j < n; ++j) {
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz0 = z[i] - z[j];
      const double dz = dz0 - lz * std::rint(dz0 / lz);
      if (j != i && dx * dx + dy * dy + dz * dz < s * s) {
        want.push_back(static_cast<std::uint32_t>(j));
        wrapped += std::abs(dz0) >= s ? 1 : 0;
      }
    }
    std::vector<std::uint32_t> got(nl.list(i), nl.list(i) + nl.count(i));
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, want) << "particle " << i;
    std::vector<std::uint32_t> wc;
    for (const std::uint32_t j : want) wc.push_back(j / NeighbourList::kClusterLanes);
    wc.erase(std::unique(wc.begin(), wc.end()), wc.end());
    ASSERT_EQ(std::vector<std::uint32_t>(nc.list(i), nc.list(i) + nc.count(i)), wc) << "particle " << i;
    pairs += static_cast<long>(want.size());
  }
  EXPECT_GT(pairs, 20 * n) << "the test should see a dense 3D cloud";
  EXPECT_GT(wrapped, n) << "the test must see many pairs across z = 0 = Lz";
  try {
    NeighbourGrid narrow(0.0, 0.6, -0.2, 0.3, 0.0, 0.29, s, true);
    FAIL() << "a period of less than 3 cells must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("periodic z"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.29"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.3"), std::string::npos) << e.what();
  }
}
