// The QP's SIMD column kernels (add_scaled, combine_columns, dot_columns) against plain loops,
// at every length up to three packets past the widest (AVX float: 8) and column counts around
// their four-column passes, on columns with gaps between them (ld > rows).
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "ctrl/linalg/products.hpp"

namespace {

// Integer-valued data below 2^5, so that every product and partial sum is exact in float and
// double whatever the order of summation: the kernels must equal the loops bit for bit.
template <typename Scalar>
std::vector<Scalar> data(ctrl::Index n, int seed) {
  std::vector<Scalar> v(static_cast<std::size_t>(n));
  for (ctrl::Index i = 0; i < n; ++i)
    v[static_cast<std::size_t>(i)] = Scalar(((i * 7 + seed * 13) % 23) - 11);
  return v;
}

template <typename Scalar>
void check_kernels() {
  for (ctrl::Index rows = 0; rows <= 27; ++rows)
    for (ctrl::Index k = 0; k <= 9; ++k) {
      const ctrl::Index ld = rows + 3;
      const std::vector<Scalar> a = data<Scalar>(ld * k + 1, 1), x = data<Scalar>(rows + k, 2);
      std::vector<Scalar> y(static_cast<std::size_t>(rows + k) + 1, Scalar(99));
      INFO("rows " << rows << ", columns " << k);

      ctrl::combine_columns<Scalar>(a.data(), ld, rows, k, x.data(), y.data());
      for (ctrl::Index i = 0; i < rows; ++i) {
        Scalar sum = Scalar(0);
        for (ctrl::Index j = 0; j < k; ++j)
          sum += x[j] * a[j * ld + i];
        CHECK(y[i] == sum);
      }
      CHECK(y[rows] == Scalar(99));  // nothing written past y

      ctrl::dot_columns<Scalar>(a.data(), ld, rows, k, x.data(), y.data());
      for (ctrl::Index j = 0; j < k; ++j) {
        Scalar sum = Scalar(0);
        for (ctrl::Index i = 0; i < rows; ++i)
          sum += a[j * ld + i] * x[i];
        CHECK(y[j] == sum);
      }

      std::vector<Scalar> z = data<Scalar>(rows + 1, 3);
      const std::vector<Scalar> before = z;
      ctrl::add_scaled<Scalar>(rows, Scalar(-3), x.data(), z.data());
      for (ctrl::Index i = 0; i < rows; ++i)
        CHECK(z[i] == before[i] - 3 * x[i]);
      CHECK(z[rows] == before[rows]);
    }
}

}  // namespace

TEST_CASE("the column kernels equal plain loops at every length, in double and float", "[linalg]") {
  check_kernels<double>();
  check_kernels<float>();
}
