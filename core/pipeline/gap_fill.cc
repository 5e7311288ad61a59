#include "core/pipeline/gap_fill.h"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include "core/geometry/intersection.h"

namespace skeltrack {
namespace {

bool Measured(MarkerSource source) {
  return source != MarkerSource::kPredicted && source != MarkerSource::kMissing;
}

// The rigid-body fill's donors: the nearest few that kept their distance.
constexpr size_t kRigidDonors = 4;
// A donor further than this from the label is another body part's (the 32
// suite captures: 250, 400 mm and no limit 98.806 / 98.836 / 98.835 % on the
// 19, 98.870 / 98.894 / 98.873 % on the 13). mm.
constexpr double kMaxDonorDistanceMm = 400.0;
// Donors nearly on a line leave the turn about it free. mm.
constexpr double kMinDonorSpreadMm = 10.0;

// The second singular value of the centred points: their spread across the
// line that fits them best.
double Spread(const Eigen::Matrix3Xd& points) {
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
  return svd.singularValues()(1) / std::sqrt(static_cast<double>(points.cols()));
}

}  // namespace

std::string GapFillOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<GapFillOptions>& GapFillOptions::Registry() {
  using O = GapFillOptions;
  static const OptionRegistry<O> registry{{
      {"gap-fill",
       "Once tracked, fill the frames a label was placed by the model from the measured "
       "frames on either side",
       "", &O::enabled, 0.0, 1.0},
      {"gap-interpolate",
       "A placed run of at most this many frames between two measured ones is "
       "interpolated linearly",
       "frames", &O::max_interpolated_frames, 0.0, 1e6},
      {"gap-min-separation",
       "A filled position nearer than this to another label's point stays placed", "mm",
       &O::min_separation_mm, 0.0, 1e6},
      {"gap-max-correction",
       "A longer run is corrected to meet its measured sides unless they are further "
       "than this from the placement",
       "mm", &O::max_correction_mm, 1e-3, 1e6},
      {"gap-ray-snap",
       "Once filled, a placed frame a free centroid's ray passes this near moves onto "
       "it (0: off)",
       "mm", &O::ray_snap_gate_mm, 0.0, 1e3},
      {"gap-ray-ambiguity",
       "A ray is snapped to only when no other ray or label lies this much (or 0.75 of "
       "its distance) beyond it",
       "mm", &O::ray_snap_ambiguity_mm, 0.0, 1e3},
      {"gap-rigid-max",
       "A run of at most this many frames between measured ones follows the rigid motion "
       "of three labels measured through it (0: off)",
       "frames", &O::rigid_max_frames, 0.0, 1e6},
      {"gap-rigid-tolerance",
       "A donor's distance to the label may differ this much between the run's two sides",
       "mm", &O::rigid_tolerance_mm, 1e-3, 1e6},
      {"gap-rounds", "Rounds of filling then snapping to rays", "", &O::rounds, 1.0,
       10.0},
  }};
  return registry;
}

GapFillStats FillPlacedGaps(const GapFillOptions& options, TrackResult* result,
                            const SegmentRotationFn& segment_rotation,
                            std::vector<uint8_t>* filled) {
  CHECK_EQ(options.Check(), "");
  CHECK(filled == nullptr || filled->size() == result->points.size());
  GapFillStats stats;
  if (!options.enabled) return stats;
  const int n = result->num_frames;
  auto point = [&](int f, int l) -> LabelledPoint& { return result->At(f, l); };
  auto measured = [&](int f, int l) {
    return f >= 0 && f < n && Measured(point(f, l).source);
  };
  // Nearest distance from p to another label's point (measured, placed or
  // filled) in frame f.
  auto nearest_other = [&](int f, int l, const Eigen::Vector3d& p) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < result->NumLabels(); ++k) {
      if (k == l || point(f, k).source == MarkerSource::kMissing) continue;
      best = std::min(best, (point(f, k).position_mm - p).norm());
    }
    return best;
  };
  // Moves label l in frame f to p unless p is on another's marker.
  auto fill = [&](int f, int l, const Eigen::Vector3d& p) {
    LabelledPoint& out = point(f, l);
    if (nearest_other(f, l, p) < options.min_separation_mm &&
        nearest_other(f, l, out.position_mm) >= options.min_separation_mm) {
      ++stats.frames_kept_apart;
      return;
    }
    out.position_mm = p;
    ++stats.frames_filled;
    if (filled) (*filled)[static_cast<size_t>(f) * result->NumLabels() + l] = 1;
  };
  for (int l = 0; l < result->NumLabels(); ++l) {
    for (int f = 0; f < n;) {
      if (point(f, l).source != MarkerSource::kPredicted) {
        ++f;
        continue;
      }
      int g = f;
      while (g + 1 < n && point(g + 1, l).source == MarkerSource::kPredicted) ++g;
      const int a = f - 1;
      const int b = g + 1;
      const int length = g - f + 1;
      const bool before = measured(a, l);
      const bool after = measured(b, l);
      if (before && after && length <= options.max_interpolated_frames) {
        const Eigen::Vector3d pa = point(a, l).position_mm;
        const Eigen::Vector3d pb = point(b, l).position_mm;
        for (int x = f; x <= g; ++x) {
          const double t = static_cast<double>(x - a) / (b - a);
          fill(x, l, (1.0 - t) * pa + t * pb);
        }
        ++stats.runs_interpolated;
        f = b;
        continue;
      }
      // The rigid-body fill from donors measured through the run.
      if (before && after && length <= options.rigid_max_frames) {
        const Eigen::Vector3d pa = point(a, l).position_mm;
        const Eigen::Vector3d pb = point(b, l).position_mm;
        std::vector<std::pair<double, int>> donors;
        for (int k = 0; k < result->NumLabels(); ++k) {
          if (k == l) continue;
          bool through = true;
          for (int x = a; x <= b && through; ++x) through = measured(x, k);
          if (!through) continue;
          const double da = (point(a, k).position_mm - pa).norm();
          const double db = (point(b, k).position_mm - pb).norm();
          const double score = std::abs(da - db) + 0.1 * da;
          if (score <= options.rigid_tolerance_mm && da <= kMaxDonorDistanceMm)
            donors.emplace_back(score, k);
        }
        std::sort(donors.begin(), donors.end());
        if (donors.size() > kRigidDonors) donors.resize(kRigidDonors);
        auto positions = [&](int x) {
          Eigen::Matrix3Xd m(3, donors.size());
          for (size_t d = 0; d < donors.size(); ++d)
            m.col(d) = point(x, donors[d].second).position_mm;
          return m;
        };
        const Eigen::Matrix3Xd at_a = positions(a);
        const Eigen::Matrix3Xd at_b = positions(b);
        if (donors.size() >= 3 && Spread(at_a) >= kMinDonorSpreadMm &&
            Spread(at_b) >= kMinDonorSpreadMm) {
          for (int x = f; x <= g; ++x) {
            const Eigen::Matrix3Xd at_x = positions(x);
            const Eigen::Vector3d qa =
                Eigen::Affine3d(Eigen::umeyama(at_a, at_x, false)) * pa;
            const Eigen::Vector3d qb =
                Eigen::Affine3d(Eigen::umeyama(at_b, at_x, false)) * pb;
            const double t = static_cast<double>(x - a) / (b - a);
            fill(x, l, (1.0 - t) * qa + t * qb);
          }
          ++stats.runs_rigid;
          f = b;
          continue;
        }
      }
      // Where a measured side m continues to at the run's end e next to it
      // (its position plus its velocity: from the measured frame beyond it,
      // else the placement's) less the placement there.
      auto side = [&](int m, int e, int step) -> std::optional<Eigen::Vector3d> {
        if (!measured(m, l)) return std::nullopt;
        const Eigen::Vector3d pm = point(m, l).position_mm;
        Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
        if (measured(m - step, l)) {
          velocity = pm - point(m - step, l).position_mm;
        } else if (length > 1) {
          velocity = point(e + step, l).position_mm - point(e, l).position_mm;
        }
        const Eigen::Vector3d correction = pm + velocity - point(e, l).position_mm;
        if (!(correction.norm() <= options.max_correction_mm)) return std::nullopt;
        return correction;
      };
      const std::optional<Eigen::Vector3d> first = side(a, f, 1);
      const std::optional<Eigen::Vector3d> last = side(b, g, -1);
      if (!first && !last) {
        f = b;
        continue;
      }
      // The corrections in the segment's frame when the skeleton gives it in
      // every frame of the run: they turn with it.
      std::vector<Eigen::Matrix3d> rotations;
      if (segment_rotation) {
        rotations.resize(length);
        for (int x = f; x <= g; ++x) {
          if (!segment_rotation(x, l, &rotations[x - f])) {
            rotations.clear();
            break;
          }
        }
      }
      Eigen::Vector3d c_first = first.value_or(Eigen::Vector3d::Zero());
      Eigen::Vector3d c_last = last.value_or(Eigen::Vector3d::Zero());
      if (!rotations.empty()) {
        c_first = rotations.front().transpose() * c_first;
        c_last = rotations.back().transpose() * c_last;
      }
      for (int x = f; x <= g; ++x) {
        double w = 0.0;  // share of the last side's correction
        if (first && last) {
          w = length > 1 ? static_cast<double>(x - f) / (g - f) : 0.5;
        } else if (last) {
          w = 1.0;
        }
        Eigen::Vector3d c = (1.0 - w) * c_first + w * c_last;
        if (!rotations.empty()) c = rotations[x - f] * c;
        fill(x, l, point(x, l).position_mm + c);
      }
      ++stats.runs_corrected;
      f = b;
    }
  }
  return stats;
}

int64_t SnapPlacedToRays(const GapFillOptions& options,
                         const std::vector<Camera>& cameras,
                         const std::vector<std::vector<CameraCentroids>>& frames,
                         TrackResult* result, std::vector<uint8_t>* snapped,
                         const FloorPlane* floor, int floor_from) {
  CHECK_EQ(options.Check(), "");
  CHECK(snapped == nullptr || snapped->size() == result->points.size());
  if (!options.enabled || options.ray_snap_gate_mm <= 0.0) return 0;
  const int num_labels = result->NumLabels();
  const int num_frames = std::min(result->num_frames, static_cast<int>(frames.size()));
  int64_t moved = 0;
  std::vector<std::vector<uint8_t>> used;
  struct Candidate {
    double distance_mm;
    int label, camera, index;
  };
  std::vector<Candidate> candidates;
  for (int f = 0; f < num_frames; ++f) {
    const int num_cameras =
        std::min(static_cast<int>(cameras.size()), static_cast<int>(frames[f].size()));
    used.assign(num_cameras, {});
    for (int c = 0; c < num_cameras; ++c) used[c].assign(frames[f][c].size(), 0);
    bool any_placed = false;
    for (int l = 0; l < num_labels; ++l) {
      const LabelledPoint& point = result->At(f, l);
      any_placed = any_placed || point.source == MarkerSource::kPredicted;
      for (const auto& [c, i] : point.centroids) {
        if (c >= 0 && c < num_cameras && i >= 0 && i < static_cast<int>(used[c].size()))
          used[c][i] = 1;
      }
    }
    if (!any_placed) continue;
    candidates.clear();
    for (int l = 0; l < num_labels; ++l) {
      const LabelledPoint& point = result->At(f, l);
      if (point.source != MarkerSource::kPredicted) continue;
      const Eigen::Vector3d& p = point.position_mm;
      for (int c = 0; c < num_cameras; ++c) {
        const Camera& camera = cameras[c];
        const std::optional<Eigen::Vector2d> pixel = camera.Project(p);
        if (!pixel || !camera.InImage(*pixel)) continue;
        // The gate in pixels at this depth: the image of a step across the
        // line of sight (with room: the ray's distance decides).
        const std::optional<double> gate_px = PixelsAcrossSight(
            camera, p, *pixel,
            2.0 * options.ray_snap_gate_mm + options.ray_snap_ambiguity_mm);
        if (!gate_px) continue;
        const double radius_px = *gate_px;
        double best = std::numeric_limits<double>::infinity();
        double second = best;
        int best_index = -1;
        Ray3 best_ray;
        const CameraCentroids& centroids = frames[f][c];
        for (int i = 0; i < static_cast<int>(centroids.size()); ++i) {
          if ((centroids[i] - *pixel).norm() > radius_px) continue;
          const Ray3 ray = camera.BackProject(centroids[i]);
          const double d = PointLineDistanceMm(p, ray);
          if (d < best) {
            second = best;
            best = d;
            if (!used[c][i]) {
              best_index = i;
              best_ray = ray;
            } else {
              best_index = -1;  // the nearest ray is another label's image
            }
          } else {
            second = std::min(second, d);
          }
        }
        if (best_index < 0 || best > options.ray_snap_gate_mm) continue;
        const double margin = std::max(options.ray_snap_ambiguity_mm, 0.75 * best);
        if (second < best + margin) continue;
        bool theirs = false;
        for (int n = 0; n < num_labels && !theirs; ++n) {
          const LabelledPoint& other = result->At(f, n);
          theirs = n != l && other.source != MarkerSource::kMissing &&
                   PointLineDistanceMm(other.position_mm, best_ray) < best + margin;
        }
        if (!theirs) candidates.push_back({best, l, c, best_index});
      }
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& a, const Candidate& b) {
                return std::tie(a.distance_mm, a.label, a.camera) <
                       std::tie(b.distance_mm, b.label, b.camera);
              });
    // Per label, the rays it takes; each centroid once.
    std::vector<std::vector<std::pair<int, int>>> taken(num_labels);
    for (const Candidate& k : candidates) {
      if (used[k.camera][k.index]) continue;
      used[k.camera][k.index] = 1;
      taken[k.label].emplace_back(k.camera, k.index);
    }
    for (int l = 0; l < num_labels; ++l) {
      if (taken[l].empty()) continue;
      LabelledPoint& point = result->At(f, l);
      const Eigen::Vector3d prior = point.position_mm;
      // The point nearest the rays with a faint pull to the fill, which
      // fixes the depth along a single ray.
      auto nearest = [&](size_t count) {
        std::vector<Ray3> rays;
        for (size_t k = 0; k < count; ++k) {
          const auto [c, i] = taken[l][k];
          rays.push_back(cameras[c].BackProject(frames[f][c][i]));
        }
        return NearestPointToLines(rays, prior, 1e-6);
      };
      Eigen::Vector3d p = nearest(taken[l].size());
      // Rays that meet far from the fill are not this marker's together: the
      // nearest one alone.
      if (taken[l].size() > 1 && (p - prior).norm() > options.ray_snap_gate_mm) {
        taken[l].resize(1);
        p = nearest(1);
      }
      if (floor != nullptr && f >= floor_from && floor->TooLowForAMarker(p))
        continue;  // a mirror image's ray
      point.position_mm = p;
      point.source = MarkerSource::kMonocular;
      point.cameras.clear();
      point.centroids = taken[l];
      for (const auto& ref : taken[l]) point.cameras.push_back(ref.first);
      if (snapped) (*snapped)[static_cast<size_t>(f) * num_labels + l] = 1;
      ++moved;
    }
  }
  return moved;
}

GapFillStats FillPlacedRuns(const GapFillOptions& options,
                            const std::vector<Camera>& cameras,
                            const std::vector<std::vector<CameraCentroids>>& frames,
                            TrackResult* result,
                            const SegmentRotationFn& segment_rotation,
                            std::vector<uint8_t>* filled, std::vector<uint8_t>* snapped,
                            const FloorPlane* floor, int floor_from) {
  std::vector<uint8_t> own_filled, own_snapped;
  if (!filled) {
    own_filled.assign(result->points.size(), 0);
    filled = &own_filled;
  }
  if (!snapped) {
    own_snapped.assign(result->points.size(), 0);
    snapped = &own_snapped;
  }
  GapFillStats stats = FillPlacedGaps(options, result, segment_rotation, filled);
  for (int round = 0; round < options.rounds; ++round) {
    if (round > 0) {
      const GapFillStats again =
          FillPlacedGaps(options, result, segment_rotation, filled);
      stats.runs_refilled +=
          again.runs_interpolated + again.runs_corrected + again.runs_rigid;
    }
    if (SnapPlacedToRays(options, cameras, frames, result, snapped, floor, floor_from) ==
        0)
      break;
  }
  // Each point once, however many rounds moved it.
  stats.frames_filled = std::count(filled->begin(), filled->end(), 1);
  stats.frames_snapped = std::count(snapped->begin(), snapped->end(), 1);
  return stats;
}

}  // namespace skeltrack
