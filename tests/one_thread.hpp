#pragma once
// Runs the enclosing scope on a set number of OpenMP threads and restores the previous count.
// OneThread: the solver-driven unit tests are tiny (tens to a few thousand particles): fork/join on an
// oversubscribed machine can cost more than the step itself, and thread independence is tested separately
// (tests/determinism, FeTool.ThreadCountIndependent).
#include <omp.h>

namespace cc::test {

class Threads {
 public:
  explicit Threads(int n) : prev_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(prev_); }
  Threads(const Threads&) = delete;
  Threads& operator=(const Threads&) = delete;

 private:
  int prev_;
};

class OneThread : public Threads {
 public:
  OneThread() : Threads(1) {}
};

}  // namespace cc::test
