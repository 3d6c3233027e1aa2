#pragma once
// Force-included before every test source (see tests/CMakeLists.txt). It turns on Eigen's
// run-time allocation guard and routes Eigen's assertions through the test support, so a heap
// allocation inside a guarded region is counted instead of aborting the test program.

#define EIGEN_RUNTIME_NO_MALLOC

namespace ctrl_test {
void eigen_assert_failed(const char* expression, const char* file, int line);
}  // namespace ctrl_test

#define eigen_assert(x)                        \
  (static_cast<bool>(x) ? static_cast<void>(0) \
                        : ::ctrl_test::eigen_assert_failed(#x, __FILE__, __LINE__))
