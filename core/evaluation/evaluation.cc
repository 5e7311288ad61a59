#include "core/evaluation/evaluation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "core/evaluation/model_scoring.h"
#include "core/io/markerset.h"

namespace skeltrack {
namespace {

constexpr std::array<MarkerSource, 9> kAllSources = {
    MarkerSource::kTrinocular, MarkerSource::kBinocular,   MarkerSource::kTracked,
    MarkerSource::kMonocular,  MarkerSource::kClosestLimb, MarkerSource::kBound,
    MarkerSource::kPredicted,  MarkerSource::kEdited,      MarkerSource::kMissing};

double Ratio(int64_t a, int64_t b) { return b > 0 ? static_cast<double>(a) / b : 0.0; }

nlohmann::json CountsJson(const OutcomeCounts& c) {
  return {{"correct", c.correct},
          {"missing", c.missing},
          {"wrong", c.wrong},
          {"swap", c.swap},
          {"ghost", c.ghost},
          {"no_truth", c.no_truth},
          {"absent", c.absent},
          {"scored", c.Scored()},
          {"accuracy", Ratio(c.correct, c.Scored())}};
}

// Truth centroids grouped by (frame, camera), in capture order.
struct CentroidIndex {
  int num_cameras = 0;
  std::vector<std::vector<const TruthCentroid*>> cells;  // [frame * cameras + camera]
  const std::vector<const TruthCentroid*>* Cell(int frame, int camera) const {
    const size_t i = static_cast<size_t>(frame) * num_cameras + camera;
    if (frame < 0 || camera < 0 || camera >= num_cameras || i >= cells.size())
      return nullptr;
    return &cells[i];
  }
};

CentroidIndex IndexCentroids(const TruthCentroids& truth, int num_frames) {
  CentroidIndex index;
  index.num_cameras = static_cast<int>(truth.camera_names.size());
  index.cells.resize(static_cast<size_t>(num_frames) * index.num_cameras);
  for (const TruthCentroid& c : truth.rows) {
    if (c.frame >= num_frames) continue;
    index.cells[static_cast<size_t>(c.frame) * index.num_cameras + c.camera].push_back(
        &c);
  }
  return index;
}

}  // namespace

const OptionRegistry<EvaluationOptions>& EvaluationOptions::Registry() {
  static const OptionRegistry<EvaluationOptions> registry{{
      {"tolerance", "a position this close to its marker's truth is correct", "mm",
       &EvaluationOptions::tolerance_mm, 0.001, 1000.0},
      {"ghost-tolerance", "re-projection distance to a ghost centroid for a ghost row",
       "px", &EvaluationOptions::ghost_tolerance_px, 0.0, 100.0},
      {"ghost-min-cameras", "cameras that must show a ghost at a position", "",
       &EvaluationOptions::ghost_min_cameras, 1, 64},
  }};
  return registry;
}

std::string EvaluationOptions::Check() const { return Registry().Check(*this); }

std::string_view ToString(FrameOutcome outcome) {
  switch (outcome) {
    case FrameOutcome::kCorrect:
      return "correct";
    case FrameOutcome::kMissing:
      return "missing";
    case FrameOutcome::kWrong:
      return "wrong";
    case FrameOutcome::kSwap:
      return "swap";
    case FrameOutcome::kGhost:
      return "ghost";
    case FrameOutcome::kNoTruth:
      return "no_truth";
    case FrameOutcome::kAbsent:
      return "absent";
  }
  return "wrong";
}

void OutcomeCounts::Add(FrameOutcome outcome) {
  switch (outcome) {
    case FrameOutcome::kCorrect:
      ++correct;
      break;
    case FrameOutcome::kMissing:
      ++missing;
      break;
    case FrameOutcome::kWrong:
      ++wrong;
      break;
    case FrameOutcome::kSwap:
      ++swap;
      break;
    case FrameOutcome::kGhost:
      ++ghost;
      break;
    case FrameOutcome::kNoTruth:
      ++no_truth;
      break;
    case FrameOutcome::kAbsent:
      ++absent;
      break;
  }
}

FrameOutcome ClassifyFrame(const TrackResult& result, int frame, int label,
                           const MarkerTrajectories& truth, int truth_label,
                           const EvaluationOptions& options) {
  const LabelledPoint& point = result.At(frame, label);
  const bool placed = point.source != MarkerSource::kMissing;
  const bool have_truth =
      truth_label >= 0 && frame < truth.num_frames && truth.Valid(frame, truth_label);
  if (!have_truth) return placed ? FrameOutcome::kNoTruth : FrameOutcome::kAbsent;
  if (!placed) return FrameOutcome::kMissing;
  const double tol2 = options.tolerance_mm * options.tolerance_mm;
  if ((point.position_mm - truth.Position(frame, truth_label)).squaredNorm() <= tol2) {
    return FrameOutcome::kCorrect;
  }
  for (int m = 0; m < truth.NumMarkers(); ++m) {
    if (m == truth_label || !truth.Valid(frame, m)) continue;
    if ((point.position_mm - truth.Position(frame, m)).squaredNorm() <= tol2) {
      return FrameOutcome::kSwap;
    }
  }
  return FrameOutcome::kWrong;
}

Evaluation Evaluate(const TrackResult& result, const MarkerTrajectories& truth,
                    const TruthCentroids* truth_centroids, const Capture* capture,
                    const EvaluationOptions& options) {
  const std::string error = options.Check();
  if (!error.empty()) throw std::invalid_argument("evaluation options: " + error);
  Evaluation eval;
  eval.options = options;
  eval.num_frames = result.num_frames;
  const int num_labels = result.NumLabels();

  std::unordered_map<std::string, int> truth_of;
  for (int m = 0; m < truth.NumMarkers(); ++m) {
    truth_of.emplace(StripSubjectPrefix(truth.labels[m]), m);
  }
  std::vector<int> truth_label(num_labels, -1);
  std::vector<uint8_t> truth_used(truth.NumMarkers(), 0);
  for (int l = 0; l < num_labels; ++l) {
    auto it = truth_of.find(StripSubjectPrefix(result.labels[l]));
    if (it != truth_of.end()) {
      truth_label[l] = it->second;
      truth_used[it->second] = 1;
    }
  }
  for (int m = 0; m < truth.NumMarkers(); ++m) {
    if (!truth_used[m]) eval.truth_labels_not_in_result.push_back(truth.labels[m]);
  }

  // Ghost evidence and stereo scoring need the truth centroids; ghost rows
  // also need the cameras to re-project a position.
  std::optional<CentroidIndex> centroid_index;
  std::vector<int> truth_camera_of;    // result camera index -> truth camera index
  std::vector<int> capture_camera_of;  // truth camera index -> capture camera index
  if (truth_centroids != nullptr) {
    centroid_index = IndexCentroids(*truth_centroids, result.num_frames);
    for (const std::string& name : result.camera_names) {
      truth_camera_of.push_back(truth_centroids->CameraIndex(name));
    }
    if (capture != nullptr) {
      for (const std::string& name : truth_centroids->camera_names) {
        capture_camera_of.push_back(capture->CameraIndex(name));
      }
    }
  }
  auto on_ghost = [&](int frame, const LabelledPoint& point) {
    if (!centroid_index) return false;
    for (const auto& [camera, index] : point.centroids) {
      if (camera < 0 || camera >= static_cast<int>(truth_camera_of.size())) continue;
      const auto* cell = centroid_index->Cell(frame, truth_camera_of[camera]);
      if (cell != nullptr && index >= 0 && index < static_cast<int>(cell->size()) &&
          (*cell)[index]->label == "ghost") {
        return true;
      }
    }
    if (capture == nullptr) return false;
    const double tol2 = options.ghost_tolerance_px * options.ghost_tolerance_px;
    // Read from markers.csv, a point names its cameras but not its
    // centroids: the centroid of a listed camera nearest its projection is
    // the one that made it; a ghost there is a ghost image in the point.
    if (point.centroids.empty()) {
      for (const int camera : point.cameras) {
        if (camera < 0 || camera >= static_cast<int>(truth_camera_of.size())) continue;
        const int tc = truth_camera_of[camera];
        if (tc < 0 || tc >= static_cast<int>(capture_camera_of.size())) continue;
        const int cc = capture_camera_of[tc];
        const auto* cell = centroid_index->Cell(frame, tc);
        if (cc < 0 || cell == nullptr) continue;
        const std::optional<Eigen::Vector2d> px =
            capture->cameras[cc].Project(point.position_mm);
        if (!px) continue;
        const TruthCentroid* nearest = nullptr;
        double best = tol2;
        for (const TruthCentroid* c : *cell) {
          const double d2 = (*px - c->position_px).squaredNorm();
          if (d2 <= best) {
            best = d2;
            nearest = c;
          }
        }
        if (nearest != nullptr && nearest->label == "ghost") return true;
      }
    }
    int cameras_on_ghost = 0;
    for (int tc = 0; tc < centroid_index->num_cameras; ++tc) {
      const int cc = capture_camera_of[tc];
      if (cc < 0) continue;
      const auto* cell = centroid_index->Cell(frame, tc);
      if (cell == nullptr) continue;
      std::optional<Eigen::Vector2d> px;
      for (const TruthCentroid* c : *cell) {
        if (c->label != "ghost") continue;
        if (!px) px = capture->cameras[cc].Project(point.position_mm);
        if (!px) break;
        if ((*px - c->position_px).squaredNorm() <= tol2) {
          ++cameras_on_ghost;
          break;
        }
      }
    }
    return cameras_on_ghost >= options.ghost_min_cameras;
  };

  bool any_centroids = false;
  StereoEvaluation stereo;
  eval.labels.resize(num_labels);
  std::vector<uint8_t> broken(num_labels, 0);
  for (int l = 0; l < num_labels; ++l) {
    eval.labels[l].label = result.labels[l];
    eval.labels[l].in_truth = truth_label[l] >= 0;
  }
  for (int f = 0; f < result.num_frames; ++f) {
    for (int l = 0; l < num_labels; ++l) {
      const LabelledPoint& point = result.At(f, l);
      FrameOutcome outcome = ClassifyFrame(result, f, l, truth, truth_label[l], options);
      if (outcome == FrameOutcome::kWrong && on_ghost(f, point))
        outcome = FrameOutcome::kGhost;
      eval.overall.Add(outcome);
      eval.by_source[static_cast<size_t>(point.source)].Add(outcome);
      LabelEvaluation& le = eval.labels[l];
      le.counts.Add(outcome);
      if (!broken[l]) {
        if (outcome == FrameOutcome::kCorrect) {
          le.unbroken_frames = f + 1;
        } else if (outcome != FrameOutcome::kNoTruth &&
                   outcome != FrameOutcome::kAbsent) {
          broken[l] = 1;
        } else {
          le.unbroken_frames = f + 1;
        }
      }
      // Stereo matching: which markers made the centroids this point used.
      if (point.source != MarkerSource::kMissing && !point.centroids.empty() &&
          centroid_index) {
        any_centroids = true;
        ++stereo.points;
        std::string marker;
        bool mixed = false, ghost = false, merged = false, bad = false;
        for (const auto& [camera, index] : point.centroids) {
          ++stereo.centroids;
          const int tc = camera >= 0 && camera < static_cast<int>(truth_camera_of.size())
                             ? truth_camera_of[camera]
                             : -1;
          const auto* cell = centroid_index->Cell(f, tc);
          if (cell == nullptr || index < 0 || index >= static_cast<int>(cell->size())) {
            bad = true;
            continue;
          }
          const TruthCentroidLabel label = ParseTruthCentroidLabel((*cell)[index]->label);
          if (label.kind == TruthCentroidKind::kGhost) {
            ghost = true;
          } else if (label.kind == TruthCentroidKind::kMerged) {
            merged = true;
          } else if (marker.empty()) {
            marker = label.markers.front();
          } else if (marker != label.markers.front()) {
            mixed = true;
          }
        }
        if (bad) ++stereo.bad_references;
        if (ghost) ++stereo.with_ghost;
        if (merged) ++stereo.with_merged;
        if (mixed) ++stereo.mixed;
        if (!bad && !ghost && !merged && !mixed && !marker.empty()) {
          ++stereo.consistent;
          if (marker == StripSubjectPrefix(result.labels[l])) ++stereo.right_marker;
        }
      }
    }
  }
  eval.accuracy = Ratio(eval.overall.correct, eval.overall.Scored());
  double unbroken_sum = 0.0;
  std::vector<int> ends;
  for (LabelEvaluation& le : eval.labels) {
    le.accuracy = Ratio(le.counts.correct, le.counts.Scored());
    if (!le.in_truth) continue;
    ends.push_back(le.unbroken_frames);
    unbroken_sum += result.num_frames > 0
                        ? static_cast<double>(le.unbroken_frames) / result.num_frames
                        : 0.0;
  }
  eval.mean_unbroken_fraction = ends.empty() ? 0.0 : unbroken_sum / ends.size();
  eval.unbroken_curve.assign(result.num_frames, 0.0);
  if (!ends.empty()) {
    std::sort(ends.begin(), ends.end());
    size_t k = 0;
    for (int f = 0; f < result.num_frames; ++f) {
      while (k < ends.size() && ends[k] <= f) ++k;
      eval.unbroken_curve[f] = static_cast<double>(ends.size() - k) / ends.size();
    }
  }
  if (any_centroids) {
    stereo.consistency = Ratio(stereo.consistent, stereo.points);
    eval.stereo = stereo;
  }
  return eval;
}

nlohmann::json ToJson(const Evaluation& e) {
  nlohmann::json json;
  json["format"] = "skeltrack-evaluation";
  json["version"] = 1;
  json["num_frames"] = e.num_frames;
  json["tolerance_mm"] = e.options.tolerance_mm;
  json["accuracy"] = e.accuracy;
  json["overall"] = CountsJson(e.overall);
  nlohmann::json sources = nlohmann::json::object();
  for (MarkerSource s : kAllSources) {
    const OutcomeCounts& c = e.by_source[static_cast<size_t>(s)];
    if (c.Scored() + c.no_truth + c.absent == 0) continue;
    sources[std::string(ToString(s))] = CountsJson(c);
  }
  json["by_source"] = sources;
  nlohmann::json labels = nlohmann::json::array();
  for (const LabelEvaluation& l : e.labels) {
    nlohmann::json entry = CountsJson(l.counts);
    entry["label"] = l.label;
    entry["in_truth"] = l.in_truth;
    entry["unbroken_frames"] = l.unbroken_frames;
    labels.push_back(entry);
  }
  json["labels"] = labels;
  json["mean_unbroken_fraction"] = e.mean_unbroken_fraction;
  json["unbroken_curve"] = e.unbroken_curve;
  json["truth_labels_not_in_result"] = e.truth_labels_not_in_result;
  if (e.stereo) {
    const StereoEvaluation& s = *e.stereo;
    json["stereo"] = {{"points", s.points},
                      {"centroids", s.centroids},
                      {"consistent", s.consistent},
                      {"right_marker", s.right_marker},
                      {"mixed", s.mixed},
                      {"with_ghost", s.with_ghost},
                      {"with_merged", s.with_merged},
                      {"bad_references", s.bad_references},
                      {"consistency", s.consistency}};
  } else {
    json["stereo"] = nullptr;
  }
  nlohmann::json model;
  model["available"] = e.model.available;
  model["note"] = e.model.note;
  if (e.model.available) {
    auto items = [](const std::vector<ModelEvaluation::Item>& v) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& i : v) {
        out.push_back({{"name", i.name},
                       {"truth", i.truth},
                       {"model", i.model},
                       {"error", i.error}});
      }
      return out;
    };
    model["bones"] = items(e.model.bones);
    model["marker_distances"] = items(e.model.marker_distances);
    model["bone_rms_mm"] = e.model.bone_rms_mm;
    model["bone_max_mm"] = e.model.bone_max_mm;
    model["marker_distance_rms_mm"] = e.model.marker_distance_rms_mm;
    model["marker_distance_max_mm"] = e.model.marker_distance_max_mm;
    model["joint_centre_rms_mm"] = e.model.joint_centre_rms_mm;
    model["joint_centre_samples"] = e.model.joint_centre_samples;
  }
  json["model"] = model;
  return json;
}

std::string FormatEvaluationTable(const Evaluation& e) {
  std::string out;
  auto row = [&](const std::string& name, const OutcomeCounts& c) {
    out += fmt::format("{:<14} {:>9} {:>9} {:>8} {:>8} {:>7} {:>7} {:>8.2f}%\n", name,
                       c.Scored(), c.correct, c.missing, c.wrong, c.swap, c.ghost,
                       100.0 * Ratio(c.correct, c.Scored()));
  };
  out += fmt::format("frames {}, labels {}, tolerance {} mm\n", e.num_frames,
                     e.labels.size(), e.options.tolerance_mm);
  out +=
      fmt::format("{:<14} {:>9} {:>9} {:>8} {:>8} {:>7} {:>7} {:>9}\n", "source",
                  "scored", "correct", "missing", "wrong", "swap", "ghost", "accuracy");
  row("all", e.overall);
  for (MarkerSource s : kAllSources) {
    const OutcomeCounts& c = e.by_source[static_cast<size_t>(s)];
    if (c.Scored() == 0) continue;
    row(std::string(ToString(s)), c);
  }
  out += fmt::format("unbroken trajectories: mean {:.1f}% of the trial",
                     100.0 * e.mean_unbroken_fraction);
  if (!e.unbroken_curve.empty()) {
    out += fmt::format(", {:.1f}% of labels unbroken at the last frame",
                       100.0 * e.unbroken_curve.back());
  }
  out += "\n";
  if (e.stereo) {
    out += fmt::format(
        "stereo matches: {} points, {:.2f}% consistent ({} mixed, {} with ghosts, {} "
        "with "
        "merged blobs)\n",
        e.stereo->points, 100.0 * e.stereo->consistency, e.stereo->mixed,
        e.stereo->with_ghost, e.stereo->with_merged);
  }
  if (!e.truth_labels_not_in_result.empty()) {
    out += fmt::format("truth labels absent from the result: {}\n",
                       fmt::join(e.truth_labels_not_in_result, " "));
  }
  if (e.model.available) {
    out += fmt::format(
        "model: bone length error rms {:.1f} mm (max {:.1f}), marker-to-joint rms {:.1f} "
        "mm (max {:.1f}), joint centres rms {:.1f} mm over {} joints\n",
        e.model.bone_rms_mm, e.model.bone_max_mm, e.model.marker_distance_rms_mm,
        e.model.marker_distance_max_mm, e.model.joint_centre_rms_mm,
        e.model.joint_centre_samples);
  } else if (!e.model.note.empty()) {
    out += "model: " + e.model.note + "\n";
  }
  return out;
}

}  // namespace skeltrack

namespace skeltrack {
namespace {

std::optional<Eigen::Vector3d> JsonVector(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) return std::nullopt;
  for (const auto& v : j) {
    if (!v.is_number()) return std::nullopt;
  }
  return Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

void Summarize(const std::vector<ModelEvaluation::Item>& items, double* rms,
               double* max) {
  double sum = 0.0;
  *max = 0.0;
  for (const auto& i : items) {
    sum += i.error * i.error;
    *max = std::max(*max, std::abs(i.error));
  }
  *rms = items.empty() ? 0.0 : std::sqrt(sum / items.size());
}

}  // namespace

ModelEvaluation EvaluateModel(const nlohmann::json& model,
                              const nlohmann::json& subject_truth) {
  ModelEvaluation out;
  // MODEL.json (core/calibration/calibration_model.h): skeleton.bone_lengths_mm
  // is an object name -> length; markers[] hold distance_median_mm and
  // offset_in_segment_mm (from the marker's joint, in its segment's frame).
  const nlohmann::json* model_bones = nullptr;
  if (model.contains("skeleton") && model["skeleton"].is_object() &&
      model["skeleton"].contains("bone_lengths_mm") &&
      model["skeleton"]["bone_lengths_mm"].is_object()) {
    model_bones = &model["skeleton"]["bone_lengths_mm"];
  }
  if (model_bones == nullptr || !subject_truth.contains("bones") ||
      !subject_truth["bones"].is_array()) {
    out.note =
        "model or subject truth lacks bone lengths (skeleton.bone_lengths_mm / bones)";
    return out;
  }
  for (const auto& bone : subject_truth["bones"]) {
    if (!bone.contains("name") || !bone.contains("length_mm")) continue;
    const std::string name = bone["name"].get<std::string>();
    if (!model_bones->contains(name) || !(*model_bones)[name].is_number()) continue;
    ModelEvaluation::Item item;
    item.name = name;
    item.truth = bone["length_mm"].get<double>();
    item.model = (*model_bones)[name].get<double>();
    item.error = item.model - item.truth;
    out.bones.push_back(item);
  }
  // Per segment, the model's and the truth's offsets of its markers.
  std::map<std::string,
           std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3d>>>
      segment_offsets;
  int not_calibrated = 0;
  if (model.contains("markers") && model["markers"].is_array() &&
      subject_truth.contains("markers") && subject_truth["markers"].is_array()) {
    std::unordered_map<std::string, const nlohmann::json*> truth_markers;
    for (const auto& m : subject_truth["markers"]) {
      if (m.contains("label")) truth_markers[m["label"].get<std::string>()] = &m;
    }
    for (const auto& m : model["markers"]) {
      if (!m.contains("label") || !m["label"].is_string()) continue;
      auto it = truth_markers.find(StripSubjectPrefix(m["label"].get<std::string>()));
      if (it == truth_markers.end()) continue;
      const nlohmann::json& t = *it->second;
      // A marker the calibration never saw (has_distance false) has no
      // measured distance to score; it is counted apart.
      if (m.contains("has_distance") && m["has_distance"].is_boolean() &&
          !m["has_distance"].get<bool>()) {
        ++not_calibrated;
        continue;
      }
      // The marker-to-joint distance: distance_to_joint_mm (core/skeleton
      // MarkerModelToJson), or distance_median_mm (earlier MODEL.json).
      const char* distance_key = m.contains("distance_to_joint_mm")
                                     ? "distance_to_joint_mm"
                                     : "distance_median_mm";
      if (m.contains(distance_key) && m[distance_key].is_number() &&
          t.contains("distance_to_joint_mm")) {
        ModelEvaluation::Item item;
        item.name = it->first;
        item.truth = t["distance_to_joint_mm"].get<double>();
        item.model = m[distance_key].get<double>();
        item.error = item.model - item.truth;
        out.marker_distances.push_back(item);
      }
      // offset_in_segment_mm: the marker in its segment's frame from the
      // segment's origin joint.
      const auto model_offset = m.contains("offset_in_segment_mm")
                                    ? JsonVector(m["offset_in_segment_mm"])
                                    : std::nullopt;
      const auto truth_offset = t.contains("offset_from_segment_origin_mm")
                                    ? JsonVector(t["offset_from_segment_origin_mm"])
                                    : std::nullopt;
      if (model_offset && truth_offset && t.contains("segment")) {
        auto& [model_offsets, truth_offsets] =
            segment_offsets[t["segment"].get<std::string>()];
        model_offsets.push_back(*model_offset);
        truth_offsets.push_back(*truth_offset);
      }
    }
  }
  // A segment's origin joint relative to its markers, once the model's
  // segment frame is aligned onto the truth's (SegmentOriginError): a model
  // may orient a segment frame differently (a forearm's twist) without
  // misplacing any joint. Segments with fewer than 3 markers are not compared.
  double sum2 = 0.0;
  for (const auto& [segment, offsets] : segment_offsets) {
    if (const std::optional<double> e =
            SegmentOriginError(offsets.first, offsets.second)) {
      sum2 += *e * *e;
      ++out.joint_centre_samples;
    }
  }
  out.joint_centre_rms_mm =
      out.joint_centre_samples == 0 ? 0.0 : std::sqrt(sum2 / out.joint_centre_samples);
  out.markers_not_calibrated = not_calibrated;
  Summarize(out.bones, &out.bone_rms_mm, &out.bone_max_mm);
  Summarize(out.marker_distances, &out.marker_distance_rms_mm,
            &out.marker_distance_max_mm);
  out.available = !out.bones.empty();
  out.note =
      out.available
          ? fmt::format("{} bones, {} marker distances, {} joint centres compared{}",
                        out.bones.size(), out.marker_distances.size(),
                        out.joint_centre_samples,
                        not_calibrated > 0
                            ? fmt::format("; {} markers not calibrated (never seen)",
                                          not_calibrated)
                            : "")
          : "no bone of the model matches the subject truth by name";
  return out;
}

std::string FormatComparisonTable(const std::vector<std::string>& names,
                                  const std::vector<Evaluation>& runs) {
  if (names.size() != runs.size()) {
    throw std::invalid_argument(fmt::format("FormatComparisonTable: {} names for {} runs",
                                            names.size(), runs.size()));
  }
  std::vector<std::string> labels;
  for (const Evaluation& run : runs) {
    for (const LabelEvaluation& label : run.labels) {
      if (std::find(labels.begin(), labels.end(), label.label) == labels.end())
        labels.push_back(label.label);
    }
  }
  constexpr int kColumn = 32;  // "accuracy swap ghost missing" of one run
  std::string out;
  out += fmt::format("{:<8}", "");
  for (const std::string& name : names) {
    const std::string shown = name.size() > kColumn - 1
                                  ? "..." + name.substr(name.size() - (kColumn - 4))
                                  : name;
    out += fmt::format(" | {:<{}}", shown, kColumn);
  }
  out += "\n";
  out += fmt::format("{:<8}", "label");
  for (size_t r = 0; r < runs.size(); ++r) {
    out +=
        fmt::format(" | {:>9} {:>6} {:>6} {:>8}", "accuracy", "swap", "ghost", "missing");
  }
  out += "\n";
  auto cells = [](const OutcomeCounts& c) {
    return fmt::format(" | {:>8.2f}% {:>6} {:>6} {:>8}",
                       100.0 * Ratio(c.correct, c.Scored()), c.swap, c.ghost, c.missing);
  };
  for (const std::string& label : labels) {
    out += fmt::format("{:<8}", label);
    for (const Evaluation& run : runs) {
      const auto it =
          std::find_if(run.labels.begin(), run.labels.end(),
                       [&](const LabelEvaluation& e) { return e.label == label; });
      if (it == run.labels.end()) {
        out += fmt::format(" | {:>9} {:>6} {:>6} {:>8}", "-", "-", "-", "-");
      } else {
        out += cells(it->counts);
      }
    }
    out += "\n";
  }
  out += fmt::format("{:<8}", "all");
  for (const Evaluation& run : runs) out += cells(run.overall);
  out += "\n";
  out += fmt::format("{:<8}", "unbroken");
  for (const Evaluation& run : runs) {
    out += fmt::format(" | {:>8.1f}% {:>23}", 100.0 * run.mean_unbroken_fraction,
                       "mean of the trial");
  }
  out += "\n";
  return out;
}

}  // namespace skeltrack
