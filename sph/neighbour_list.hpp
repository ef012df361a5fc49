#pragma once
// Verlet neighbour list (docs/numerics.md §1.4): for every particle the candidates j != i closer than
// 2h + skin at the time of the build, stored contiguously (CSR). Built from the cell grid, so every
// list keeps the grid's deterministic order (cell by cell, index order inside a cell). The list stays
// valid until some particle has moved more than skin/2 since the build (then two particles can
// have closed the gap by at most skin); the solver checks that every step and rebuilds.
// Storage is 64-byte aligned so that the vectorised pair loop sees the same alignment in every run.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <omp.h>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sph/aligned.hpp"
#include "sph/neighbour_grid.hpp"

namespace cc::sph {

class NeighbourList {
 public:
  // Lists, for each of the n particles, every j != i with |x_i - x_j| < radius, using `grid`
  // (already built on the same positions x, y). Pairs with skip(i, j) true are left out.
  // Two passes (count, fill) over the grid, both parallel; the layout does not depend on the
  // thread count. Allocates only when the list grows.
  template <class Skip>
  void build(const NeighbourGrid& grid, const double* x, const double* y, std::size_t n,
             double radius, Skip skip);
  // 3D (a grid built on x, y, z): the same with |x_i - x_j| in three dimensions.
  template <class Skip>
  void build(const NeighbourGrid& grid, const double* x, const double* y, const double* z, std::size_t n,
             double radius, Skip skip);
  // From a half list (each pair once, in the row of one of its two particles), the full rows of the
  // particles with row_wanted(i) true: every neighbour of i, first the j < i that hold i in their row
  // (ascending j), then i's own row; every other row is empty. One serial pass over `half` (the order,
  // and so every sum over a row, does not depend on the thread count). For consumers that need all
  // neighbours of a few particles (the extrapolated wall state of tool particles), not for pair loops.
  template <class Wanted>
  void build_full_rows(const NeighbourList& half, Wanted row_wanted);

  // Cluster rows (PairList::Cluster, docs/numerics.md §1.4): the particles are grouped into clusters of
  // kClusterLanes consecutive indices (cluster c = particles kClusterLanes c, ..., kClusterLanes (c + 1) - 1,
  // the last one possibly shorter); row i lists, ascending, the ids of the clusters that hold some
  // j != i with |x_i - x_j| < radius and !skip(i, j). A pair loop visits all lanes of a listed cluster
  // (contiguous loads, no gather) and masks the rest. One parallel pass (per-thread buffers, then a
  // copy); the rows are sets, so their content and order do not depend on the thread count.
  static constexpr std::uint32_t kClusterLanes = 8;
  template <class Skip>
  void build_clusters(const NeighbourGrid& grid, const double* x, const double* y, std::size_t n,
                      double radius, Skip skip) {
    build_clusters_impl<false>(grid, x, y, nullptr, n, radius, skip);
  }
  template <class Skip>
  void build_clusters(const NeighbourGrid& grid, const double* x, const double* y, const double* z,
                      std::size_t n, double radius, Skip skip) {
    build_clusters_impl<true>(grid, x, y, z, n, radius, skip);
  }
  // As build(), but only the rows with row_wanted(i) true are filled (the others stay empty).
  template <class Wanted, class Skip>
  void build_rows(const NeighbourGrid& grid, const double* x, const double* y, std::size_t n,
                  double radius, Wanted row_wanted, Skip skip) {
    build_rows_impl<false>(grid, x, y, nullptr, n, radius, row_wanted, skip);
  }
  template <class Wanted, class Skip>
  void build_rows(const NeighbourGrid& grid, const double* x, const double* y, const double* z, std::size_t n,
                  double radius, Wanted row_wanted, Skip skip) {
    build_rows_impl<true>(grid, x, y, z, n, radius, row_wanted, skip);
  }

  std::size_t size() const { return n_; }
  void invalidate() { n_ = 0; }  // size 0 until the next build; keeps the storage
  std::uint32_t count(std::size_t i) const { return offset_[i + 1] - offset_[i]; }
  const std::uint32_t* list(std::size_t i) const { return nbr_.data() + offset_[i]; }
  std::size_t total() const { return n_ ? offset_[n_] : 0; }
  // First particle of part `part` of `parts` contiguous index ranges of equal work, the work of
  // particle i counted as count(i) + per_particle list entries: the smallest i with
  // offset(i) + per_particle i >= part / parts x (total + per_particle n). split(0) = 0, split(parts) = n.
  // per_particle >= 1 (so that every range's target work is positive).
  std::size_t balanced_split(std::size_t part, std::size_t parts, std::uint32_t per_particle) const;
  // The same for a share of the work: the smallest i with offset(i) + per_particle i >= fraction x
  // (total + per_particle n), fraction in [0, 1] (0 gives 0, 1 gives n).
  std::size_t work_split(double fraction, std::uint32_t per_particle) const;
  std::size_t bytes() const {
    std::size_t b = offset_.capacity() * sizeof(std::uint32_t) + nbr_.capacity() * sizeof(std::uint32_t);
    for (const Scratch& sc : scratch_) b += (sc.rows.capacity() + sc.seen.capacity()) * sizeof(std::uint32_t);
    return b;
  }
  long builds() const { return builds_; }

 private:
  // The smallest i >= 1 with offset(i) + per_particle i >= target (n if none), for target > 0.
  std::size_t first_with_work(double target, std::uint32_t per_particle) const;
  // The builds for 2D (Z = false: z not read, |r|^2 = dx dx + dy dy) and 3D (+ dz dz).
  template <bool Z, class Wanted, class Skip>
  void build_rows_impl(const NeighbourGrid& grid, const double* x, const double* y, const double* z, std::size_t n,
                       double radius, Wanted row_wanted, Skip skip);
  template <bool Z, class Skip>
  void build_clusters_impl(const NeighbourGrid& grid, const double* x, const double* y, const double* z,
                           std::size_t n, double radius, Skip skip);
  // lz: the grid's period in z (0: not periodic), for the minimum image dz - lz rint(dz / lz).
  template <bool Z>
  static double distance2(const double* x, const double* y, const double* z, double xi, double yi, double zi,
                          std::size_t j, double lz) {
    const double dx = xi - x[j], dy = yi - y[j];
    if constexpr (Z) {
      double dz = zi - z[j];
      if (lz > 0.0) dz -= lz * std::rint(dz / lz);
      return dx * dx + dy * dy + dz * dz;
    } else {
      return dx * dx + dy * dy;
    }
  }
  void check_grid(const NeighbourGrid& grid, bool z) const {
    if ((grid.dimension() == 3) != z)
      throw std::invalid_argument(z ? "neighbour list: 3D positions on a 2D grid" : "neighbour list: 2D positions on a 3D grid");
  }
  // All the work: total + per_particle n.
  double total_work(std::uint32_t per_particle) const {
    return static_cast<double>(offset_[n_]) + static_cast<double>(per_particle) * static_cast<double>(n_);
  }
  // Checks the radius against the grid (its 3 x 3 (3D: 3 x 3 x 3) cells around a particle hold every j within one cell
  // size, and only those), sizes the offsets for n rows; returns radius^2.
  double start_build(const NeighbourGrid& grid, std::size_t n, double radius) {
    if (!(radius <= grid.cell_size()))
      throw std::invalid_argument("neighbour list: radius exceeds the grid cell size (pairs would be missed)");
    n_ = n;
    offset_.resize(n + 1);
    return radius * radius;
  }
  // offset_[1..n] hold the row lengths: make them offsets and size the entries (with headroom, so that
  // the next builds seldom allocate).
  void counts_to_offsets() {
    offset_[0] = 0;
    for (std::size_t i = 0; i < n_; ++i) offset_[i + 1] += offset_[i];
    if (nbr_.size() < offset_[n_]) nbr_.resize(offset_[n_] + offset_[n_] / 8);
  }
  struct Scratch {  // one per thread of build_clusters, kept between builds (no allocation once grown)
    std::vector<std::uint32_t> rows;  // the thread's rows, concatenated
    std::vector<std::uint32_t> seen;  // per cluster: the last row that took it
  };
  std::vector<Scratch> scratch_;
  std::size_t n_ = 0;
  std::vector<std::uint32_t> offset_;  // size n + 1
  std::vector<std::uint32_t, AlignedAllocator<std::uint32_t>> nbr_;
  long builds_ = 0;
};

template <class Skip>
void NeighbourList::build(const NeighbourGrid& grid, const double* x, const double* y,
                          std::size_t n, double radius, Skip skip) {
  build_rows(grid, x, y, n, radius, [](std::size_t) { return true; }, skip);
}
template <class Skip>
void NeighbourList::build(const NeighbourGrid& grid, const double* x, const double* y, const double* z,
                          std::size_t n, double radius, Skip skip) {
  build_rows(grid, x, y, z, n, radius, [](std::size_t) { return true; }, skip);
}

template <bool Z, class Wanted, class Skip>
void NeighbourList::build_rows_impl(const NeighbourGrid& grid, const double* x, const double* y, const double* z,
                                    std::size_t n, double radius, Wanted row_wanted, Skip skip) {
  check_grid(grid, Z);
  const double r2max = start_build(grid, n, radius), lz = grid.period_z();
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static)
  for (long ii = 0; ii < nl; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    std::uint32_t c = 0;
    const double xi = x[i], yi = y[i], zi = Z ? z[i] : 0.0;
    if (row_wanted(i)) grid.for_each_candidate(i, [&](std::size_t j) {
      c += (j != i && distance2<Z>(x, y, z, xi, yi, zi, j, lz) < r2max && !skip(i, j)) ? 1u : 0u;
    });
    offset_[i + 1] = c;
  }
  counts_to_offsets();
#pragma omp parallel for schedule(static)
  for (long ii = 0; ii < nl; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    std::uint32_t* out = nbr_.data() + offset_[i];
    const double xi = x[i], yi = y[i], zi = Z ? z[i] : 0.0;
    if (row_wanted(i)) grid.for_each_candidate(i, [&](std::size_t j) {
      if (j != i && distance2<Z>(x, y, z, xi, yi, zi, j, lz) < r2max && !skip(i, j)) *out++ = static_cast<std::uint32_t>(j);
    });
  }
  ++builds_;
}

template <bool Z, class Skip>
void NeighbourList::build_clusters_impl(const NeighbourGrid& grid, const double* x, const double* y,
                                        const double* z, std::size_t n, double radius, Skip skip) {
  check_grid(grid, Z);
  const double r2max = start_build(grid, n, radius), lz = grid.period_z();
  const std::size_t nclusters = (n + kClusterLanes - 1) / kClusterLanes;
  // One pass: each thread builds the rows of its contiguous particle range into its own buffer (a row's
  // clusters kept ascending by insertion, each once: seen[c] == i marks cluster c as taken in row i),
  // then copies them into place once the offsets are known. ~8 clusters per row from ~35 neighbours,
  // so the insertion is short; the rows are sets, so they do not depend on the split.
#pragma omp parallel
  {
    const std::size_t parts = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t part = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
    scratch_.resize(parts);
    // implicit barrier of single: scratch_ is sized
    Scratch sc = std::move(scratch_[part]);  // on this thread's stack while it works (no shared line)
    sc.rows.clear();
    sc.seen.assign(nclusters, ~std::uint32_t{0});
    const std::size_t i0 = n * part / parts, i1 = n * (part + 1) / parts;
    for (std::size_t i = i0; i < i1; ++i) {
      const std::size_t start = sc.rows.size();
      const double xi = x[i], yi = y[i], zi = Z ? z[i] : 0.0;
      const std::uint32_t mark = static_cast<std::uint32_t>(i);
      grid.for_each_candidate(i, [&](std::size_t j) {
        if (j == i || !(distance2<Z>(x, y, z, xi, yi, zi, j, lz) < r2max) || skip(i, j)) return;
        const std::uint32_t c = static_cast<std::uint32_t>(j / kClusterLanes);
        if (sc.seen[c] == mark) return;
        sc.seen[c] = mark;
        sc.rows.push_back(c);  // then moved down to its place in the ascending row
        std::size_t k = sc.rows.size() - 1;
        for (; k > start && sc.rows[k - 1] > c; --k) sc.rows[k] = sc.rows[k - 1];
        sc.rows[k] = c;
      });
      offset_[i + 1] = static_cast<std::uint32_t>(sc.rows.size() - start);
    }
#pragma omp barrier
#pragma omp single
    counts_to_offsets();
    // implicit barrier: the offsets are complete
    std::copy(sc.rows.begin(), sc.rows.end(), nbr_.begin() + offset_[i0]);
    scratch_[part] = std::move(sc);  // kept for the next build
  }
  ++builds_;
}

template <class Wanted>
void NeighbourList::build_full_rows(const NeighbourList& half, Wanted row_wanted) {
  const std::size_t n = half.size();
  n_ = n;
  offset_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (row_wanted(i)) offset_[i + 1] += half.count(i);
    const std::uint32_t* nb = half.list(i);
    for (std::uint32_t k = 0; k < half.count(i); ++k)
      if (row_wanted(nb[k])) ++offset_[nb[k] + 1];
  }
  counts_to_offsets();
  std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {  // reverse entries, ascending i
    const std::uint32_t* nb = half.list(i);
    for (std::uint32_t k = 0; k < half.count(i); ++k)
      if (row_wanted(nb[k])) nbr_[fill[nb[k]]++] = static_cast<std::uint32_t>(i);
  }
  for (std::size_t i = 0; i < n; ++i)  // then the row's own entries
    if (row_wanted(i))
      for (std::uint32_t k = 0; k < half.count(i); ++k) nbr_[fill[i]++] = half.list(i)[k];
  ++builds_;
}

// Fixed blocks of a half list (j > i) for a deterministic scatter (issue 18). The particles are cut
// into count() contiguous blocks of equal work; the count depends on the particle number only
// (a power of two, at least kParticlesPerBlock particles each, at least 2 from 256 particles on, at
// most 16), never on the thread count. Few, tall blocks keep the share of pairs that cross a block
// boundary (and so need a slot: 11 doubles) small: with blocks of 1 024 particles the 100 k block
// needed 1.1 KiB per particle. For every list entry k (particle i in block b, neighbour j = list entry):
// dest(k) = j if j lies in block b (the block scatters there itself), else n + s with s a slot of its
// own (numbered in entry order). in_slot() lists, for each particle, its slots in increasing order.
class PairBlocks {
 public:
  static constexpr std::size_t kParticlesPerBlock = 8192;
  static constexpr std::size_t kMaxBlocks = 16;

  void build(const NeighbourList& nl, std::uint32_t per_particle) {
    const std::size_t n = nl.size();
    std::size_t nb = 1;
    if (n >= 256) {
      nb = 2;
      while (2 * nb * kParticlesPerBlock <= n && nb < kMaxBlocks) nb *= 2;
    }
    begin_.resize(nb + 1);
    for (std::size_t b = 0; b <= nb; ++b) begin_[b] = static_cast<std::uint32_t>(nl.balanced_split(b, nb, per_particle));
    dest_.resize(nl.total());
    in_off_.assign(n + 1, 0);
    std::uint32_t slot = 0;
    const std::uint32_t* base = n ? nl.list(0) : nullptr;
    for (std::size_t b = 0; b < nb; ++b) {
      const std::uint32_t end = begin_[b + 1];
      for (std::size_t i = begin_[b]; i < end; ++i) {
        const std::uint32_t* l = nl.list(i);
        std::uint32_t* d = dest_.data() + (l - base);
        for (std::uint32_t k = 0, c = nl.count(i); k < c; ++k) {
          if (l[k] < end) {
            d[k] = l[k];
          } else {
            d[k] = static_cast<std::uint32_t>(n) + slot++;
            ++in_off_[l[k] + 1];
          }
        }
      }
    }
    slots_ = slot;
    for (std::size_t i = 0; i < n; ++i) in_off_[i + 1] += in_off_[i];
    in_slot_.resize(slots_);
    std::vector<std::uint32_t> fill(in_off_.begin(), in_off_.end() - 1);
    for (std::size_t e = 0; e < dest_.size(); ++e)  // entries in order, so slots in increasing order
      if (dest_[e] >= n) in_slot_[fill[nl_target(nl, e)]++] = dest_[e] - static_cast<std::uint32_t>(n);
    n_ = n;
  }

  std::size_t count() const { return begin_.empty() ? 0 : begin_.size() - 1; }
  std::size_t begin(std::size_t b) const { return begin_[b]; }
  const std::uint32_t* dest() const { return dest_.data(); }
  const std::uint32_t* in_offset() const { return in_off_.data(); }
  const std::uint32_t* in_slot() const { return in_slot_.data(); }
  std::size_t slots() const { return slots_; }
  // accumulator length per quantity: the n particles, then the slots (rounded up to 8 doubles)
  std::size_t stride() const { return (n_ + slots_ + 7) / 8 * 8; }
  std::size_t bytes() const {
    return (begin_.capacity() + dest_.capacity() + in_off_.capacity() + in_slot_.capacity()) * sizeof(std::uint32_t);
  }

 private:
  static std::uint32_t nl_target(const NeighbourList& nl, std::size_t entry) { return nl.list(0)[entry]; }
  std::size_t n_ = 0, slots_ = 0;
  std::vector<std::uint32_t> begin_, dest_, in_off_, in_slot_;
};

inline std::size_t NeighbourList::first_with_work(double target, std::uint32_t per_particle) const {
  const auto work = [&](std::size_t i) {
    return static_cast<double>(offset_[i]) + static_cast<double>(per_particle) * static_cast<double>(i);
  };
  std::size_t lo = 0, hi = n_;  // work(lo) < target <= work(hi)
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    (work(mid) < target ? lo : hi) = mid;
  }
  return hi;
}

inline std::size_t NeighbourList::balanced_split(std::size_t part, std::size_t parts,
                                                 std::uint32_t per_particle) const {
  if (part == 0 || n_ == 0) return 0;
  if (part >= parts) return n_;
  return first_with_work(total_work(per_particle) * static_cast<double>(part) / static_cast<double>(parts),
                         per_particle);
}

inline std::size_t NeighbourList::work_split(double fraction, std::uint32_t per_particle) const {
  if (!(fraction > 0.0) || n_ == 0) return 0;
  if (fraction >= 1.0) return n_;
  return first_with_work(total_work(per_particle) * fraction, per_particle);
}

}  // namespace cc::sph
