#pragma once
// Order statistics of step times, shared by the translation units of bench_nmpc.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace nmpc_bench {

// The entry below which the fraction q of v lies (q = 0.5: the median); NaN for no entries.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

inline double median(const std::vector<double>& v) {
  return quantile(v, 0.5);
}

}  // namespace nmpc_bench
