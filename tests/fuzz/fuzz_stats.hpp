#pragma once
// What a fuzzing run checked, for the campaign report of docs/fuzzing.md: how often each call
// succeeded or failed, and for each certificate of a success (a residual or a miss divided by
// the scale the oracle allows it relative to) a histogram by decade. Appended at exit to the
// file named by the environment variable CTRL_FUZZ_STATS; nothing is kept without it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <utility>

namespace ctrl_fuzz {

class Stats {
 public:
  static Stats& get() {
    static Stats stats;
    return stats;
  }

  /// Counts one outcome of a call, e.g. ("dare", ctrl::to_string(status)).
  void outcome(const char* call, const char* what) {
    if (path_ != nullptr) ++outcomes_[{call, what}];
  }

  /// Adds a success's relative certificate value to the decade histogram of `name`: decade d
  /// holds values in [10^d, 10^(d+1)), from 10^-20 (and exact zeros) up to 10^0 (and above).
  void measure(const char* name, double value) {
    if (path_ == nullptr) return;
    int decade = value > 0 ? static_cast<int>(std::floor(std::log10(value))) : kLowest;
    if (!(decade >= kLowest)) decade = kLowest;  // also NaN, which an oracle rejects first
    if (decade > 0) decade = 0;
    ++histograms_[name][decade];
  }

  ~Stats() {
    if (path_ == nullptr) return;
    std::FILE* file = std::fopen(path_, "a");
    if (file == nullptr) return;
    for (const auto& [key, count] : outcomes_)
      std::fprintf(file, "outcome\t%s\t%s\t%ld\n", key.first.c_str(), key.second.c_str(), count);
    for (const auto& [name, bins] : histograms_)
      for (const auto& [decade, count] : bins)
        std::fprintf(file, "measure\t%s\t%d\t%ld\n", name.c_str(), decade, count);
    std::fclose(file);
  }

 private:
  static constexpr int kLowest = -20;
  Stats() : path_(std::getenv("CTRL_FUZZ_STATS")) {}

  const char* path_;
  std::map<std::pair<std::string, std::string>, long> outcomes_;
  std::map<std::string, std::map<int, long>> histograms_;
};

}  // namespace ctrl_fuzz
