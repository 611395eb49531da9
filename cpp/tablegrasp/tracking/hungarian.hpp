#pragma once
// Minimum-cost one-to-one assignment (the Hungarian method, O(n^3), with row and column potentials).
#include <vector>

namespace tablegrasp::tracking {

// `cost` is rows x cols, row-major. Returns for each row its column, or -1. Pairs whose cost is
// `forbidden` or more are never returned (gated out); rows and columns may differ in number.
std::vector<int> solve_assignment(const std::vector<double>& cost, int rows, int cols, double forbidden);

// The same with its result and work buffers kept: a solver reused frame after frame allocates
// nothing once its problems stop growing.
class AssignmentSolver {
 public:
  const std::vector<int>& solve(const std::vector<double>& cost, int rows, int cols, double forbidden);

 private:
  std::vector<double> u_, v_, min_to_;
  std::vector<int> match_, way_, assignment_;
  std::vector<char> used_;
};

}  // namespace tablegrasp::tracking
