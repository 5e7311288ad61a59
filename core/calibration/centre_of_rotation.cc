#include "core/calibration/centre_of_rotation.h"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include "core/calibration/rigid_transform.h"

namespace skeltrack {
namespace {

// Fits world_from_body of `reference` in frame `f`, or nullopt.
std::optional<Eigen::Isometry3d> FitFrame(const MarkerTrajectories& trajectories,
                                          const RigidBodyReference& reference, int f) {
  std::vector<Eigen::Vector3d> in_body;
  std::vector<Eigen::Vector3d> in_world;
  for (size_t i = 0; i < reference.markers.size(); ++i) {
    if (!trajectories.Valid(f, reference.markers[i])) continue;
    in_body.push_back(reference.points_in_body[i]);
    in_world.push_back(trajectories.Position(f, reference.markers[i]));
  }
  return FitRigidTransform(in_body, in_world);
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const size_t k =
      std::min(values.size() - 1,
               static_cast<size_t>(q * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

// The mean of `points` per cubic cell of `cell_mm` (cells in first-seen
// order); `points` unchanged when cell_mm is 0.
std::vector<Eigen::Vector3d> MergePerCell(const std::vector<Eigen::Vector3d>& points,
                                          double cell_mm) {
  if (cell_mm <= 0.0) return points;
  std::map<std::array<int64_t, 3>, size_t> cell_index;
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  for (const Eigen::Vector3d& p : points) {
    const std::array<int64_t, 3> key = {
        static_cast<int64_t>(std::floor(p.x() / cell_mm)),
        static_cast<int64_t>(std::floor(p.y() / cell_mm)),
        static_cast<int64_t>(std::floor(p.z() / cell_mm))};
    const auto [it, inserted] = cell_index.emplace(key, sums.size());
    if (inserted) {
      sums.push_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    sums[it->second] += p;
    ++counts[it->second];
  }
  for (size_t i = 0; i < sums.size(); ++i) sums[i] /= static_cast<double>(counts[i]);
  return sums;
}

// The distance of `marker` to a centre fixed in its parent set's frame, in
// every frame_stride-th frame where both are known.
std::vector<double> MarkerDistancesToCentre(
    const MarkerTrajectories& trajectories,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_parent, int marker,
    const Eigen::Vector3d& centre_in_parent, int frame_stride) {
  std::vector<double> distances;
  for (int f = 0; f < trajectories.num_frames; f += frame_stride) {
    if (!world_from_parent[f] || !trajectories.Valid(f, marker)) continue;
    distances.push_back(
        (world_from_parent[f]->inverse() * trajectories.Position(f, marker) -
         centre_in_parent)
            .norm());
  }
  return distances;
}

}  // namespace

std::optional<RigidBodyReference> BuildRigidBodyReference(
    const MarkerTrajectories& trajectories, const std::vector<int>& markers,
    int frame_stride) {
  CHECK_GE(frame_stride, 1);
  if (markers.size() < 3) return std::nullopt;
  int best_frame = -1;
  size_t best_count = 0;
  for (int f = 0; f < trajectories.num_frames; ++f) {
    size_t count = 0;
    for (int m : markers) count += trajectories.Valid(f, m) ? 1 : 0;
    if (count > best_count) {
      best_count = count;
      best_frame = f;
    }
    if (count == markers.size()) break;
  }
  if (best_count < 3) return std::nullopt;
  RigidBodyReference reference;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int m : markers) {
    if (!trajectories.Valid(best_frame, m)) continue;
    reference.markers.push_back(m);
    reference.points_in_body.push_back(trajectories.Position(best_frame, m));
    centroid += trajectories.Position(best_frame, m);
  }
  centroid /= static_cast<double>(reference.markers.size());
  for (Eigen::Vector3d& p : reference.points_in_body) p -= centroid;

  // Procrustes mean: every marker of `markers` (also those missing in the
  // starting frame) averaged in the body frame over the motion.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Eigen::Vector3d> sum(markers.size(), Eigen::Vector3d::Zero());
    std::vector<int> count(markers.size(), 0);
    for (int f = 0; f < trajectories.num_frames; f += frame_stride) {
      const std::optional<Eigen::Isometry3d> world_from_body =
          FitFrame(trajectories, reference, f);
      if (!world_from_body) continue;
      const Eigen::Isometry3d body_from_world = world_from_body->inverse();
      for (size_t i = 0; i < markers.size(); ++i) {
        if (!trajectories.Valid(f, markers[i])) continue;
        sum[i] += body_from_world * trajectories.Position(f, markers[i]);
        ++count[i];
      }
    }
    RigidBodyReference next;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < markers.size(); ++i) {
      if (count[i] == 0) continue;
      next.markers.push_back(markers[i]);
      next.points_in_body.push_back(sum[i] / count[i]);
      mean += next.points_in_body.back();
    }
    if (next.markers.size() < 3) return std::nullopt;
    mean /= static_cast<double>(next.markers.size());
    for (Eigen::Vector3d& p : next.points_in_body) p -= mean;
    reference = std::move(next);
  }
  return reference;
}

std::vector<std::optional<Eigen::Isometry3d>> TrackRigidBody(
    const MarkerTrajectories& trajectories, const RigidBodyReference& reference) {
  std::vector<std::optional<Eigen::Isometry3d>> out(trajectories.num_frames);
  for (int f = 0; f < trajectories.num_frames; ++f) {
    out[f] = FitFrame(trajectories, reference, f);
  }
  return out;
}

std::string CentreOfRotationOptions::Check() const {
  if (frame_stride < 1 || frame_stride > 1000) return "frame_stride must be in [1, 1000]";
  if (max_frames < 10 || max_frames > 1000000) return "max_frames must be in [10, 1e6]";
  if (min_frames < 3 || min_frames > 1000000) return "min_frames must be in [3, 1e6]";
  if (!(weak_direction_ratio > 0.0 && weak_direction_ratio < 1.0)) {
    return "weak_direction_ratio must be in (0, 1)";
  }
  if (refine_iterations < 0 || refine_iterations > 100) {
    return "refine_iterations must be in [0, 100]";
  }
  if (!(outlier_mad_factor >= 0.0 && outlier_mad_factor <= 100.0)) {
    return "outlier_mad_factor must be in [0, 100]";
  }
  if (!(outlier_min_mm >= 0.0 && outlier_min_mm <= 1000.0)) {
    return "outlier_min_mm must be in [0, 1000]";
  }
  if (!(sample_cell_mm >= 0.0 && sample_cell_mm <= 100.0)) {
    return "sample_cell_mm must be in [0, 100]";
  }
  return "";
}

std::optional<SphereFit> FitSphereCentre(
    const std::vector<std::vector<Eigen::Vector3d>>& point_sets,
    const CentreOfRotationOptions& options, const std::optional<Eigen::Vector3d>& prior) {
  CHECK_EQ(options.Check(), "");
  int total = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const auto& set : point_sets) {
    for (const Eigen::Vector3d& p : set) origin += p;
    total += static_cast<int>(set.size());
  }
  if (total < 4) return std::nullopt;
  origin /= total;

  // Algebraic fit (Gamage & Lasenby 2002): per set k, for each point p,
  // 2 (p - mean_k p) . c = |p|^2 - mean_k |p|^2, coordinates about `origin`.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& set : point_sets) {
    if (set.size() < 2) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double mean_sq = 0.0;
    for (const Eigen::Vector3d& p : set) {
      mean += p - origin;
      mean_sq += (p - origin).squaredNorm();
    }
    mean /= static_cast<double>(set.size());
    mean_sq /= static_cast<double>(set.size());
    for (const Eigen::Vector3d& p : set) {
      const Eigen::Vector3d a = 2.0 * (p - origin - mean);
      const double b = (p - origin).squaredNorm() - mean_sq;
      normal += a * a.transpose();
      rhs += a * b;
    }
  }
  const Eigen::Vector3d prior_local =
      prior ? Eigen::Vector3d(*prior - origin) : Eigen::Vector3d::Zero();

  // Solves in the eigenbasis of `information`: well-determined directions by
  // least squares (`rhs_vector`), ill-posed ones (below weak_direction_ratio
  // of the largest eigenvalue, a hinge's axis) keep `keep`'s component.
  auto solve = [&](const Eigen::Matrix3d& information, const Eigen::Vector3d& rhs_vector,
                   const Eigen::Vector3d& base, const Eigen::Vector3d& keep) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(information);
    const double largest = eig.eigenvalues()(2);
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d v = eig.eigenvectors().col(j);
      const double lambda = eig.eigenvalues()(j);
      if (largest > 0.0 && lambda >= options.weak_direction_ratio * largest) {
        out += v * (v.dot(base) + v.dot(rhs_vector) / lambda);
      } else {
        out += v * v.dot(keep);
      }
    }
    return out;
  };
  Eigen::Vector3d centre = solve(normal, rhs, Eigen::Vector3d::Zero(), prior_local);

  // Geometric refinement by variable projection: for a given centre each
  // set's optimal radius is its mean distance; Gauss-Newton on the centre.
  auto accumulate = [&](const Eigen::Vector3d& c, Eigen::Matrix3d* information,
                        Eigen::Vector3d* gradient, std::vector<double>* radii) {
    information->setZero();
    gradient->setZero();
    radii->clear();
    double sum_sq = 0.0;
    for (const auto& set : point_sets) {
      if (set.empty()) {
        radii->push_back(0.0);
        continue;
      }
      std::vector<double> d(set.size());
      std::vector<Eigen::Vector3d> u(set.size());
      double mean_d = 0.0;
      Eigen::Vector3d mean_u = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < set.size(); ++i) {
        const Eigen::Vector3d delta = set[i] - origin - c;
        d[i] = delta.norm();
        u[i] = d[i] > 0.0 ? Eigen::Vector3d(delta / d[i]) : Eigen::Vector3d::Zero();
        mean_d += d[i];
        mean_u += u[i];
      }
      mean_d /= static_cast<double>(set.size());
      mean_u /= static_cast<double>(set.size());
      radii->push_back(mean_d);
      for (size_t i = 0; i < set.size(); ++i) {
        const Eigen::Vector3d jac = -(u[i] - mean_u);  // d residual / d centre
        const double residual = d[i] - mean_d;
        *information += jac * jac.transpose();
        *gradient -= jac * residual;
        sum_sq += residual * residual;
      }
    }
    return sum_sq;
  };
  Eigen::Matrix3d information;
  Eigen::Vector3d gradient;
  std::vector<double> radii;
  double cost = accumulate(centre, &information, &gradient, &radii);
  for (int it = 0; it < options.refine_iterations; ++it) {
    const Eigen::Vector3d candidate = solve(information, gradient, centre, centre);
    Eigen::Matrix3d next_information;
    Eigen::Vector3d next_gradient;
    std::vector<double> next_radii;
    const double next_cost =
        accumulate(candidate, &next_information, &next_gradient, &next_radii);
    if (!(next_cost < cost)) break;
    const double step = (candidate - centre).norm();
    centre = candidate;
    cost = next_cost;
    information = next_information;
    gradient = next_gradient;
    radii = next_radii;
    if (step < 1e-6) break;
  }
  // Ill-posed directions from the geometric information take the prior's component.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(information);
  SphereFit fit;
  const double largest = eig.eigenvalues()(2);
  fit.conditioning = largest > 0.0 ? eig.eigenvalues()(0) / largest : 0.0;
  if (fit.conditioning < options.weak_direction_ratio) {
    const Eigen::Vector3d v = eig.eigenvectors().col(0);
    fit.has_weak_direction = true;
    fit.weak_axis = v;
    if (prior) {
      centre += v * v.dot(prior_local - centre);
      cost = accumulate(centre, &information, &gradient, &radii);
    }
  }
  fit.centre = centre + origin;
  fit.radii_mm = radii;
  fit.num_points = total;
  fit.rms_residual_mm = std::sqrt(cost / total);
  return fit;
}

std::optional<CentreOfRotation> EstimateCentreOfRotation(
    const MarkerTrajectories& trajectories,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_parent,
    const std::vector<int>& child_markers, const CentreOfRotationOptions& options,
    const std::vector<std::optional<Eigen::Vector3d>>& prior_in_world) {
  CHECK_EQ(options.Check(), "");
  CHECK_EQ(static_cast<int>(world_from_parent.size()), trajectories.num_frames);
  std::vector<int> frames;
  for (int f = 0; f < trajectories.num_frames; f += options.frame_stride) {
    if (!world_from_parent[f]) continue;
    bool any = false;
    for (int m : child_markers) any = any || trajectories.Valid(f, m);
    if (any) frames.push_back(f);
  }
  if (static_cast<int>(frames.size()) < options.min_frames || child_markers.empty()) {
    return std::nullopt;
  }
  if (static_cast<int>(frames.size()) > options.max_frames) {
    std::vector<int> subsampled;
    for (int i = 0; i < options.max_frames; ++i) {
      subsampled.push_back(
          frames[static_cast<size_t>(i) * frames.size() / options.max_frames]);
    }
    frames = std::move(subsampled);
  }
  std::vector<std::vector<Eigen::Vector3d>> point_sets(child_markers.size());
  std::vector<double> prior_x;
  std::vector<double> prior_y;
  std::vector<double> prior_z;
  for (int f : frames) {
    const Eigen::Isometry3d parent_from_world = world_from_parent[f]->inverse();
    for (size_t k = 0; k < child_markers.size(); ++k) {
      if (!trajectories.Valid(f, child_markers[k])) continue;
      point_sets[k].push_back(parent_from_world *
                              trajectories.Position(f, child_markers[k]));
    }
    if (f < static_cast<int>(prior_in_world.size()) && prior_in_world[f]) {
      const Eigen::Vector3d p = parent_from_world * *prior_in_world[f];
      prior_x.push_back(p.x());
      prior_y.push_back(p.y());
      prior_z.push_back(p.z());
    }
  }
  for (std::vector<Eigen::Vector3d>& set : point_sets) {
    set = MergePerCell(set, options.sample_cell_mm);
  }
  std::optional<Eigen::Vector3d> prior_in_parent;
  if (!prior_x.empty()) {
    prior_in_parent = Eigen::Vector3d(Percentile(prior_x, 0.5), Percentile(prior_y, 0.5),
                                      Percentile(prior_z, 0.5));
  }
  std::optional<SphereFit> fit = FitSphereCentre(point_sets, options, prior_in_parent);
  if (!fit) return std::nullopt;
  // One round of trimming: samples off their sphere by more than
  // outlier_mad_factor robust sigmas (a swapped label, a parent frame from
  // a mislabelled marker) are dropped and the centre refitted.
  if (options.outlier_mad_factor > 0.0) {
    std::vector<double> abs_residuals;
    for (size_t k = 0; k < point_sets.size(); ++k) {
      for (const Eigen::Vector3d& p : point_sets[k]) {
        abs_residuals.push_back(std::abs((p - fit->centre).norm() - fit->radii_mm[k]));
      }
    }
    const double sigma = 1.4826 * Percentile(abs_residuals, 0.5);
    const double limit =
        std::max(options.outlier_min_mm, options.outlier_mad_factor * sigma);
    std::vector<std::vector<Eigen::Vector3d>> inliers(point_sets.size());
    size_t dropped = 0;
    for (size_t k = 0; k < point_sets.size(); ++k) {
      for (const Eigen::Vector3d& p : point_sets[k]) {
        if (std::abs((p - fit->centre).norm() - fit->radii_mm[k]) <= limit) {
          inliers[k].push_back(p);
        } else {
          ++dropped;
        }
      }
    }
    if (dropped > 0) {
      if (std::optional<SphereFit> refit =
              FitSphereCentre(inliers, options, prior_in_parent)) {
        fit = refit;
        point_sets = std::move(inliers);
      }
    }
  }
  CentreOfRotation out;
  out.fit = *fit;
  out.centre_in_parent = fit->centre;
  out.frames_used = static_cast<int>(frames.size());
  for (const auto& set : point_sets) {
    if (set.size() < 2) continue;
    Eigen::Vector3d mean_direction = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> directions;
    for (const Eigen::Vector3d& p : set) {
      const Eigen::Vector3d d = p - fit->centre;
      if (d.norm() <= 0.0) continue;
      directions.push_back(d.normalized());
      mean_direction += directions.back();
    }
    if (directions.empty() || mean_direction.norm() <= 0.0) continue;
    mean_direction.normalize();
    // Angular extent: from the direction farthest from the mean (its 99th
    // percentile, robust to outliers), the 99th percentile of the angles to it.
    std::vector<double> angles;
    for (const Eigen::Vector3d& d : directions) {
      angles.push_back(std::acos(std::clamp(d.dot(mean_direction), -1.0, 1.0)));
    }
    const double far_angle = Percentile(angles, 0.99);
    Eigen::Vector3d far = directions.front();
    double closest = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < directions.size(); ++i) {
      if (std::abs(angles[i] - far_angle) < closest) {
        closest = std::abs(angles[i] - far_angle);
        far = directions[i];
      }
    }
    std::vector<double> spread;
    for (const Eigen::Vector3d& d : directions) {
      spread.push_back(std::acos(std::clamp(d.dot(far), -1.0, 1.0)));
    }
    out.coverage_deg =
        std::max(out.coverage_deg, Percentile(spread, 0.99) * 180.0 / M_PI);
  }
  return out;
}

double MarkerSphereResidual(
    const MarkerTrajectories& trajectories,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_parent, int marker,
    const Eigen::Vector3d& centre_in_parent, int frame_stride, int min_frames) {
  CHECK_GE(frame_stride, 1);
  std::vector<double> distances = MarkerDistancesToCentre(
      trajectories, world_from_parent, marker, centre_in_parent, frame_stride);
  if (static_cast<int>(distances.size()) < min_frames) {
    return std::numeric_limits<double>::infinity();
  }
  double mean = 0.0;
  for (double d : distances) mean += d;
  mean /= static_cast<double>(distances.size());
  double sum_sq = 0.0;
  for (double d : distances) sum_sq += (d - mean) * (d - mean);
  return std::sqrt(sum_sq / static_cast<double>(distances.size()));
}

double MarkerSphereDeviation(
    const MarkerTrajectories& trajectories,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_parent, int marker,
    const Eigen::Vector3d& centre_in_parent, double quantile, int frame_stride,
    int min_frames) {
  CHECK_GE(frame_stride, 1);
  CHECK(quantile > 0.0 && quantile <= 1.0);
  std::vector<double> distances = MarkerDistancesToCentre(
      trajectories, world_from_parent, marker, centre_in_parent, frame_stride);
  if (static_cast<int>(distances.size()) < min_frames) {
    return std::numeric_limits<double>::infinity();
  }
  std::vector<double> sorted = distances;
  const size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + mid, sorted.end());
  const double median = sorted[mid];
  for (double& d : distances) d = std::abs(d - median);
  const size_t k = std::min(distances.size() - 1,
                            static_cast<size_t>(quantile * (distances.size() - 1) + 0.5));
  std::nth_element(distances.begin(), distances.begin() + k, distances.end());
  return distances[k];
}

}  // namespace skeltrack
