#pragma once
// What a fuzzing run checked, for the campaign report of docs/fuzzing.md: how often each call
// succeeded or failed, and for each certificate of a success (a residual or a miss divided by
// the scale the oracle allows it relative to) a histogram by decade. Appended at exit to the
// file named by the environment variable CTRL_FUZZ_STATS; nothing is kept without it. Compiled
// once, in fuzz_stats.cpp.
#include <map>
#include <string>
#include <utility>

namespace ctrl_fuzz {

class Stats {
 public:
  static Stats& get();

  /// Counts one outcome of a call, e.g. ("dare", ctrl::to_string(status)).
  void outcome(const char* call, const char* what);

  /// Adds a success's relative certificate value to the decade histogram of `name`: decade d
  /// holds values in [10^d, 10^(d+1)), from 10^-20 (and exact zeros) up to 10^0 (and above).
  void measure(const char* name, double value);

  ~Stats();

 private:
  static constexpr int kLowest = -20;
  Stats();

  const char* path_;
  std::map<std::pair<std::string, std::string>, long> outcomes_;
  std::map<std::string, std::map<int, long>> histograms_;
};

}  // namespace ctrl_fuzz
