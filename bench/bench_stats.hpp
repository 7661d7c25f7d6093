#pragma once
// Statistics the benchmark programs report (medians, p90) over per-query samples, and the settings
// they read from the environment.

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace flatnav::bench {

/// The q-quantile (0..1) of the samples, nearest rank; 0 for none.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

/// The integer in environment variable `name`, or `fallback` when it is not set.
inline int env_int(const char* name, int fallback) {
  const char* value = std::getenv(name);
  return value ? std::atoi(value) : fallback;
}

}  // namespace flatnav::bench
