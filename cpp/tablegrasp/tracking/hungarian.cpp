#include "tablegrasp/tracking/hungarian.hpp"

#include <algorithm>
#include <limits>

#include "tablegrasp/core/detail/buffers.hpp"
#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::tracking {

std::vector<int> solve_assignment(const std::vector<double>& cost, int rows, int cols, double forbidden) {
  AssignmentSolver solver;
  return solver.solve(cost, rows, cols, forbidden);
}

const std::vector<int>& AssignmentSolver::solve(const std::vector<double>& cost, int rows, int cols, double forbidden) {
  if (rows < 0 || cols < 0 || cost.size() != std::size_t(rows) * std::size_t(cols))
    throw InvalidArgument("assignment cost matrix does not have rows x cols entries");
  // Square problem of size n; padding and forbidden pairs cost `big`, so that a real pair is
  // always preferred to them. The buffers are sized before the trivial cases return: a tracker's
  // first frame (no tracks yet) prepares them for its second.
  const int n = std::max(rows, cols);
  const std::size_t size = std::size_t(n) + 1;
  for (auto* b : {&u_, &v_, &min_to_}) detail::reserve_with_headroom(*b, size);
  for (auto* b : {&match_, &way_, &assignment_}) detail::reserve_with_headroom(*b, size);
  detail::reserve_with_headroom(used_, size);
  std::vector<int>& assignment = assignment_;
  assignment.assign(std::size_t(rows), -1);
  if (rows == 0 || cols == 0) return assignment;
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
  u_.assign(size, 0.0), v_.assign(size, 0.0), min_to_.resize(size);
  match_.assign(size, 0), way_.assign(size, 0), used_.resize(size);
  std::vector<double>&u = u_, &v = v_, &min_to = min_to_;
  std::vector<int>&match = match_, &way = way_;
  std::vector<char>& used = used_;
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
