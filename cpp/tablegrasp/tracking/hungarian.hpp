#pragma once
// Minimum-cost one-to-one assignment (the Hungarian method, O(n^3), with row and column potentials).
#include <vector>

namespace tablegrasp::tracking {

// `cost` is rows x cols, row-major. Returns for each row its column, or -1. Pairs whose cost is
// `forbidden` or more are never returned (gated out); rows and columns may differ in number.
std::vector<int> solve_assignment(const std::vector<double>& cost, int rows, int cols, double forbidden);

}  // namespace tablegrasp::tracking
