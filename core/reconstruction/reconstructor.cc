#include "core/reconstruction/reconstructor.h"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <queue>

namespace skeltrack {
namespace {

// Depth reweighting rounds of the linear triangulation (HZ 12.2 "iterative
// linear"); two are enough for marker-scale noise.
constexpr int kReweightRounds = 2;

void SortByCamera(CentroidList* refs) {
  std::sort(refs->begin(), refs->end(), [](const CentroidRef& x, const CentroidRef& y) {
    return x.camera < y.camera;
  });
}

bool HasCamera(const CentroidList& refs, int camera) {
  for (const CentroidRef& r : refs) {
    if (r.camera == camera) return true;
  }
  return false;
}

}  // namespace

std::string ReconstructionOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<ReconstructionOptions>& ReconstructionOptions::Registry() {
  using O = ReconstructionOptions;
  static const OptionRegistry<O> registry{{
      {"epipolar-band", "Half-width of the epipolar band for stereo matches", "px",
       &O::epipolar_band_px, 0.01, 100.0},
      {"reprojection-tolerance",
       "Radius around a re-projected 3-D point in which a further camera's centroid is "
       "collected",
       "px", &O::reprojection_tolerance_px, 0.01, 100.0},
      {"max-residual", "Largest mean reprojection residual of an accepted 3-D point",
       "px", &O::max_residual_px, 0.01, 100.0},
      {"merge-distance", "3-D points closer than this are one marker and merge", "mm",
       &O::merge_distance_mm, 0.0, 100.0},
      {"min-depth", "Smallest depth in front of a camera of a reconstructed point", "mm",
       &O::min_depth_mm, 0.0, 1e6},
      {"foreign-pair",
       "A two-camera point with a centroid this close to the image of a point of three "
       "or "
       "more other cameras is dropped (0: off)",
       "px", &O::foreign_pair_px, 0.0, 100.0},
      {"floor-margin",
       "A point this far below a shiny floor found by its mirror images is a floor "
       "reflection (0: no floor test)",
       "mm", &O::floor_margin_mm, 0.0, 1e5},
      {"tolerance-focal",
       "A camera of a shorter focal length has its pixel tolerances scaled by focal / "
       "this, to half at most (0: off)",
       "px", &O::tolerance_focal_px, 0.0, 1e6},
  }};
  return registry;
}

Reconstructor::Reconstructor(std::vector<Camera> cameras,
                             const ReconstructionOptions& options)
    : cameras_(std::move(cameras)), options_(options) {
  const std::string problem = options_.Check();
  CHECK(problem.empty()) << problem;
  constexpr double kMinToleranceScale = 0.5;
  for (const Camera& camera : cameras_) {
    const double focal = 0.5 * (camera.K(0, 0) + camera.K(1, 1));
    focal_px_.push_back(focal);
    tolerance_scale_.push_back(
        options_.tolerance_focal_px > 0.0
            ? std::clamp(focal / options_.tolerance_focal_px, kMinToleranceScale, 1.0)
            : 1.0);
  }
  for (int a = 0; a < NumCameras(); ++a) {
    for (int b = a + 1; b < NumCameras(); ++b) {
      pairs_.push_back(CameraPairGeometry::Make(
          cameras_[a], cameras_[b], a, b,
          options_.epipolar_band_px *
              std::min(tolerance_scale_[a], tolerance_scale_[b])));
    }
  }
}

double Reconstructor::ResidualLimitPx(const CentroidList& refs) const {
  if (refs.empty()) return options_.max_residual_px;
  double sum = 0.0;
  for (const CentroidRef& ref : refs) sum += tolerance_scale_[ref.camera];
  return options_.max_residual_px * sum / static_cast<double>(refs.size());
}

std::optional<ReconstructedPoint> Reconstructor::Triangulate(
    const FrameObservations& obs, const CentroidList& refs) const {
  return TriangulateWithWorst(obs, refs, nullptr, nullptr);
}

std::optional<ReconstructedPoint> Reconstructor::TriangulateWithWorst(
    const FrameObservations& obs, const CentroidList& refs, double* worst_px,
    size_t* worst_index) const {
  if (refs.size() < 2) return std::nullopt;
  // Each camera's two rows of the DLT system (HZ 12.2) give a fixed 3x3
  // normal-equation block and right-hand side; the depth reweighting only
  // scales them, so they are formed once and each round sums them weighted
  // and solves the symmetric 3x3 system in closed form (cofactors). Kept on
  // the stack (a rig has a few dozen cameras at most).
  struct Normal {
    std::array<double, 6> ata;  // xx xy xz yy yz zz
    std::array<double, 3> atb;
    double weight;
  };
  constexpr size_t kStackCameras = 64;
  std::array<Normal, kStackCameras> stack_normals;
  std::vector<Normal> heap_normals;
  Normal* normals = stack_normals.data();
  if (refs.size() > kStackCameras) {
    heap_normals.resize(refs.size());
    normals = heap_normals.data();
  }
  const size_t n = refs.size();
  for (size_t k = 0; k < n; ++k) {
    const Camera& camera = cameras_[refs[k].camera];
    const Eigen::Vector2d& uv = obs.normalized[refs[k].camera][refs[k].index];
    const Eigen::Matrix3d& r = camera.cam_from_world_rotation;
    const Eigen::Vector3d& t = camera.cam_from_world_translation_mm;
    Normal& normal = normals[k];
    normal.ata.fill(0.0);
    normal.atb.fill(0.0);
    normal.weight = 1.0;
    for (int axis = 0; axis < 2; ++axis) {
      const double x = r(axis, 0) - uv[axis] * r(2, 0);
      const double y = r(axis, 1) - uv[axis] * r(2, 1);
      const double z = r(axis, 2) - uv[axis] * r(2, 2);
      const double rhs = uv[axis] * t.z() - t[axis];
      normal.ata[0] += x * x;
      normal.ata[1] += x * y;
      normal.ata[2] += x * z;
      normal.ata[3] += y * y;
      normal.ata[4] += y * z;
      normal.ata[5] += z * z;
      normal.atb[0] += rhs * x;
      normal.atb[1] += rhs * y;
      normal.atb[2] += rhs * z;
    }
  }
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  for (int round = 0; round <= kReweightRounds; ++round) {
    std::array<double, 6> a{};
    std::array<double, 3> b{};
    for (size_t k = 0; k < n; ++k) {
      const Normal& normal = normals[k];
      const double w_sq = normal.weight * normal.weight;
      for (int e = 0; e < 6; ++e) a[e] += w_sq * normal.ata[e];
      for (int e = 0; e < 3; ++e) b[e] += w_sq * normal.atb[e];
    }
    const double c00 = a[3] * a[5] - a[4] * a[4];
    const double c01 = a[2] * a[4] - a[1] * a[5];
    const double c02 = a[1] * a[4] - a[2] * a[3];
    const double c11 = a[0] * a[5] - a[2] * a[2];
    const double c12 = a[1] * a[2] - a[0] * a[4];
    const double c22 = a[0] * a[3] - a[1] * a[1];
    const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    if (!(std::abs(det) > 0.0)) return std::nullopt;
    const double inv_det = 1.0 / det;
    point = Eigen::Vector3d((c00 * b[0] + c01 * b[1] + c02 * b[2]) * inv_det,
                            (c01 * b[0] + c11 * b[1] + c12 * b[2]) * inv_det,
                            (c02 * b[0] + c12 * b[1] + c22 * b[2]) * inv_det);
    if (!point.allFinite()) return std::nullopt;
    for (size_t k = 0; k < n; ++k) {
      const Camera& camera = cameras_[refs[k].camera];
      const double depth = camera.cam_from_world_rotation.row(2).dot(point) +
                           camera.cam_from_world_translation_mm.z();
      if (!(depth >= options_.min_depth_mm)) return std::nullopt;
      normals[k].weight = focal_px_[refs[k].camera] / depth;
    }
  }
  ReconstructedPoint result;
  if (floor_ && options_.floor_margin_mm > 0.0 &&
      floor_->HeightOf(point) < -options_.floor_margin_mm) {
    return std::nullopt;  // a mirror image in the floor
  }
  result.position_in_world_mm = point;
  result.centroids = refs;
  SortByCamera(&result.centroids);
  double sum_px = 0.0;
  double worst = -1.0;
  size_t worst_k = 0;
  for (size_t k = 0; k < result.centroids.size(); ++k) {
    const CentroidRef& ref = result.centroids[k];
    const std::optional<Eigen::Vector2d> pixel = cameras_[ref.camera].Project(point);
    if (!pixel) return std::nullopt;
    const double error_px = (*pixel - obs.pixels[ref.camera][ref.index]).norm();
    sum_px += error_px;
    const double scaled_px = error_px / tolerance_scale_[ref.camera];
    if (scaled_px > worst) {
      worst = scaled_px;
      worst_k = k;
    }
  }
  if (worst_px != nullptr) *worst_px = worst;
  if (worst_index != nullptr) *worst_index = worst_k;
  result.residual_px = sum_px / static_cast<double>(result.centroids.size());
  result.origin =
      result.centroids.size() >= 3 ? PointOrigin::kTrinocular : PointOrigin::kBinocular;
  return result;
}

std::optional<ReconstructedPoint> Reconstructor::TriangulatePruned(
    const FrameObservations& obs, CentroidList refs) const {
  // Drop the worst camera while the mean residual is too high or one camera
  // is farther off than a re-projection would have collected (the worst
  // camera comes with the triangulation's own residuals).
  double worst_px = 0.0;
  size_t worst = 0;
  std::optional<ReconstructedPoint> point =
      TriangulateWithWorst(obs, refs, &worst_px, &worst);
  while (point && point->centroids.size() > 2) {
    if (point->residual_px <= ResidualLimitPx(point->centroids) &&
        worst_px <= options_.reprojection_tolerance_px) {
      break;
    }
    refs = std::move(point->centroids);
    refs.erase(refs.begin() + static_cast<std::ptrdiff_t>(worst));
    point = TriangulateWithWorst(obs, refs, &worst_px, &worst);
  }
  if (point && point->residual_px > ResidualLimitPx(point->centroids))
    return std::nullopt;
  return point;
}

std::optional<ReconstructedPoint> Reconstructor::SwapToNearest(
    const FrameObservations& obs, const CentroidOwners& owners,
    ReconstructedPoint point) const {
  bool changed = false;
  for (CentroidRef& ref : point.centroids) {
    const std::optional<Eigen::Vector2d> pixel =
        cameras_[ref.camera].Project(point.position_in_world_mm);
    if (!pixel) continue;
    const std::vector<int>& owner = owners[ref.camera];
    const double current_px = (*pixel - obs.pixels[ref.camera][ref.index]).norm();
    const int j = obs.pixel_index[ref.camera].Nearest(
        *pixel, current_px, [&](int i) { return owner[i] < 0 && i != ref.index; });
    if (j >= 0 && (obs.pixels[ref.camera][j] - *pixel).norm() < current_px) {
      ref.index = j;
      changed = true;
    }
  }
  if (!changed) return point;
  return TriangulatePruned(obs, std::move(point.centroids));
}

bool Reconstructor::CollectFurther(const FrameObservations& obs,
                                   const CentroidOwners& owners,
                                   const ReconstructedPoint& point,
                                   CentroidList* extended) const {
  bool any = false;
  for (int c = 0; c < NumCameras(); ++c) {
    if (HasCamera(point.centroids, c) || obs.pixels[c].empty()) continue;
    const double tolerance_px = options_.reprojection_tolerance_px * tolerance_scale_[c];
    const std::optional<Eigen::Vector2d> pixel =
        cameras_[c].Project(point.position_in_world_mm);
    if (!pixel || !cameras_[c].InImage(*pixel, -tolerance_px)) continue;
    const std::vector<int>& owner = owners[c];
    const int j = obs.pixel_index[c].Nearest(*pixel, tolerance_px,
                                             [&](int i) { return owner[i] < 0; });
    if (j < 0) continue;
    if (!any) {
      // Copied only when a camera is added (most points gain none).
      extended->reserve(static_cast<size_t>(NumCameras()));
      extended->assign(point.centroids.begin(), point.centroids.end());
      any = true;
    }
    extended->push_back({c, j});
  }
  if (any) SortByCamera(extended);
  return any;
}

std::optional<ReconstructedPoint> Reconstructor::BuildPoint(
    const FrameObservations& obs, CentroidList refs, const CentroidOwners& owners) const {
  std::optional<ReconstructedPoint> point = TriangulatePruned(obs, std::move(refs));
  if (!point) return std::nullopt;
  if (point->centroids.size() >= 3) point = SwapToNearest(obs, owners, std::move(*point));
  if (!point) return std::nullopt;
  CentroidList extended;
  if (!CollectFurther(obs, owners, *point, &extended)) return point;
  std::optional<ReconstructedPoint> refined = TriangulatePruned(obs, std::move(extended));
  if (refined && refined->centroids.size() >= point->centroids.size()) return refined;
  return point;
}

std::optional<ReconstructedPoint> Reconstructor::ReconstructNear(
    const FrameObservations& obs, const Eigen::Vector3d& predicted_in_world_mm,
    double radius_mm, const CentroidOwners& owners) const {
  CentroidList refs;
  for (int c = 0; c < NumCameras(); ++c) {
    if (obs.pixels[c].empty()) continue;
    const double depth_mm = cameras_[c].WorldToCamera(predicted_in_world_mm).z();
    if (!(depth_mm >= options_.min_depth_mm)) continue;
    const std::optional<Eigen::Vector2d> pixel =
        cameras_[c].Project(predicted_in_world_mm);
    if (!pixel) continue;
    const double radius_px = focal_px_[c] * radius_mm / depth_mm +
                             options_.reprojection_tolerance_px * tolerance_scale_[c];
    if (!cameras_[c].InImage(*pixel, -radius_px)) continue;
    const std::vector<int>& owner = owners[c];
    const int j = obs.pixel_index[c].Nearest(*pixel, radius_px,
                                             [&](int i) { return owner[i] < 0; });
    if (j >= 0) refs.push_back({c, j});
  }
  if (refs.size() < 2) return std::nullopt;
  // The nearest centroid of a camera may be a neighbour's: BuildPoint prunes
  // it, swaps in a nearer one and collects the cameras the search missed.
  std::optional<ReconstructedPoint> point = BuildPoint(obs, refs, owners);
  if (!point) return std::nullopt;
  if ((point->position_in_world_mm - predicted_in_world_mm).norm() > radius_mm) {
    return std::nullopt;
  }
  point->origin = PointOrigin::kTracked;
  return point;
}

int Reconstructor::AddPoint(ReconstructedPoint point,
                            std::vector<ReconstructedPoint>* points,
                            CentroidOwners* owners) {
  const int index = static_cast<int>(points->size());
  for (const CentroidRef& ref : point.centroids) {
    CHECK_LT((*owners)[ref.camera][ref.index], 0) << "centroid used twice";
    (*owners)[ref.camera][ref.index] = index;
  }
  points->push_back(std::move(point));
  return index;
}

StereoStats Reconstructor::MatchStereo(const FrameObservations& obs, bool binocular,
                                       std::vector<ReconstructedPoint>* points,
                                       CentroidOwners* owners) const {
  StereoStats stats;
  const size_t min_cameras = binocular ? 2 : 3;
  const PointOrigin origin =
      binocular ? PointOrigin::kBinocular : PointOrigin::kTrinocular;
  std::vector<ReconstructedPoint> deferred;
  std::vector<int> matches;
  std::vector<bool> free_b;
  for (const CameraPairGeometry& pair : pairs_) {
    const int a = pair.camera_a, b = pair.camera_b;
    const std::vector<int>& owner_a = (*owners)[a];
    const std::vector<int>& owner_b = (*owners)[b];
    const bool any_a =
        std::any_of(owner_a.begin(), owner_a.end(), [](int o) { return o < 0; });
    free_b.assign(owner_b.size(), false);
    bool any_b = false;
    for (size_t j = 0; j < owner_b.size(); ++j) {
      free_b[j] = owner_b[j] < 0;
      any_b = any_b || free_b[j];
    }
    if (!any_a || !any_b) continue;
    const EpipolarIndex index(pair, obs.normalized[b], free_b);
    for (int i = 0; i < obs.NumCentroids(a); ++i) {
      if (owner_a[i] >= 0) continue;
      ++stats.pair_queries;
      matches.clear();
      index.ForEachInBand(obs.normalized[a][i], [&](int j) {
        if (owner_b[j] < 0) matches.push_back(j);
      });
      stats.band_candidates += static_cast<int>(matches.size());
      std::vector<ReconstructedPoint> valid;
      for (int j : matches) {
        std::optional<ReconstructedPoint> point =
            BuildPoint(obs, {{a, i}, {b, j}}, *owners);
        if (point && point->centroids.size() >= min_cameras) valid.push_back(*point);
      }
      if (!binocular && matches.size() == 1 && valid.size() == 1) {
        valid[0].origin = origin;
        AddPoint(std::move(valid[0]), points, owners);
        ++stats.immediate;
        continue;
      }
      for (ReconstructedPoint& point : valid) deferred.push_back(std::move(point));
    }
  }
  // Ambiguity resolution: more cameras first, then the smaller residual; a
  // candidate that lost some centroids to a better one is re-built from the
  // rest and competes again.
  auto worse = [](const ReconstructedPoint& x, const ReconstructedPoint& y) {
    if (x.centroids.size() != y.centroids.size()) {
      return x.centroids.size() < y.centroids.size();
    }
    return x.residual_px > y.residual_px;
  };
  std::priority_queue<ReconstructedPoint, std::vector<ReconstructedPoint>,
                      decltype(worse)>
      queue(worse, std::move(deferred));
  while (!queue.empty()) {
    ReconstructedPoint point = queue.top();
    queue.pop();
    CentroidList free_refs;
    for (const CentroidRef& ref : point.centroids) {
      if ((*owners)[ref.camera][ref.index] < 0) free_refs.push_back(ref);
    }
    if (free_refs.size() == point.centroids.size()) {
      point.origin = origin;
      AddPoint(std::move(point), points, owners);
      ++stats.resolved;
      continue;
    }
    ++stats.dropped;
    if (free_refs.size() < min_cameras) continue;
    std::optional<ReconstructedPoint> rebuilt =
        TriangulatePruned(obs, std::move(free_refs));
    if (rebuilt && rebuilt->centroids.size() >= min_cameras)
      queue.push(std::move(*rebuilt));
  }
  return stats;
}

int Reconstructor::DropForeignPairs(const FrameObservations& obs,
                                    std::vector<ReconstructedPoint>* points,
                                    CentroidOwners* owners,
                                    std::vector<int>* old_to_new) const {
  const int n = static_cast<int>(points->size());
  old_to_new->resize(n);
  std::iota(old_to_new->begin(), old_to_new->end(), 0);
  if (options_.foreign_pair_px <= 0.0) return 0;
  // The cameras whose centroids two-camera points use.
  const int num_cameras = std::min(obs.NumCameras(), NumCameras());
  std::vector<uint8_t> pair_camera(num_cameras, 0);
  bool any_pair = false;
  for (const ReconstructedPoint& p : *points) {
    if (p.centroids.size() != 2) continue;
    any_pair = true;
    for (const CentroidRef& ref : p.centroids) {
      if (ref.camera < num_cameras) pair_camera[ref.camera] = 1;
    }
  }
  if (!any_pair) return 0;
  std::vector<uint8_t> foreign(n, 0);
  int removed = 0;
  for (const ReconstructedPoint& big : *points) {
    if (big.centroids.size() < 3) continue;
    for (int c = 0; c < num_cameras; ++c) {
      if (!pair_camera[c]) continue;
      bool uses = false;
      for (const CentroidRef& ref : big.centroids) uses = uses || ref.camera == c;
      if (uses) continue;
      const std::optional<Eigen::Vector2d> image =
          cameras_[c].Project(big.position_in_world_mm);
      if (!image) continue;
      obs.pixel_index[c].ForEachWithin(
          *image, options_.foreign_pair_px * tolerance_scale_[c], [&](int index, double) {
            const int owner = (*owners)[c][index];
            if (owner < 0 || owner >= n || (*points)[owner].centroids.size() != 2) return;
            if (!foreign[owner]) ++removed;
            foreign[owner] = 1;
          });
    }
  }
  if (removed == 0) return 0;
  return RemovePoints(foreign, points, owners, old_to_new);
}

int RemovePoints(const std::vector<uint8_t>& remove,
                 std::vector<ReconstructedPoint>* points, CentroidOwners* owners,
                 std::vector<int>* old_to_new) {
  const int n = static_cast<int>(points->size());
  CHECK_EQ(static_cast<int>(remove.size()), n);
  old_to_new->resize(n);
  std::vector<ReconstructedPoint> kept;
  kept.reserve(n);
  for (int i = 0; i < n; ++i) {
    if (remove[i]) {
      for (const CentroidRef& ref : (*points)[i].centroids)
        (*owners)[ref.camera][ref.index] = -1;
      (*old_to_new)[i] = -1;
      continue;
    }
    (*old_to_new)[i] = static_cast<int>(kept.size());
    kept.push_back(std::move((*points)[i]));
  }
  const int removed = n - static_cast<int>(kept.size());
  *points = std::move(kept);
  for (int i = 0; i < static_cast<int>(points->size()); ++i) {
    for (const CentroidRef& ref : (*points)[i].centroids)
      (*owners)[ref.camera][ref.index] = i;
  }
  return removed;
}

std::vector<int> Reconstructor::MergeDuplicates(const FrameObservations& obs,
                                                std::vector<ReconstructedPoint>* points,
                                                CentroidOwners* owners,
                                                int* merged_count) const {
  const int n = static_cast<int>(points->size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const double limit_sq = options_.merge_distance_mm * options_.merge_distance_mm;
  // Sweep along x so that only neighbours are compared.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return (*points)[x].position_in_world_mm.x() < (*points)[y].position_in_world_mm.x();
  });
  bool any = false;
  for (int u = 0; u < n; ++u) {
    const Eigen::Vector3d& pu = (*points)[order[u]].position_in_world_mm;
    for (int v = u + 1; v < n; ++v) {
      const Eigen::Vector3d& pv = (*points)[order[v]].position_in_world_mm;
      if (pv.x() - pu.x() > options_.merge_distance_mm) break;
      if ((pu - pv).squaredNorm() <= limit_sq) {
        parent[find(order[u])] = find(order[v]);
        any = true;
      }
    }
  }
  std::vector<int> old_to_new(n);
  if (merged_count != nullptr) *merged_count = 0;
  if (!any) {
    std::iota(old_to_new.begin(), old_to_new.end(), 0);
    return old_to_new;
  }
  std::vector<std::vector<int>> groups(n);
  for (int i = 0; i < n; ++i) groups[find(i)].push_back(i);
  std::vector<ReconstructedPoint> merged_points;
  std::vector<int> new_of_root(n, -1);
  for (int root = 0; root < n; ++root) {
    const std::vector<int>& group = groups[root];
    if (group.empty()) continue;
    // The member with most cameras (then smallest residual) leads.
    int lead = group[0];
    for (int m : group) {
      const ReconstructedPoint& pm = (*points)[m];
      const ReconstructedPoint& pl = (*points)[lead];
      if (pm.centroids.size() > pl.centroids.size() ||
          (pm.centroids.size() == pl.centroids.size() &&
           pm.residual_px < pl.residual_px)) {
        lead = m;
      }
    }
    ReconstructedPoint result = (*points)[lead];
    if (group.size() > 1) {
      // Union, one centroid per camera: the one nearest the lead's projection.
      CentroidList refs = result.centroids;
      for (int m : group) {
        if (m == lead) continue;
        for (const CentroidRef& ref : (*points)[m].centroids) {
          if (!HasCamera(refs, ref.camera)) refs.push_back(ref);
        }
      }
      std::optional<ReconstructedPoint> combined =
          TriangulatePruned(obs, std::move(refs));
      if (combined && combined->centroids.size() >= result.centroids.size()) {
        combined->origin = result.origin;
        result = std::move(*combined);
      }
      if (merged_count != nullptr) *merged_count += static_cast<int>(group.size()) - 1;
    }
    new_of_root[root] = static_cast<int>(merged_points.size());
    merged_points.push_back(std::move(result));
  }
  for (int i = 0; i < n; ++i) old_to_new[i] = new_of_root[find(i)];
  for (std::vector<int>& owner : *owners) std::fill(owner.begin(), owner.end(), -1);
  for (size_t p = 0; p < merged_points.size(); ++p) {
    for (const CentroidRef& ref : merged_points[p].centroids) {
      (*owners)[ref.camera][ref.index] = static_cast<int>(p);
    }
  }
  *points = std::move(merged_points);
  return old_to_new;
}

}  // namespace skeltrack
