#pragma once
// Decodes a fuzzer's bytes into problem data, and reports a wrong success.
//
// A scalar is one tag byte t: t < 128 gives the dyadic (t − 64)/16, exact in binary, so seeds
// written by hand stay readable; 128 ≤ t < 160 picks a special value (zero, ±1, NaN, ±∞, the
// smallest normal and denormal, ±DBL_MAX, 1e±300, 6.25e-17, ...); t ≥ 160 reads the next
// eight bytes as a raw double. Missing bytes read as zero, so every input decodes. The matrix
// decoders are compiled once, in fuzz_input.cpp.

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace ctrl_fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

  /// An integer in [lo, hi].
  int integer(int lo, int hi) { return lo + static_cast<int>(byte() % (hi - lo + 1)); }

  bool flag() { return (byte() & 1) != 0; }

  double scalar() {
    const std::uint8_t t = byte();
    if (t < 128) return (static_cast<int>(t) - 64) / 16.0;
    if (t < 160) return special(t - 128);
    std::uint8_t raw[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (auto& b : raw)
      b = byte();
    double v;
    std::memcpy(&v, raw, sizeof v);
    return v;
  }

  /// A rows × cols matrix of scalars, column by column.
  Eigen::MatrixXd matrix(Eigen::Index rows, Eigen::Index cols);

  /// A symmetric weight: raw (possibly indefinite or asymmetric), MᵀM
  /// (semidefinite, often singular), MᵀM + cI or a diagonal, chosen by one byte.
  Eigen::MatrixXd weight(Eigen::Index n, double shift);

 private:
  static double special(int k) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double table[32] = {0.0,
                              1.0,
                              -1.0,
                              std::numeric_limits<double>::quiet_NaN(),
                              inf,
                              -inf,
                              std::numeric_limits<double>::min(),
                              std::numeric_limits<double>::denorm_min(),
                              std::numeric_limits<double>::max(),
                              -std::numeric_limits<double>::max(),
                              1e-300,
                              1e300,
                              6.25e-17,
                              -6.25e-17,
                              1e-8,
                              1e8,
                              1e-4,
                              1e4,
                              0.1,
                              0.01,
                              0.001,
                              100.0,
                              1000.0,
                              std::numeric_limits<double>::epsilon(),
                              1.0 + std::numeric_limits<double>::epsilon(),
                              1.0 - std::numeric_limits<double>::epsilon(),
                              -0.0,
                              0.5,
                              2.0,
                              3.0,
                              9.81,
                              1e-12};
    return table[k & 31];
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Reports a success that fails its independent check and stops the run (a finding).
[[noreturn]] inline void wrong_success(const char* target, const char* what) {
  std::fprintf(stderr, "%s: wrong success: %s\n", target, what);
  std::abort();
}

}  // namespace ctrl_fuzz
