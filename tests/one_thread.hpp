#pragma once
// Runs the enclosing scope on one OpenMP thread and restores the previous count. The solver-driven unit tests
// are tiny (tens to a few thousand particles): fork/join on an oversubscribed machine can cost more than the
// step itself, and thread independence is tested separately (tests/determinism, FeTool.ThreadCountIndependent).
#include <omp.h>

namespace cc::test {

class OneThread {
 public:
  OneThread() : prev_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(prev_); }
  OneThread(const OneThread&) = delete;
  OneThread& operator=(const OneThread&) = delete;

 private:
  int prev_;
};

}  // namespace cc::test
