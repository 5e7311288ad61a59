#include "core/calibration/rigid_clusters.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace skeltrack {

PairwiseDistances ComputePairwiseDistances(const MarkerTrajectories& trajectories,
                                           int frame_stride) {
  CHECK_GE(frame_stride, 1);
  const int n = trajectories.NumMarkers();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd sum_sq = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXi count = Eigen::MatrixXi::Zero(n, n);
  std::vector<std::vector<float>> samples(static_cast<size_t>(n) * n);
  // Distances are accumulated relative to the first observed value, so the
  // variance does not suffer from cancellation.
  Eigen::MatrixXd shift =
      Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
  for (int f = 0; f < trajectories.num_frames; f += frame_stride) {
    for (int a = 0; a < n; ++a) {
      if (!trajectories.Valid(f, a)) continue;
      const Eigen::Vector3d& pa = trajectories.Position(f, a);
      for (int b = a + 1; b < n; ++b) {
        if (!trajectories.Valid(f, b)) continue;
        const double d = (pa - trajectories.Position(f, b)).norm();
        if (std::isnan(shift(a, b))) shift(a, b) = d;
        const double x = d - shift(a, b);
        sum(a, b) += x;
        sum_sq(a, b) += x * x;
        samples[static_cast<size_t>(a) * n + b].push_back(static_cast<float>(d));
        ++count(a, b);
      }
    }
  }
  PairwiseDistances out;
  out.mean_mm = Eigen::MatrixXd::Zero(n, n);
  out.std_mm = Eigen::MatrixXd::Zero(n, n);
  out.range_mm = Eigen::MatrixXd::Zero(n, n);
  out.common_frames = Eigen::MatrixXi::Zero(n, n);
  for (int a = 0; a < n; ++a) {
    out.common_frames(a, a) = count(a, a);
    for (int b = a + 1; b < n; ++b) {
      const int c = count(a, b);
      double mean = 0.0;
      double sd = std::numeric_limits<double>::infinity();
      if (c > 0) {
        const double m = sum(a, b) / c;
        mean = shift(a, b) + m;
        sd = std::sqrt(std::max(0.0, sum_sq(a, b) / c - m * m));
      }
      out.mean_mm(a, b) = out.mean_mm(b, a) = mean;
      out.std_mm(a, b) = out.std_mm(b, a) = sd;
      out.common_frames(a, b) = out.common_frames(b, a) = c;
      std::vector<float>& d = samples[static_cast<size_t>(a) * n + b];
      double range = std::numeric_limits<double>::infinity();
      if (!d.empty()) {
        const size_t lo = static_cast<size_t>(0.025 * (d.size() - 1));
        const size_t hi = static_cast<size_t>(0.975 * (d.size() - 1) + 0.5);
        std::nth_element(d.begin(), d.begin() + lo, d.end());
        const float low = d[lo];
        std::nth_element(d.begin(), d.begin() + hi, d.end());
        range = static_cast<double>(d[hi]) - low;
      }
      out.range_mm(a, b) = out.range_mm(b, a) = range;
    }
  }
  return out;
}

std::string RigidClusterOptions::Check() const {
  if (!(max_distance_range_mm > 0.0 && max_distance_range_mm <= 1000.0)) {
    return "max_distance_range_mm must be in (0, 1000] mm";
  }
  if (min_common_frames < 1) return "min_common_frames must be at least 1";
  return "";
}

RigidCluster MeasureRigidity(const PairwiseDistances& distances,
                             const std::vector<int>& markers) {
  RigidCluster cluster;
  cluster.markers = markers;
  double sum_sq = 0.0;
  int pairs = 0;
  for (size_t i = 0; i < markers.size(); ++i) {
    for (size_t j = i + 1; j < markers.size(); ++j) {
      const double sd = distances.std_mm(markers[i], markers[j]);
      sum_sq += sd * sd;
      ++pairs;
      cluster.max_distance_std_mm = std::max(cluster.max_distance_std_mm, sd);
    }
  }
  cluster.rigidity_mm = pairs > 0 ? std::sqrt(sum_sq / pairs) : 0.0;
  return cluster;
}

std::vector<RigidCluster> FindRigidClusters(const PairwiseDistances& distances,
                                            const RigidClusterOptions& options,
                                            const std::vector<int>& seed_group) {
  CHECK_EQ(options.Check(), "");
  const int n = distances.NumMarkers();
  CHECK(seed_group.empty() || static_cast<int>(seed_group.size()) == n);
  auto group_of = [&](int m) { return seed_group.empty() ? -1 : seed_group[m]; };
  // Linkage distance of two markers: their distance std, or +inf when they may
  // not be merged (too few common frames, different seed groups).
  auto link = [&](int a, int b) {
    if (group_of(a) != group_of(b)) return std::numeric_limits<double>::infinity();
    if (distances.common_frames(a, b) < options.min_common_frames) {
      return std::numeric_limits<double>::infinity();
    }
    return distances.range_mm(a, b);
  };
  std::vector<std::vector<int>> clusters;
  for (int m = 0; m < n; ++m) clusters.push_back({m});
  // Complete linkage: the distance of two clusters is their worst pair.
  while (true) {
    double best = std::numeric_limits<double>::infinity();
    size_t best_i = 0;
    size_t best_j = 0;
    for (size_t i = 0; i < clusters.size(); ++i) {
      for (size_t j = i + 1; j < clusters.size(); ++j) {
        double worst = 0.0;
        for (int a : clusters[i]) {
          for (int b : clusters[j]) worst = std::max(worst, link(a, b));
        }
        if (worst < best) {
          best = worst;
          best_i = i;
          best_j = j;
        }
      }
    }
    if (!(best < options.max_distance_range_mm)) break;
    clusters[best_i].insert(clusters[best_i].end(), clusters[best_j].begin(),
                            clusters[best_j].end());
    clusters.erase(clusters.begin() + static_cast<long>(best_j));
  }
  std::vector<RigidCluster> out;
  for (std::vector<int>& c : clusters) {
    std::sort(c.begin(), c.end());
    out.push_back(MeasureRigidity(distances, c));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const RigidCluster& a, const RigidCluster& b) {
                     return a.markers.size() > b.markers.size();
                   });
  return out;
}

}  // namespace skeltrack
