#pragma once
// Statistics the benchmark programs report (medians, p90) over per-query samples.

#include <algorithm>
#include <vector>

namespace flatnav::bench {

/// The q-quantile (0..1) of the samples, nearest rank; 0 for none.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace flatnav::bench
