#include "core/tracking/assignment.h"

#include <cmath>
#include <limits>

namespace skeltrack {
namespace {

// Costs of the padded square problem: leaving a row or column unassigned
// costs kUnassigned (more than any real pair), a forbidden pair kForbidden.
constexpr double kUnassigned = 1e6;
constexpr double kForbidden = 1e12;

// Hungarian method on a square matrix (potentials, O(n^3)); returns the
// column of each row.
std::vector<int> SolveSquare(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0), min_v(n + 1);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  std::vector<bool> used(n + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(min_v.begin(), min_v.end(), inf);
    std::fill(used.begin(), used.end(), false);
    do {
      used[j0] = true;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double current = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (current < min_v[j]) {
          min_v[j] = current;
          way[j] = j0;
        }
        if (min_v[j] < delta) {
          delta = min_v[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          min_v[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> column_of_row(n, -1);
  for (int j = 1; j <= n; ++j) {
    if (p[j] > 0) column_of_row[p[j] - 1] = j - 1;
  }
  return column_of_row;
}

}  // namespace

std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost,
                                   const std::vector<double>& unassigned_cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  // Pad to (rows + cols) square: each row may take its own "unassigned"
  // column, each column its own "unassigned" row.
  const int n = rows + cols;
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(n, n, kForbidden);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (std::isfinite(cost(r, c))) a(r, c) = cost(r, c);
    }
    a(r, cols + r) = unassigned_cost.empty() ? kUnassigned : unassigned_cost[r];
  }
  for (int c = 0; c < cols; ++c)
    a(rows + c, c) = unassigned_cost.empty() ? kUnassigned : 0.0;
  a.bottomRightCorner(cols, rows).setZero();
  const std::vector<int> assignment = SolveSquare(a);
  for (int r = 0; r < rows; ++r) {
    const int c = assignment[r];
    if (c >= 0 && c < cols && std::isfinite(cost(r, c))) result[r] = c;
  }
  return result;
}

}  // namespace skeltrack
