#pragma once

#include <Eigen/Core>
#include <vector>

namespace skeltrack {

// Minimum-cost assignment of rows to columns (Hungarian method, Kuhn-Munkres,
// O(n^3)), rectangular allowed. cost(r, c) = +infinity forbids a pair. A row
// left unassigned costs unassigned_cost[r] (empty: a cost above any pair, so
// that as many pairs as possible are made before the total is minimised);
// columns may stay unassigned for free. Returns for each row its column, or
// -1. Used where greedy choices would swap markers that move together (a
// rigid group's common prediction error).
std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost,
                                   const std::vector<double>& unassigned_cost = {});

}  // namespace skeltrack
