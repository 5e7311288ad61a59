#include "core/simulation/simulator.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

#include "core/geometry/intersection.h"
#include "core/simulation/random.h"
#include "core/simulation/rig.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

// Labels of merged and ghost blobs while a frame is being rendered.
constexpr int kGhostBlob = -1;

struct Blob {
  Eigen::Vector2d px;
  int marker;  // >= 0 a marker, kGhostBlob, or <= -2: merged group -2 - g
};

// Union-find over a camera's blobs, for merging.
int FindRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

bool IsHeadLabel(const MarkerDefinition& def) {
  if (def.segment == "head") return true;
  std::string upper = def.label;
  for (char& c : upper)
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper.find("HEAD") != std::string::npos) return true;
  return upper.size() >= 3 && upper.size() <= 5 && upper.substr(upper.size() - 2) == "HD";
}

}  // namespace

const OptionRegistry<SimulatorOptions>& SimulatorOptions::Registry() {
  using O = SimulatorOptions;
  static const OptionRegistry<SimulatorOptions> registry{{
      {"noise", "Gaussian centroid noise (standard deviation per image axis)", "px",
       &O::centroid_noise_px, 0.0, 50.0},
      {"dropout", "probability that a visible marker is lost in one camera and frame", "",
       &O::dropout_probability, 0.0, 1.0},
      {"random-ghosts", "mean number of random ghost reflections per camera per frame",
       "", &O::random_ghosts_per_frame, 0.0, 100.0},
      {"floor-reflections",
       "probability that a marker near a shiny floor shows its mirror image to a camera "
       "in one frame",
       "", &O::floor_reflections, 0.0, 1.0},
      {"floor-reflection-height", "markers up to this high above the floor mirror in it",
       "mm", &O::floor_reflection_height_mm, 0.0, 1e5},
      {"calibration-error",
       "the calibration written is off: each camera turned by up to this since", "deg",
       &O::calibration_error_deg, 0.0, 10.0},
      {"calibration-error-mm", "... and moved by up to this", "mm",
       &O::calibration_error_mm, 0.0, 1000.0},
      {"static-ghosts", "number of fixed reflective spots in the room (triangulate)", "",
       &O::static_ghosts, 0, 1000},
      {"static-ghost-visibility", "probability that a static ghost is in a camera's view",
       "", &O::static_ghost_visibility, 0.0, 1.0},
      {"static-ghost-flicker", "probability that a static ghost is off in one frame", "",
       &O::static_ghost_flicker, 0.0, 1.0},
      {"merge-distance", "blobs closer than this merge into one centroid at their mean",
       "px", &O::merge_distance_px, 0.0, 100.0},
      {"split", "probability that a marker blob splits into two centroids", "",
       &O::split_probability, 0.0, 1.0},
      {"split-distance", "distance between the halves of a split blob", "px",
       &O::split_distance_px, 0.0, 100.0},
      {"image-margin", "markers closer than this to the image border are not seen", "px",
       &O::image_margin_px, 0.0, 1000.0},
      {"occlusion", "hide markers behind the body's solids (limbs, torso, head)", "",
       &O::occlusion},
      {"facing", "hide markers whose skin normal faces away from the camera", "",
       &O::facing},
      {"max-view-angle", "largest angle between marker normal and camera direction seen",
       "deg", &O::max_view_angle_deg, 0.0, 180.0},
      {"body-radius-scale", "scale of the body solids' default radii", "",
       &O::body_radius_scale, 0.0, 5.0},
      {"seed-min-cameras", "cameras that must see a marker in frame 0 for seed.csv", "",
       &O::seed_min_cameras, 1, 32},
      {"seed", "seed of every random draw (same seed, same capture)", "", &O::seed, 0,
       2147483647.0},
  }};
  return registry;
}

std::string SimulatorOptions::Check() const { return Registry().Check(*this); }

MarkerTrajectories SelectTrialMarkers(const MarkerTrajectories& trial,
                                      MarkerSet* marker_set, int start, int frames,
                                      std::vector<std::string>* missing) {
  if (start < 0 || start >= trial.num_frames) {
    throw InputError("", 0, "start",
                     fmt::format("start frame {} outside the trial's {} frames", start,
                                 trial.num_frames));
  }
  const int available = trial.num_frames - start;
  const int count = frames < 0 ? available : std::min(frames, available);
  if (count <= 0) throw InputError("", 0, "frames", "no frames selected");
  std::vector<std::string> stripped(trial.labels.size());
  for (size_t i = 0; i < trial.labels.size(); ++i) {
    stripped[i] = StripSubjectPrefix(trial.labels[i]);
  }
  MarkerSet kept;
  std::vector<int> source;
  for (const MarkerDefinition& def : marker_set->markers) {
    const std::string want = StripSubjectPrefix(def.label);
    int found = -1;
    for (size_t i = 0; i < stripped.size() && found < 0; ++i) {
      if (stripped[i] == want) found = static_cast<int>(i);
    }
    if (found < 0) {
      if (missing != nullptr) missing->push_back(def.label);
      continue;
    }
    MarkerDefinition copy = def;
    copy.label = want;
    kept.markers.push_back(copy);
    source.push_back(found);
  }
  if (kept.markers.empty()) {
    throw InputError("", 0, "markerset",
                     "none of the marker set's labels is in the trial");
  }
  MarkerTrajectories out;
  for (const MarkerDefinition& def : kept.markers) {
    out.labels.push_back(def.label);
    out.descriptions.emplace_back();
  }
  out.frame_rate_hz = trial.frame_rate_hz;
  out.first_frame = trial.first_frame + start;
  out.num_frames = count;
  const size_t n = static_cast<size_t>(count) * out.labels.size();
  out.positions_mm.assign(n, Eigen::Vector3d::Zero());
  out.valid.assign(n, 0);
  out.residuals.assign(n, -1.0f);
  out.camera_masks.assign(n, 0);
  for (int f = 0; f < count; ++f) {
    for (int m = 0; m < out.NumMarkers(); ++m) {
      const int src = source[m];
      if (!trial.Valid(start + f, src)) continue;
      const Eigen::Vector3d& p = trial.Position(start + f, src);
      // C3D writers mark lost points with zeros; a point exactly at the origin
      // is such a gap, not data.
      if (!p.allFinite() || p.isZero(0.0)) continue;
      out.positions_mm[out.Index(f, m)] = p;
      out.valid[out.Index(f, m)] = 1;
      out.residuals[out.Index(f, m)] = 0.0f;
    }
  }
  *marker_set = kept;
  return out;
}

Simulation Simulate(const MarkerTrajectories& markers, const MarkerSet& marker_set,
                    const std::vector<Camera>& cameras, const SimulatorOptions& options,
                    const JointStream* joints) {
  const std::string error = options.Check();
  if (!error.empty()) throw std::invalid_argument("simulator options: " + error);
  if (cameras.empty()) throw std::invalid_argument("simulator: no cameras");
  if (marker_set.NumMarkers() != markers.NumMarkers()) {
    throw std::invalid_argument("simulator: marker set and trajectories differ in size");
  }
  const int num_markers = markers.NumMarkers();
  const int num_cameras = static_cast<int>(cameras.size());
  const int num_frames = markers.num_frames;

  const Eigen::Vector3d up = DetectUpAxis(markers, &marker_set);
  JointStream estimated;
  if (joints == nullptr) {
    estimated = EstimateJointStream(markers, marker_set, up);
    joints = &estimated;
  }
  if (joints->num_frames < num_frames) {
    throw std::invalid_argument("simulator: joint stream shorter than the trajectories");
  }
  const std::vector<OccluderPart> parts = DefaultOccluderParts(options.body_radius_scale);
  // Per marker: the parts it sits on (never hide it; its normal comes from the
  // nearest of their bones).
  std::vector<uint32_t> own_parts(num_markers, 0);
  for (int m = 0; m < num_markers; ++m) {
    const MarkerDefinition& def = marker_set.markers[m];
    const int joint = BodyJointIndex(def.joint);
    uint32_t mask = 0;
    for (size_t p = 0; p < parts.size(); ++p) {
      if (!def.segment.empty() && parts[p].name == def.segment) mask |= 1u << p;
    }
    if (mask == 0) {
      for (size_t p = 0; p < parts.size(); ++p) {
        if (joint >= 0 && (parts[p].joint_a == joint || parts[p].joint_b == joint)) {
          mask |= 1u << p;
        }
      }
    }
    if (IsHeadLabel(def)) {
      for (size_t p = 0; p < parts.size(); ++p) {
        if (parts[p].joint_a < 0) mask = 1u << p;
      }
    }
    own_parts[m] = mask;
  }

  Simulation sim;
  sim.marker_set = marker_set;
  sim.truth_markers = markers;
  sim.capture.name = "simulated";
  sim.capture.frame_rate_hz = markers.frame_rate_hz > 0.0 ? markers.frame_rate_hz : 100.0;
  sim.capture.cameras = cameras;
  sim.capture.frames.assign(num_frames, std::vector<CameraCentroids>(num_cameras));
  sim.truth_centroids.camera_names.reserve(num_cameras);
  for (const Camera& camera : cameras)
    sim.truth_centroids.camera_names.push_back(camera.name);

  // The room: static reflective spots around the capture volume.
  const MotionVolume volume = ComputeMotionVolume(markers, up);
  SimRandom room_random(static_cast<uint64_t>(options.seed), 0x700d);
  std::vector<std::vector<uint8_t>> ghost_in_camera;
  {
    const Eigen::Vector3d e1 = up.unitOrthogonal();
    const Eigen::Vector3d e2 = up.cross(e1);
    const Eigen::Vector3d center = volume.Center();
    const double lowest = std::min(volume.min_mm.dot(up), volume.max_mm.dot(up));
    double half_extent = 0.0;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(up[a]) < 0.5) {
        half_extent = std::max(half_extent, 0.5 * (volume.max_mm[a] - volume.min_mm[a]));
      }
    }
    for (int g = 0; g < options.static_ghosts; ++g) {
      const double r = half_extent + room_random.Uniform(200.0, 1200.0);
      const double azimuth = room_random.Uniform(0.0, 2.0 * M_PI);
      const double height = room_random.Uniform(0.0, 2200.0);
      const Eigen::Vector3d horizontal = center - center.dot(up) * up;
      sim.static_ghosts_in_world.push_back(
          horizontal + r * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2) +
          (lowest + height) * up);
      std::vector<uint8_t> seen(num_cameras, 0);
      int count = 0;
      for (int c = 0; c < num_cameras; ++c) {
        seen[c] = room_random.Bernoulli(options.static_ghost_visibility) ? 1 : 0;
        count += seen[c];
      }
      // A static ghost is only a consistent false marker when two cameras see it.
      for (int c = 0; c < num_cameras && count < 2 && options.static_ghost_visibility > 0;
           ++c) {
        if (!seen[c]) {
          seen[c] = 1;
          ++count;
        }
      }
      ghost_in_camera.push_back(std::move(seen));
    }
  }

  std::vector<Eigen::Vector3d> camera_centers(num_cameras);
  for (int c = 0; c < num_cameras; ++c) camera_centers[c] = cameras[c].CenterInWorld();
  // The shiny floor's plane: up . x = floor_height.
  double floor_height = 0.0;
  if (options.floor_reflections > 0.0) {
    for (int f = 0; f < num_frames; ++f) {
      for (int m = 0; m < num_markers; ++m) {
        if (markers.Valid(f, m))
          floor_height = std::min(floor_height, markers.Position(f, m).dot(up) - 10.0);
      }
    }
  }
  const double cos_max_view = std::cos(options.max_view_angle_deg * M_PI / 180.0);

  SimulationStats& stats = sim.stats;
  std::vector<int64_t> marker_valid_frames(num_markers, 0);
  std::vector<int64_t> marker_seen2_frames(num_markers, 0);
  std::vector<OccluderCapsule> solids;
  std::vector<std::vector<Blob>> blobs(num_cameras);
  std::vector<std::vector<int>> merged_groups;
  std::vector<int> seen_alone(num_markers, 0);
  std::vector<int> parent;
  struct Out {
    Eigen::Vector2d px;
    int marker;
  };
  std::vector<Out> out;
  int64_t seen_camera_sum = 0;
  int64_t seen1 = 0, seen2 = 0, seen3 = 0;

  // Per camera, this frame's images of markers mirrored in the floor.
  std::vector<std::vector<Eigen::Vector2d>> reflections(num_cameras);
  for (int f = 0; f < num_frames; ++f) {
    SimRandom random(static_cast<uint64_t>(options.seed), static_cast<uint64_t>(f) + 1,
                     1);
    BuildOccluders(parts, *joints, f, &solids);
    for (auto& b : blobs) b.clear();
    for (auto& r : reflections) r.clear();
    merged_groups.clear();
    for (int m = 0; m < num_markers; ++m) {
      if (!markers.Valid(f, m)) continue;
      const Eigen::Vector3d& p = markers.Position(f, m);
      ++stats.marker_frames;
      ++marker_valid_frames[m];
      // The marker's skin normal: from the nearest of its own bones out to it.
      bool have_normal = false;
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      if (options.facing) {
        double best = 1e300;
        Eigen::Vector3d origin = Eigen::Vector3d::Zero();
        for (const OccluderCapsule& s : solids) {
          if (!(own_parts[m] & (1u << s.part))) continue;
          const Eigen::Vector3d q =
              s.a_mm + ClosestSegmentParameter(p, s.a_mm, s.b_mm) * (s.b_mm - s.a_mm);
          const double d = (p - q).squaredNorm();
          if (d < best) {
            best = d;
            origin = q;
          }
        }
        if (best < 1e300 && best > 15.0 * 15.0) {
          normal = (p - origin).normalized();
          have_normal = true;
        }
      }
      for (int c = 0; c < num_cameras; ++c) {
        ++stats.marker_views;
        const std::optional<Eigen::Vector2d> px = cameras[c].Project(p);
        if (!px || !cameras[c].InImage(*px, options.image_margin_px)) {
          ++stats.outside_image;
          continue;
        }
        const Eigen::Vector3d to_camera = camera_centers[c] - p;
        if (have_normal && normal.dot(to_camera) < cos_max_view * to_camera.norm()) {
          ++stats.facing_away;
          continue;
        }
        if (options.occlusion) {
          bool hidden = false;
          for (const OccluderCapsule& s : solids) {
            if (own_parts[m] & (1u << s.part)) continue;
            // A solid that contains the marker is one it sits on (estimated
            // joints are approximate); it cannot hide it.
            if (PointSegmentDistanceMm(p, s.a_mm, s.b_mm) < s.radius_mm) continue;
            if (ClosestPointsBetweenSegments(p, camera_centers[c], s.a_mm, s.b_mm)
                    .distance_mm < s.radius_mm) {
              hidden = true;
              break;
            }
          }
          if (hidden) {
            ++stats.hidden_by_body;
            continue;
          }
        }
        if (random.Bernoulli(options.dropout_probability)) {
          ++stats.dropped;
          continue;
        }
        ++stats.seen;
        blobs[c].push_back({*px, m});
      }
      if (options.floor_reflections > 0.0) {
        const double height = p.dot(up) - floor_height;
        if (height >= 0.0 && height <= options.floor_reflection_height_mm) {
          const Eigen::Vector3d mirrored = p - 2.0 * height * up;
          for (int c = 0; c < num_cameras; ++c) {
            if (camera_centers[c].dot(up) <= floor_height) continue;
            if (!random.Bernoulli(options.floor_reflections)) continue;
            const std::optional<Eigen::Vector2d> px = cameras[c].Project(mirrored);
            if (!px || !cameras[c].InImage(*px, options.image_margin_px)) continue;
            reflections[c].push_back(*px);
          }
        }
      }
    }

    std::fill(seen_alone.begin(), seen_alone.end(), 0);
    for (int c = 0; c < num_cameras; ++c) {
      std::vector<Blob>& list = blobs[c];
      const int n = static_cast<int>(list.size());
      // Merge blobs closer than the merge distance (transitively).
      parent.resize(n);
      std::iota(parent.begin(), parent.end(), 0);
      const double merge2 = options.merge_distance_px * options.merge_distance_px;
      bool any_merge = false;
      for (int i = 0; i < n; ++i) {
        for (int k = i + 1; k < n; ++k) {
          if ((list[i].px - list[k].px).squaredNorm() < merge2) {
            const int ri = FindRoot(parent, i);
            const int rk = FindRoot(parent, k);
            if (ri != rk) parent[std::max(ri, rk)] = std::min(ri, rk);
            any_merge = true;
          }
        }
      }
      out.clear();
      if (!any_merge) {
        for (const Blob& b : list) out.push_back({b.px, b.marker});
      } else {
        std::vector<std::vector<int>> members(n);
        for (int i = 0; i < n; ++i) members[FindRoot(parent, i)].push_back(i);
        for (int i = 0; i < n; ++i) {
          if (members[i].empty()) continue;
          if (members[i].size() == 1) {
            out.push_back({list[i].px, list[i].marker});
            continue;
          }
          Eigen::Vector2d mean = Eigen::Vector2d::Zero();
          std::vector<int> group;
          for (int k : members[i]) {
            mean += list[k].px;
            group.push_back(list[k].marker);
          }
          std::sort(group.begin(), group.end());
          merged_groups.push_back(group);
          out.push_back({mean / static_cast<double>(members[i].size()),
                         -2 - static_cast<int>(merged_groups.size() - 1)});
          ++stats.merged_centroids;
        }
      }
      // Splits, then noise, on what the detector would see.
      const size_t num_blobs = out.size();
      for (size_t i = 0; i < num_blobs; ++i) {
        if (out[i].marker < 0) continue;
        ++seen_alone[out[i].marker];
        if (options.split_probability > 0.0 &&
            random.Bernoulli(options.split_probability)) {
          const double angle = random.Uniform(0.0, 2.0 * M_PI);
          const Eigen::Vector2d half = 0.5 * options.split_distance_px *
                                       Eigen::Vector2d(std::cos(angle), std::sin(angle));
          out.push_back({out[i].px - half, out[i].marker});
          out[i].px += half;
          ++stats.split_centroids;
        }
      }
      if (options.centroid_noise_px > 0.0) {
        for (Out& o : out) {
          o.px.x() += random.Normal(0.0, options.centroid_noise_px);
          o.px.y() += random.Normal(0.0, options.centroid_noise_px);
        }
      }
      for (size_t g = 0; g < sim.static_ghosts_in_world.size(); ++g) {
        if (!ghost_in_camera[g][c]) continue;
        if (random.Bernoulli(options.static_ghost_flicker)) continue;
        const std::optional<Eigen::Vector2d> px =
            cameras[c].Project(sim.static_ghosts_in_world[g]);
        if (!px || !cameras[c].InImage(*px, options.image_margin_px)) continue;
        Eigen::Vector2d noisy = *px;
        noisy.x() += random.Normal(0.0, options.centroid_noise_px);
        noisy.y() += random.Normal(0.0, options.centroid_noise_px);
        out.push_back({noisy, kGhostBlob});
        ++stats.ghost_centroids;
      }
      for (const Eigen::Vector2d& px : reflections[c]) {
        Eigen::Vector2d noisy = px;
        noisy.x() += random.Normal(0.0, options.centroid_noise_px);
        noisy.y() += random.Normal(0.0, options.centroid_noise_px);
        out.push_back({noisy, kGhostBlob});
        ++stats.ghost_centroids;
      }
      const int random_ghosts = random.Poisson(options.random_ghosts_per_frame);
      for (int g = 0; g < random_ghosts; ++g) {
        const Eigen::Vector2d px(random.Uniform(0.0, cameras[c].width_px - 1.0),
                                 random.Uniform(0.0, cameras[c].height_px - 1.0));
        out.push_back({px, kGhostBlob});
        ++stats.ghost_centroids;
      }
      // A scanline blob detector reports blobs row by row.
      std::sort(out.begin(), out.end(), [](const Out& a, const Out& b) {
        if (a.px.y() != b.px.y()) return a.px.y() < b.px.y();
        return a.px.x() < b.px.x();
      });
      CameraCentroids& centroids = sim.capture.frames[f][c];
      centroids.reserve(out.size());
      for (const Out& o : out) {
        centroids.push_back(o.px);
        TruthCentroid row;
        row.frame = f;
        row.camera = c;
        row.position_px = o.px;
        if (o.marker >= 0) {
          row.label = marker_set.markers[o.marker].label;
        } else if (o.marker == kGhostBlob) {
          row.label = "ghost";
        } else {
          TruthCentroidLabel label;
          label.kind = TruthCentroidKind::kMerged;
          for (int m : merged_groups[-2 - o.marker]) {
            label.markers.push_back(marker_set.markers[m].label);
          }
          row.label = FormatTruthCentroidLabel(label);
        }
        sim.truth_centroids.rows.push_back(std::move(row));
      }
      stats.centroids += static_cast<int64_t>(out.size());
    }
    for (int m = 0; m < num_markers; ++m) {
      if (!markers.Valid(f, m)) continue;
      // Split halves count the camera twice; count cameras, not blobs.
      const int cams = std::min(seen_alone[m], num_cameras);
      seen_camera_sum += cams;
      seen1 += cams >= 1;
      seen2 += cams >= 2;
      seen3 += cams >= 3;
      marker_seen2_frames[m] += cams >= 2;
      if (f == 0 && cams >= options.seed_min_cameras) {
        sim.seed.push_back({marker_set.markers[m].label, markers.Position(f, m)});
      }
    }
  }
  if (stats.marker_frames > 0) {
    const double n = static_cast<double>(stats.marker_frames);
    stats.seen_by_1 = seen1 / n;
    stats.seen_by_2 = seen2 / n;
    stats.seen_by_3 = seen3 / n;
    stats.mean_cameras_per_marker = seen_camera_sum / n;
  }
  stats.marker_seen_by_2.resize(num_markers, 0.0);
  for (int m = 0; m < num_markers; ++m) {
    if (marker_valid_frames[m] > 0) {
      stats.marker_seen_by_2[m] =
          static_cast<double>(marker_seen2_frames[m]) / marker_valid_frames[m];
    }
  }
  // The calibration handed out with the capture, off from the rig that
  // filmed it when asked.
  if (options.calibration_error_deg > 0.0 || options.calibration_error_mm > 0.0) {
    SimRandom calibration_random(static_cast<uint64_t>(options.seed), 0xca11b);
    auto direction = [&]() {
      Eigen::Vector3d v;
      do {
        v = {calibration_random.Normal(), calibration_random.Normal(),
             calibration_random.Normal()};
      } while (v.norm() < 1e-9);
      return v.normalized();
    };
    for (Camera& camera : sim.capture.cameras) {
      const double angle =
          calibration_random.Uniform(0.0, options.calibration_error_deg) * M_PI / 180.0;
      const Eigen::Vector3d axis = direction();
      // (Drawn in this order, one after the other: the same capture on every
      // compiler.)
      const Eigen::Vector3d along = direction();
      const double distance =
          calibration_random.Uniform(0.0, options.calibration_error_mm);
      camera = TurnedAndMoved(camera, Eigen::AngleAxisd(angle, axis).toRotationMatrix(),
                              distance * along);
    }
  }
  return sim;
}

void WriteSimulation(const std::filesystem::path& dir, const Simulation& simulation) {
  std::filesystem::create_directories(dir / "truth");
  WriteCapture(dir, simulation.capture);
  WriteTruthMarkers(dir / "truth" / "markers.csv", simulation.truth_markers);
  WriteTruthCentroids(dir / "truth" / "centroids.csv", simulation.truth_centroids);
  WriteSeed(dir / "seed.csv", simulation.seed);
  WriteMarkerSet(dir / "markerset.toml", simulation.marker_set);
  const SimulationStats& s = simulation.stats;
  nlohmann::json json;
  json["marker_frames"] = s.marker_frames;
  json["marker_views"] = s.marker_views;
  json["outside_image"] = s.outside_image;
  json["hidden_by_body"] = s.hidden_by_body;
  json["facing_away"] = s.facing_away;
  json["dropped"] = s.dropped;
  json["seen"] = s.seen;
  json["merged_centroids"] = s.merged_centroids;
  json["split_centroids"] = s.split_centroids;
  json["ghost_centroids"] = s.ghost_centroids;
  json["centroids"] = s.centroids;
  json["seen_by_1"] = s.seen_by_1;
  json["seen_by_2"] = s.seen_by_2;
  json["seen_by_3"] = s.seen_by_3;
  json["mean_cameras_per_marker"] = s.mean_cameras_per_marker;
  nlohmann::json per_marker = nlohmann::json::object();
  for (int m = 0; m < simulation.truth_markers.NumMarkers() &&
                  m < static_cast<int>(s.marker_seen_by_2.size());
       ++m) {
    per_marker[simulation.truth_markers.labels[m]] = s.marker_seen_by_2[m];
  }
  json["marker_seen_by_2"] = per_marker;
  nlohmann::json ghosts = nlohmann::json::array();
  for (const Eigen::Vector3d& g : simulation.static_ghosts_in_world) {
    ghosts.push_back({g.x(), g.y(), g.z()});
  }
  json["static_ghosts_mm"] = ghosts;
  WriteFileAtomically(dir / "truth" / "simulation.json", json.dump(2) + "\n");
}

}  // namespace skeltrack
