#include "fuzz_stats.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ctrl_fuzz {

Stats& Stats::get() {
  static Stats stats;
  return stats;
}

void Stats::outcome(const char* call, const char* what) {
  if (path_ != nullptr) ++outcomes_[{call, what}];
}

void Stats::measure(const char* name, double value) {
  if (path_ == nullptr) return;
  int decade = value > 0 ? static_cast<int>(std::floor(std::log10(value))) : kLowest;
  if (!(decade >= kLowest)) decade = kLowest;  // also NaN, which an oracle rejects first
  if (decade > 0) decade = 0;
  ++histograms_[name][decade];
}

Stats::~Stats() {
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

Stats::Stats() : path_(std::getenv("CTRL_FUZZ_STATS")) {}

}  // namespace ctrl_fuzz
