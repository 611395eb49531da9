#include "tablegrasp/tracking/hungarian.hpp"

#include <algorithm>
#include <limits>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::tracking {

std::vector<int> solve_assignment(const std::vector<double>& cost, int rows, int cols, double forbidden) {
  if (rows < 0 || cols < 0 || cost.size() != std::size_t(rows) * std::size_t(cols))
    throw InvalidArgument("assignment cost matrix does not have rows x cols entries");
  std::vector<int> assignment(rows, -1);
  if (rows == 0 || cols == 0) return assignment;
  // Square problem of size n; padding and forbidden pairs cost `big`, so that a real pair is
  // always preferred to them.
  const int n = std::max(rows, cols);
  double largest = 0.0;
  for (double c : cost)
    if (c < forbidden) largest = std::max(largest, std::abs(c));
  const double big = (largest + 1.0) * (n + 1);
  const auto at = [&](int r, int c) {
    if (r >= rows || c >= cols) return big;
    const double value = cost[std::size_t(r) * cols + c];
    return value < forbidden ? value : big;
  };
  // Potentials u (rows), v (columns); way[j]: previous column on the augmenting path; match[j]:
  // row matched to column j. Indices are 1-based with 0 as the virtual start.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0), min_to(n + 1);
  std::vector<int> match(n + 1, 0), way(n + 1, 0);
  std::vector<char> used(n + 1);
  for (int r = 1; r <= n; ++r) {
    match[0] = r;
    int j0 = 0;
    std::fill(min_to.begin(), min_to.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = match[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double reduced = at(i0 - 1, j - 1) - u[i0] - v[j];
        if (reduced < min_to[j]) min_to[j] = reduced, way[j] = j0;
        if (min_to[j] < delta) delta = min_to[j], j1 = j;
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j])
          u[match[j]] += delta, v[j] -= delta;
        else
          min_to[j] -= delta;
      }
      j0 = j1;
    } while (match[j0] != 0);
    do {  // flip the augmenting path
      const int j1 = way[j0];
      match[j0] = match[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= n; ++j) {
    const int r = match[j] - 1, c = j - 1;
    if (r < rows && c < cols && cost[std::size_t(r) * cols + c] < forbidden) assignment[r] = c;
  }
  return assignment;
}

}  // namespace tablegrasp::tracking
