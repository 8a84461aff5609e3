#include "hungarian.h"

#include <algorithm>
#include <limits>

namespace roadwork::matching {

namespace {

// Rows <= cols. Shortest augmenting paths with row/column potentials (u, v); p[j] is the row
// matched to column j (1-based, 0 = free), way[] the alternating path back to the free column.
std::vector<int> solve_wide(const std::vector<double>& cost, int n, int m, bool transposed) {
  const double inf = std::numeric_limits<double>::infinity();
  auto a = [&](int i, int j) {  // 1-based row i, column j
    return transposed ? cost[static_cast<size_t>(j - 1) * n + (i - 1)]
                      : cost[static_cast<size_t>(i - 1) * m + (j - 1)];
  };
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), minv(m + 1);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0, j) - u[i0] - v[j];
        if (cur < minv[j]) { minv[j] = cur; way[j] = j0; }
        if (minv[j] < delta) { delta = minv[j]; j1 = j; }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) { u[p[j]] += delta; v[j] -= delta; }
        else minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}

}  // namespace

std::vector<int> solve_assignment(const std::vector<double>& cost, int rows, int cols) {
  if (rows <= 0 || cols <= 0) return std::vector<int>(rows > 0 ? rows : 0, -1);
  if (rows <= cols) return solve_wide(cost, rows, cols, false);
  // More rows than columns: solve the transpose, then invert the mapping.
  const std::vector<int> col_to_row = solve_wide(cost, cols, rows, true);
  std::vector<int> row_to_col(rows, -1);
  for (int c = 0; c < cols; ++c)
    if (col_to_row[c] >= 0) row_to_col[col_to_row[c]] = c;
  return row_to_col;
}

}  // namespace roadwork::matching
