#pragma once
// The median of per-iteration figures, for the benchmarks' stage counters.
#include <algorithm>
#include <vector>

namespace tablegrasp::bench {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace tablegrasp::bench
