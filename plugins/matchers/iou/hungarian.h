// Minimum-cost assignment on a dense rectangular cost matrix (Hungarian method with potentials,
// O(rows^2 * cols)).
#pragma once

#include <vector>

namespace roadwork::matching {

// `cost` is row-major rows x cols. Returns, for each row, the column assigned to it, or -1.
// Every row gets a column when rows <= cols; otherwise every column gets a row. The total cost of
// the assignment is minimal among assignments of that size.
std::vector<int> solve_assignment(const std::vector<double>& cost, int rows, int cols);

}  // namespace roadwork::matching
