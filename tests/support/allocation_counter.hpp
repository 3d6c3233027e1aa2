#pragma once
// Counts heap allocations inside a region: calls of the global operator new (replaced in
// allocation_counter.cpp) plus Eigen's own aligned mallocs (caught by EIGEN_RUNTIME_NO_MALLOC).

#include <utility>

namespace ctrl_test {

/// While alive, every operator new call and every Eigen heap allocation is counted.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  /// Allocations seen since construction.
  long count() const;

 private:
  long start_;
  bool was_counting_;
  bool eigen_was_allowed_;
};

/// Runs f and returns the number of heap allocations it made.
template <class F>
long count_allocations(F&& f) {
  AllocationCounter counter;
  std::forward<F>(f)();
  return counter.count();
}

}  // namespace ctrl_test
