#include "drivers/thread_governor.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cc::drivers {

ThreadGovernor::ThreadGovernor(int max_threads) : ThreadGovernor(max_threads, Settings{}) {}

ThreadGovernor::ThreadGovernor(int max_threads, const Settings& s)
    : set_(s), max_(max_threads), current_(max_threads), interval_(0.0) {  // the first trial after one window
  if (max_threads < 1) throw std::invalid_argument("ThreadGovernor: max_threads " + std::to_string(max_threads) + " < 1");
  steps_by_.assign(static_cast<std::size_t>(max_threads), 0);
}

// Half or double the chosen count, alternating when both lie in 1 .. max.
int ThreadGovernor::next_trial() const {
  const int down = std::max(1, current_ / 2), up = std::min(max_, current_ * 2);
  if (down == current_) return up;
  if (up == current_) return down;
  return try_down_ ? down : up;
}

void ThreadGovernor::record(double step_s) {
  ++steps_by_[static_cast<std::size_t>(threads() - 1)];
  if (max_ == 1) return;
  win_.s += step_s;
  ++win_.steps;
  since_ += step_s;
  const bool full = win_.steps >= set_.window_steps && win_.s >= set_.window_s;
  const bool both_ways = current_ / 2 >= 1 && current_ * 2 <= max_;
  if (trial_ > 0) {
    // a trial ends after a full window, or as soon as it is clearly slower than the reference
    const bool hopeless = win_.steps >= set_.window_steps && win_.mean() > set_.give_up * ref_;
    if (!full && !hopeless) return;
    const bool better = !hopeless && win_.mean() < (1.0 - set_.margin) * ref_;
    const double mean = win_.mean();
    win_ = Window{};
    if (better && !confirming_) {  // once more with the same count and reference before switching
      confirming_ = true;
      ++trials_;
      return;
    }
    confirming_ = false;
    if (both_ways) try_down_ = !try_down_;
    if (better) {
      current_ = trial_;
      ++switches_;
      interval_ = set_.first_interval_s;
      ref_ = mean;
    } else {
      interval_ = std::min(set_.max_interval_s, std::max(set_.first_interval_s, 2.0 * interval_));
    }
    trial_ = 0;
    since_ = 0;
    return;
  }
  if (!full) return;
  ref_ = win_.mean();  // the latest complete window at the chosen count is the reference
  win_ = Window{};
  if (since_ < interval_) return;
  const int t = next_trial();
  if (set_.need_idle_cores && t > current_ && idle_ >= 0.0 && idle_ < 0.5 * (t - current_)) {
    // no idle core for the added threads: they could only wait for the other process, skip this trial
    since_ = 0;
    if (both_ways) try_down_ = !try_down_;
    return;
  }
  trial_ = t;
  ++trials_;
}

void ThreadGovernor::start(double idle_cores) {
  if (idle_cores < 0.0) return;  // unknown: all threads
  idle_ = idle_cores;
  const bool stepped = std::any_of(steps_by_.begin(), steps_by_.end(), [](std::int64_t k) { return k > 0; });
  if (set_.need_idle_cores && !stepped && idle_cores < 0.5 * (max_ - 1)) current_ = 1;  // the trials' rule
}

double ThreadGovernor::mean_threads() const {
  double n = 0, w = 0;
  for (std::size_t k = 0; k < steps_by_.size(); ++k) {
    n += static_cast<double>(steps_by_[k]);
    w += static_cast<double>(steps_by_[k]) * static_cast<double>(k + 1);
  }
  return n > 0 ? w / n : 0.0;
}

IdleCores::IdleCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) cpus_.push_back(c);
  t0_ = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  ok_ = !cpus_.empty() && read(idle0_, total0_);
}

// Sums the idle + iowait and all ticks of the allowed CPUs' "cpuN" lines of /proc/stat.
bool IdleCores::read(double& idle, double& total) const {
  std::ifstream in("/proc/stat");
  if (!in) return false;
  idle = total = 0;
  std::size_t found = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.size() < 4 || line.compare(0, 3, "cpu") != 0 || line[3] < '0' || line[3] > '9') continue;
    std::istringstream ls(line.substr(3));
    int cpu = -1;
    ls >> cpu;
    if (std::find(cpus_.begin(), cpus_.end(), cpu) == cpus_.end()) continue;
    double v[8] = {};  // user nice system idle iowait irq softirq steal
    for (double& x : v) ls >> x;
    if (!ls) return false;
    idle += v[3] + v[4];
    for (double x : v) total += x;
    ++found;
  }
  return found == cpus_.size();
}

double IdleCores::sample(double min_s) {
  if (!ok_) return -1.0;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (t - t0_ < min_s) return -1.0;
  double idle = 0, total = 0;
  if (!read(idle, total)) return -1.0;
  const double d_idle = idle - idle0_, d_total = total - total0_;
  idle0_ = idle;
  total0_ = total;
  t0_ = t;
  if (d_total <= 0) return -1.0;
  return static_cast<double>(cpus_.size()) * d_idle / d_total;
}

}  // namespace cc::drivers
