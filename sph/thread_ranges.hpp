#pragma once
// One contiguous particle index range per thread, shared by every per-particle pass of a step (the
// predictor and the preparation, the pair loop's gather, the corrector with its budget blocks, the
// conduction updates), so that a particle's data are read and written by one core from pass to pass.
// A cache line that moves between the cores is slow on the hosts measured (a line handed back and forth
// between the two vCPUs took 175 ns each way, docs/performance.md "Session 9").
//
// The cuts split the pair loop's work (NeighbourList::work_split: list entries + per_particle per
// particle) in shares that follow the threads' measured speed: equal at first, then, every so many
// steps, each thread's share is scaled by its work per second of busy time (damped), so that a core
// which is slower on its particles (or shared with another process) gets fewer of them. Every cut is a
// multiple of `block` particles (the budget blocks, and whole cache lines of every array).
// Which thread updates a particle never changes a result: every pass writes only the particle it visits,
// and the budget blocks are fixed blocks of the particle order, summed in block order.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sph/aligned.hpp"
#include "sph/neighbour_list.hpp"

namespace cc::sph {

class ThreadRanges {
 public:
  // Cuts [0, n) into `parts` ranges with the current shares of the list's work (equal shares for a
  // new thread count), each inner cut rounded to the nearest multiple of `block`. A list of another
  // size than n (none built yet) is cut by particle counts.
  void split(const NeighbourList& nl, std::size_t n, std::size_t parts, std::uint32_t per_particle,
             std::size_t block) {
    std::vector<double>& f = shares(parts);
    cut_.assign(parts + 1, 0);
    double acc = 0.0;
    for (std::size_t k = 1; k < parts; ++k) {
      acc += f[k - 1];
      const std::size_t c = nl.size() == n ? nl.work_split(acc, per_particle)
                                           : static_cast<std::size_t>(acc * static_cast<double>(n));
      cut_[k] = std::clamp((c + block / 2) / block * block, cut_[k - 1], n);
    }
    cut_[parts] = n;
    n_ = n;
    block_ = block;
    cut_shares_ = f;
    next_.assign(parts, 0.0);
    busy_.assign(kStride * parts, 0.0);
    steps_ = 0;
  }
  std::size_t parts() const { return cut_.empty() ? 0 : cut_.size() - 1; }
  std::size_t size() const { return n_; }
  // First and one-past-last particle of range `part`.
  std::size_t begin(std::size_t part) const { return cut_[part]; }
  std::size_t end(std::size_t part) const { return cut_[part + 1]; }

  // Thread `part` spent `seconds` on its range (called by that thread only: one padded slot each).
  void add_busy(std::size_t part, double seconds) {
    if (kStride * part < busy_.size()) busy_[kStride * part] += seconds;
  }
  // Called once per step (serially): after `every` steps, sets each thread's share from its measured
  // speed (share / busy time, normalised, the old and the new share averaged) and returns true when
  // a cut would move by a block or more from the current cuts (the caller splits again); the busy times
  // restart either way.
  bool rebalance_due(std::size_t every) {
    const std::size_t parts = this->parts();
    if (parts < 2 || ++steps_ < every) return false;
    steps_ = 0;
    std::vector<double>& f = shares(parts);
    std::vector<double>& g = next_;  // sized by split(): no allocation here
    double sum = 0.0;
    for (std::size_t k = 0; k < parts; ++k) {
      const double t = busy_[kStride * k];
      if (!(t > 0.0)) {  // a thread without a measurement: keep the shares
        std::fill(busy_.begin(), busy_.end(), 0.0);
        return false;
      }
      g[k] = f[k] / t;
      sum += g[k];
    }
    std::fill(busy_.begin(), busy_.end(), 0.0);
    const double lo = 0.25 / static_cast<double>(parts);  // no thread below a quarter of an equal share
    double norm = 0.0;
    for (std::size_t k = 0; k < parts; ++k) {
      g[k] = std::max(lo, 0.5 * f[k] + 0.5 * g[k] / sum);
      norm += g[k];
    }
    double moved = 0.0, acc_old = 0.0, acc_new = 0.0;  // against the shares of the current cuts
    for (std::size_t k = 0; k + 1 < parts; ++k) {
      acc_old += cut_shares_[k];
      acc_new += g[k] / norm;
      moved = std::max(moved, std::abs(acc_new - acc_old));
    }
    for (std::size_t k = 0; k < parts; ++k) f[k] = g[k] / norm;
    return moved * static_cast<double>(n_) >= static_cast<double>(block_);
  }
  // The current work shares for `parts` threads (equal until measured).
  const std::vector<double>& shares_of(std::size_t parts) { return shares(parts); }

 private:
  static constexpr std::size_t kStride = 8;  // doubles per busy slot: one cache line per thread
  std::vector<double>& shares(std::size_t parts) {
    if (shares_.size() <= parts) shares_.resize(parts + 1);
    std::vector<double>& f = shares_[parts];
    if (f.size() != parts) f.assign(parts, 1.0 / static_cast<double>(parts));
    return f;
  }
  std::vector<std::size_t> cut_;
  std::size_t n_ = 0;
  std::vector<std::vector<double>> shares_;  // by thread count: a trial of another count keeps these
  std::vector<double> cut_shares_;  // the shares the current cuts were made with
  std::vector<double> next_;        // rebalance_due's new shares (scratch)
  AlignedVector<double> busy_;      // kStride doubles per thread, line-aligned: no two threads share a line
  std::size_t steps_ = 0, block_ = 64;
};

}  // namespace cc::sph
