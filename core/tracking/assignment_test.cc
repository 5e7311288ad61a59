#include "core/tracking/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace skeltrack {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Brute force over all permutations (small square matrices, all finite).
double BestTotal(const Eigen::MatrixXd& cost) {
  std::vector<int> perm(cost.cols());
  std::iota(perm.begin(), perm.end(), 0);
  double best = kInf;
  do {
    double total = 0.0;
    for (int r = 0; r < cost.rows(); ++r) total += cost(r, perm[r]);
    best = std::min(best, total);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TEST(AssignmentTest, MatchesBruteForceOnRandomSquares) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial % 6;
    Eigen::MatrixXd cost(n, n);
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) cost(r, c) = u(rng);
    }
    const std::vector<int> a = MinCostAssignment(cost);
    double total = 0.0;
    std::vector<bool> taken(n, false);
    for (int r = 0; r < n; ++r) {
      ASSERT_GE(a[r], 0);
      EXPECT_FALSE(taken[a[r]]);
      taken[a[r]] = true;
      total += cost(r, a[r]);
    }
    EXPECT_NEAR(total, BestTotal(cost), 1e-9);
  }
}

// Greedy takes the single cheapest pair (0,1) = 1 and leaves 4 + 4; the
// assignment takes 2 + 2 (the rigid-group case that greedy swaps).
TEST(AssignmentTest, BeatsGreedy) {
  Eigen::MatrixXd cost(2, 2);
  cost << 2.0, 1.0, 9.0, 2.0;
  EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{0, 1}));
}

TEST(AssignmentTest, ForbiddenPairsAndRectangles) {
  Eigen::MatrixXd cost(3, 2);
  cost << 1.0, kInf, kInf, kInf, 5.0, 0.5;
  EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{0, -1, 1}));
  Eigen::MatrixXd wide(1, 3);
  wide << 3.0, kInf, 2.0;
  EXPECT_EQ(MinCostAssignment(wide), (std::vector<int>{2}));
  EXPECT_EQ(MinCostAssignment(Eigen::MatrixXd(0, 3)), std::vector<int>{});
  // As many pairs as possible before the total cost.
  Eigen::MatrixXd most(2, 2);
  most << 0.1, 100.0, 0.2, kInf;
  EXPECT_EQ(MinCostAssignment(most), (std::vector<int>{1, 0}));
  // With a price for leaving a row out, a pair is made only when cheaper.
  EXPECT_EQ(MinCostAssignment(most, {50.0, 50.0}), (std::vector<int>{0, -1}));
  Eigen::MatrixXd swap(2, 2);
  swap << 22.0, 28.7, 30.0, kInf;
  EXPECT_EQ(MinCostAssignment(swap), (std::vector<int>{1, 0}));
  EXPECT_EQ(MinCostAssignment(swap, {33.0, 33.0}), (std::vector<int>{0, -1}));
}

}  // namespace
}  // namespace skeltrack
