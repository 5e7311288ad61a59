#include "core/calibration/calibrator.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/calibration/bone_plausibility.h"
#include "core/calibration/missing_joint_bones.h"
#include "core/calibration/posture_restarts.h"
#include "core/fitting/skeleton_fitter.h"
#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (pos - lo) * (values[hi] - values[lo]);
}

// Drops samples of markers that break their segment's rigidity: a sample of
// marker m is invalid when its distances to at least two valid markers of
// its segment (by the marker set) all deviate from their medians by more
// than max(min_mm, mad_factor x the pair's robust sigma), while those markers
// agree with each other: a swapped or wrongly re-attached label. Returns the
// number of samples dropped.
int DropNonRigidSamples(const MarkerSet& marker_set, const SkeletonDefinition& skeleton,
                        double min_mm, double mad_factor,
                        MarkerTrajectories* trajectories) {
  const int n = trajectories->NumMarkers();
  std::vector<int> segment(n, -1);
  for (int m = 0; m < n; ++m) {
    const int k = marker_set.Find(trajectories->labels[m]);
    if (k >= 0 && !marker_set.markers[k].segment.empty()) {
      segment[m] = skeleton.FindSegment(marker_set.markers[k].segment);
    }
  }
  std::map<int, std::vector<int>> by_segment;
  for (int m = 0; m < n; ++m) {
    if (segment[m] >= 0) by_segment[segment[m]].push_back(m);
  }
  int dropped = 0;
  for (const auto& [s, members] : by_segment) {
    const size_t k = members.size();
    if (k < 3) continue;
    // Median and robust sigma of every pair's distance.
    Eigen::MatrixXd median = Eigen::MatrixXd::Zero(k, k);
    Eigen::MatrixXd limit = Eigen::MatrixXd::Constant(k, k, -1.0);
    for (size_t a = 0; a < k; ++a) {
      for (size_t b = a + 1; b < k; ++b) {
        std::vector<double> d;
        for (int f = 0; f < trajectories->num_frames; ++f) {
          if (trajectories->Valid(f, members[a]) && trajectories->Valid(f, members[b])) {
            d.push_back((trajectories->Position(f, members[a]) -
                         trajectories->Position(f, members[b]))
                            .norm());
          }
        }
        if (d.size() < 10) continue;
        const double med = Quantile(d, 0.5);
        for (double& x : d) x = std::abs(x - med);
        median(a, b) = median(b, a) = med;
        limit(a, b) = limit(b, a) =
            std::max(min_mm, mad_factor * 1.4826 * Quantile(d, 0.5));
      }
    }
    auto off = [&](int f, size_t a, size_t b) {
      return std::abs((trajectories->Position(f, members[a]) -
                       trajectories->Position(f, members[b]))
                          .norm() -
                      median(a, b)) > limit(a, b);
    };
    for (int f = 0; f < trajectories->num_frames; ++f) {
      std::vector<size_t> bad;
      for (size_t a = 0; a < k; ++a) {
        if (!trajectories->Valid(f, members[a])) continue;
        std::vector<size_t> mates;
        for (size_t b = 0; b < k; ++b) {
          if (b != a && trajectories->Valid(f, members[b]) && limit(a, b) > 0.0)
            mates.push_back(b);
        }
        if (mates.size() < 2) continue;
        bool all_off = true;
        for (size_t b : mates) all_off = all_off && off(f, a, b);
        if (!all_off) continue;
        bool mates_agree = false;
        for (size_t i = 0; i < mates.size() && !mates_agree; ++i) {
          for (size_t j = i + 1; j < mates.size(); ++j) {
            if (limit(mates[i], mates[j]) > 0.0 && !off(f, mates[i], mates[j])) {
              mates_agree = true;
              break;
            }
          }
        }
        if (mates_agree) bad.push_back(a);
      }
      for (size_t a : bad) {
        trajectories->valid[trajectories->Index(f, members[a])] = 0;
        ++dropped;
      }
    }
  }
  return dropped;
}

}  // namespace

CalibrationOptions::CalibrationOptions() {
  global_fit.max_iterations = 25;
  global_fit.fit_bone_lengths = true;
  global_fit.fit_marker_offsets = true;
}

std::string CalibrationOptions::Check() const {
  if (std::string e = joint_centres.Check(); !e.empty()) return e;
  if (std::string e = per_frame_fit.Check(); !e.empty()) return "per_frame_fit: " + e;
  if (max_tracked_frames < 10 || max_tracked_frames > 1000000) {
    return "max_tracked_frames must be in [10, 1e6]";
  }
  if (std::string e = global_fit.Check(); !e.empty()) return "global_fit: " + e;
  if (max_fit_frames < 5 || max_fit_frames > 100000)
    return "max_fit_frames must be in [5, 100000]";
  if (!(min_marker_fraction >= 0.0 && min_marker_fraction <= 1.0)) {
    return "min_marker_fraction must be in [0, 1]";
  }
  if (!(fallback_sigma_factor >= 1.0 && fallback_sigma_factor <= 1000.0)) {
    return "fallback_sigma_factor must be in [1, 1000]";
  }
  if (min_marker_frames < 1) return "min_marker_frames must be at least 1";
  if (offset_rounds < 0 || offset_rounds > 10) return "offset_rounds must be in [0, 10]";
  if (!(outlier_frame_margin_mm >= 0.0 && outlier_frame_margin_mm <= 1000.0)) {
    return "outlier_frame_margin_mm must be in [0, 1000]";
  }
  if (!(outlier_frame_factor >= 1.0 && outlier_frame_factor <= 1000.0)) {
    return "outlier_frame_factor must be in [1, 1000]";
  }
  if (histogram_bins < 1 || histogram_bins > 1000)
    return "histogram_bins must be in [1, 1000]";
  if (!(rigidity_filter_mad_factor >= 0.0 && rigidity_filter_mad_factor <= 100.0)) {
    return "rigidity_filter_mad_factor must be in [0, 100]";
  }
  if (!(rigidity_filter_min_mm >= 0.0 && rigidity_filter_min_mm <= 1000.0)) {
    return "rigidity_filter_min_mm must be in [0, 1000]";
  }
  if (std::string e = restarts.Check(); !e.empty()) return "restarts: " + e;
  if (std::string e = bone_checks.Check(); !e.empty()) return "bone_checks: " + e;
  if (!(distrusted_sigma_factor >= 1.0 && distrusted_sigma_factor <= 1000.0)) {
    return "distrusted_sigma_factor must be in [1, 1000]";
  }
  if (!(rejected_bone_prior_fraction > 0.0 && rejected_bone_prior_fraction <= 10.0)) {
    return "rejected_bone_prior_fraction must be in (0, 10]";
  }
  for (const auto& [joint, review] : joint_reviews) {
    if (std::string e = review.options.Check(); !e.empty()) {
      return fmt::format("joint_reviews[{}]: {}", joint, e);
    }
  }
  return "";
}

CalibrationResult Calibrate(const MarkerTrajectories& input_trajectories,
                            const MarkerSet& marker_set,
                            const SkeletonDefinition& skeleton,
                            const CalibrationOptions& options, const std::string& source,
                            const std::string& marker_set_file,
                            const CalibrationProgressCallback& progress,
                            const std::atomic<bool>* stop) {
  CHECK_EQ(options.Check(), "");
  CalibrationResult result;
  auto report = [&progress](const char* phase, int done, int total) {
    if (progress) progress(CalibrationProgress{phase, done, total});
  };
  // True (and the result marked) when the stop flag is set.
  auto stop_here = [&result, stop]() {
    if (stop == nullptr || !stop->load()) return false;
    if (!result.stopped) LOG(INFO) << "calibration stopped";
    result.stopped = true;
    return true;
  };
  if (stop_here()) return result;
  report("rigidity filter", 0, 1);
  // 1a. Samples that break their segment's rigidity are left out.
  MarkerTrajectories trajectories = input_trajectories;
  result.dropped_samples =
      options.rigidity_filter_mad_factor > 0.0
          ? DropNonRigidSamples(marker_set, skeleton, options.rigidity_filter_min_mm,
                                options.rigidity_filter_mad_factor, &trajectories)
          : 0;
  if (result.dropped_samples > 0) {
    LOG(INFO) << fmt::format(
        "calibration: {} marker samples break their segment's rigidity; left out",
        result.dropped_samples);
  }
  CalibrationModel& model = result.model;
  model.skeleton_name = skeleton.name();
  model.source = source;
  model.source_frames = trajectories.num_frames;
  model.frame_rate_hz = trajectories.frame_rate_hz;

  // 1. The marker model of the marker set, and which markers the data has.
  model.marker_model = MarkerModelFromMarkerSet(skeleton, marker_set, marker_set_file);
  const int num_model_markers = model.marker_model.NumMarkers();
  result.marker_columns.assign(num_model_markers, -1);
  result.fit_markers.resize(num_model_markers);
  model.marker_statistics.resize(num_model_markers);
  for (int m = 0; m < trajectories.NumMarkers(); ++m) {
    const int k = model.marker_model.Find(trajectories.labels[m]);
    if (k >= 0 && result.marker_columns[k] < 0) result.marker_columns[k] = m;
  }
  std::vector<int> used;  // model markers the calibration uses
  for (int k = 0; k < num_model_markers; ++k) {
    const MarkerAttachment& a = model.marker_model.markers[k];
    model.marker_statistics[k].label = a.label;
    result.fit_markers[k].segment_joint = skeleton.segments()[a.segment].joint;
    const int m = result.marker_columns[k];
    if (m < 0) {
      model.unattached_markers.push_back(a.label + " (not in the data)");
      continue;
    }
    int valid_frames = 0;
    for (int f = 0; f < trajectories.num_frames; ++f)
      valid_frames += trajectories.Valid(f, m);
    if (valid_frames < options.min_marker_frames) {
      model.unattached_markers.push_back(
          fmt::format("{} (seen in {} frames)", a.label, valid_frames));
      result.marker_columns[k] = -1;
      continue;
    }
    used.push_back(k);
  }

  // 2. Rigid marker sets, seeded by segment (reported for the studio).
  {
    const PairwiseDistances distances = ComputePairwiseDistances(
        trajectories, options.joint_centres.distance_frame_stride);
    // Markers outside the model get groups of their own, so they stay alone.
    std::vector<int> seed(trajectories.NumMarkers());
    for (int m = 0; m < trajectories.NumMarkers(); ++m) seed[m] = 1000 + m;
    for (int k : used)
      seed[result.marker_columns[k]] = model.marker_model.markers[k].segment;
    std::map<std::string, int> name_count;
    for (const RigidCluster& c :
         FindRigidClusters(distances, options.joint_centres.rigid, seed)) {
      const int group = seed[c.markers.front()];
      if (group >= 1000) continue;
      MarkerSetStatistics s;
      const std::string name = skeleton.segments()[group].name;
      const int n = ++name_count[name];
      s.name = n == 1 ? name : fmt::format("{}#{}", name, n);
      for (int m : c.markers) s.markers.push_back(trajectories.labels[m]);
      s.rigidity_mm = c.rigidity_mm;
      s.max_distance_std_mm = c.max_distance_std_mm;
      model.marker_sets.push_back(std::move(s));
    }
    // Every pair of used markers on one segment or two that meet at a joint
    // that kept its distance, for the tracker (a shoulder and a knee marker
    // keep theirs through a motion that does not bend the hip, not through
    // the next).
    auto adjacent = [&](int segment_a, int segment_b) {
      if (segment_a < 0 || segment_b < 0) return false;
      const int ja = skeleton.segments()[segment_a].joint;
      const int jb = skeleton.segments()[segment_b].joint;
      return ja == jb || skeleton.joint(ja).parent == jb ||
             skeleton.joint(jb).parent == ja;
    };
    for (size_t i = 0; i < used.size(); ++i) {
      for (size_t j = i + 1; j < used.size(); ++j) {
        const int a = result.marker_columns[used[i]], b = result.marker_columns[used[j]];
        if (!adjacent(model.marker_model.markers[used[i]].segment,
                      model.marker_model.markers[used[j]].segment) ||
            distances.common_frames(a, b) <
                options.joint_centres.rigid.min_common_frames ||
            !(distances.range_mm(a, b) <=
              options.joint_centres.rigid.max_distance_range_mm))
          continue;
        model.marker_pairs.push_back({model.marker_model.markers[used[i]].label,
                                      model.marker_model.markers[used[j]].label,
                                      distances.mean_mm(a, b), distances.std_mm(a, b),
                                      distances.range_mm(a, b),
                                      distances.common_frames(a, b)});
      }
    }
  }

  // 3a. Joint centres (Herda et al. 3.2).
  if (stop_here()) return result;
  result.joint_centres = EstimateJointCentres(
      trajectories, marker_set, skeleton, options.joint_centres,
      [&](int done, int total) {
        report("joint centres", done, total);
        return !stop_here();
      },
      JointCentreOverridesOf(options.joint_reviews, options.joint_centres));
  if (stop_here()) return result;
  NoteJointReviews(options.joint_reviews, &result.joint_centres);
  std::vector<const JointCentreEstimate*> centre_of(skeleton.NumJoints(), nullptr);
  for (const JointCentreEstimate& e : result.joint_centres) {
    const int j = skeleton.FindJoint(e.joint);
    if (j >= 0 && e.method != JointCentreMethod::kMissing) centre_of[j] = &e;
    JointStatistics s;
    s.joint = e.joint;
    s.method = ToString(e.method);
    s.note = e.note;
    s.residual_mm = e.residual_mm;
    s.coverage_deg = e.coverage_deg;
    s.weak_direction = e.weak_direction;
    s.frames_used = e.frames_used;
    s.parent_rigidity_mm = e.parent_rigidity_mm;
    s.parent_markers = e.parent_markers;
    s.child_markers = e.child_markers;
    if (const auto r = options.joint_reviews.find(e.joint);
        r != options.joint_reviews.end())
      s.review = ToString(r->second.verdict);
    model.joints.push_back(std::move(s));
  }

  // 3b. Bone lengths: median joint-centre distances, the rest anthropometric
  // for the height those distances imply.
  const Eigen::VectorXd unit_prior =
      skeleton.DefaultBoneLengths(skeleton.default_height_mm());
  Eigen::VectorXd measured = Eigen::VectorXd::Constant(skeleton.NumBones(), -1.0);
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    const BoneDefinition& bone = skeleton.bones()[b];
    if (bone.child_joint < 0) continue;
    const JointCentreEstimate* a = centre_of[bone.parent_joint];
    const JointCentreEstimate* c = centre_of[bone.child_joint];
    if (a == nullptr || c == nullptr) continue;
    std::vector<double> d;
    for (int f = 0; f < trajectories.num_frames; ++f) {
      if (a->position_in_world[f] && c->position_in_world[f]) {
        d.push_back((*a->position_in_world[f] - *c->position_in_world[f]).norm());
      }
    }
    if (d.size() < 10) continue;
    measured(b) = Quantile(d, 0.5);
  }
  // Bones far from the prior (a fallback centre, a sphere fit over a small
  // range) are left to it, and their weak centres weigh less in the fits.
  const BonePlausibility plausibility = CheckBonePlausibility(
      skeleton, centre_of, measured, unit_prior, options.bone_checks);
  for (int b : plausibility.rejected_bones) {
    LOG(INFO) << fmt::format(
        "calibration: bone {} measured {:.0f} mm, far from its prior: left to the prior",
        skeleton.bones()[b].name, measured(b));
    for (JointStatistics& s : model.joints) {
      const BoneDefinition& bone = skeleton.bones()[b];
      if (s.joint != skeleton.joint(bone.parent_joint).name &&
          (bone.child_joint < 0 || s.joint != skeleton.joint(bone.child_joint).name))
        continue;
      const int j = skeleton.FindJoint(s.joint);
      if (!plausibility.distrusted_joints[j]) continue;
      s.note += fmt::format("{}bone {} {:.0f} mm is implausible: prior used",
                            s.note.empty() ? "" : "; ", bone.name, measured(b));
    }
  }
  measured = plausibility.measured_mm;
  model.height_mm = skeleton.default_height_mm() * plausibility.height_ratio;
  const Eigen::VectorXd prior = skeleton.DefaultBoneLengths(model.height_mm);
  result.bone_lengths_mm = prior;
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    if (measured(b) > 0.0) result.bone_lengths_mm(b) = measured(b);
  }
  // Bones through a joint no centre measures (the lumbar of a bending spine)
  // from the centres around it: the torso's shoulders as far apart as theirs.
  // A joint the reviewer rejected stays with the anthropometric table.
  std::vector<bool> left_to_table(skeleton.NumJoints(), false);
  for (const auto& [joint, review] : options.joint_reviews) {
    const int j = skeleton.FindJoint(joint);
    if (j >= 0 && review.verdict == JointVerdict::kRejected) left_to_table[j] = true;
  }
  const Eigen::VectorXd through_missing = BonesThroughMissingJoints(
      skeleton, centre_of, trajectories.num_frames, measured, prior, left_to_table);
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    if (through_missing(b) > 0.0) result.bone_lengths_mm(b) = through_missing(b);
  }
  const Eigen::VectorXd initial_lengths = result.bone_lengths_mm;

  // 3c. Frames of the fit: pelvis and hips known, most markers seen.
  const int pelvis = skeleton.joint(0).parent < 0 ? 0 : -1;
  const int l_hip = skeleton.FindJoint("l_hip");
  const int r_hip = skeleton.FindJoint("r_hip");
  const int l_shoulder = skeleton.FindJoint("l_shoulder");
  const int r_shoulder = skeleton.FindJoint("r_shoulder");
  auto centre_at = [&](int joint, int f) -> std::optional<Eigen::Vector3d> {
    if (joint < 0 || centre_of[joint] == nullptr) return std::nullopt;
    return centre_of[joint]->position_in_world[f];
  };
  std::vector<int> candidates;
  for (double fraction :
       {options.min_marker_fraction, 0.5 * options.min_marker_fraction}) {
    candidates.clear();
    for (int f = 0; f < trajectories.num_frames; ++f) {
      if (!centre_at(pelvis, f) || !centre_at(l_hip, f) || !centre_at(r_hip, f)) continue;
      int seen = 0;
      for (int k : used) seen += trajectories.Valid(f, result.marker_columns[k]) ? 1 : 0;
      if (seen >= fraction * used.size()) candidates.push_back(f);
    }
    if (candidates.size() >= 5) break;
  }
  if (candidates.empty()) {
    LOG(WARNING)
        << "calibration: no frame with pelvis and hip centres; bone lengths only";
    for (int b = 0; b < skeleton.NumBones(); ++b) {
      model.bone_names.push_back(skeleton.bones()[b].name);
      model.bone_lengths_mm.push_back(result.bone_lengths_mm(b));
    }
    return result;
  }
  const size_t num_fit = std::min<size_t>(candidates.size(), options.max_fit_frames);
  for (size_t i = 0; i < num_fit; ++i) {
    result.fit_frames.push_back(candidates[i * candidates.size() / num_fit]);
  }
  model.fitted_frames = static_cast<int>(result.fit_frames.size());

  // Sigma multiplier of a joint centre in the fits: fallback centres
  // (marker midpoints) and distrusted ones (an implausible bone) weigh less.
  auto centre_sigma_factor = [&](int j) {
    double factor = centre_of[j]->method == JointCentreMethod::kMarkerMidpoint
                        ? options.fallback_sigma_factor
                        : 1.0;
    if (plausibility.distrusted_joints[j]) factor *= options.distrusted_sigma_factor;
    return factor;
  };
  // Joint-centre observations of one trajectory frame (as fit frame `index`);
  // fallback centres (marker midpoints) weigh less.
  auto joint_observations = [&](int f, int index, std::vector<FitObservation>* out) {
    for (int j = 0; j < skeleton.NumJoints(); ++j) {
      if (centre_of[j] == nullptr || !centre_of[j]->position_in_world[f]) continue;
      out->push_back(FitObservation{index, j, *centre_of[j]->position_in_world[f],
                                    centre_sigma_factor(j)});
    }
  };

  // 3d. Per-frame fit to the joint centres (core/fitting), the paper's 10
  // active joints, tracked through the motion (every `stride`-th frame) so
  // each frame starts from its predecessor's posture.
  SkeletonFitter joint_fitter(skeleton, options.per_frame_fit);
  joint_fitter.UseFewObservationActiveJoints();
  auto joint_observations_of = [&](int f) {
    std::vector<JointObservation> out;
    for (int j = 0; j < skeleton.NumJoints(); ++j) {
      if (centre_of[j] == nullptr || !centre_of[j]->position_in_world[f]) continue;
      out.push_back(JointObservation{j, *centre_of[j]->position_in_world[f],
                                     1.0 / centre_sigma_factor(j)});
    }
    return out;
  };
  {
    const int stride = std::max(1, trajectories.num_frames / options.max_tracked_frames);
    std::vector<int> frames;
    size_t next_fit = 0;
    for (int f = candidates.front(); f <= candidates.back(); f += stride) {
      while (next_fit < result.fit_frames.size() && result.fit_frames[next_fit] < f) {
        frames.push_back(result.fit_frames[next_fit++]);
      }
      if (next_fit < result.fit_frames.size() && result.fit_frames[next_fit] == f)
        ++next_fit;
      frames.push_back(f);
    }
    while (next_fit < result.fit_frames.size())
      frames.push_back(result.fit_frames[next_fit++]);
    SkeletonState state{RestDofs(skeleton), result.bone_lengths_mm};
    int previous = -1000000;
    size_t k = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
      const int f = frames[i];
      if (stop_here()) return result;
      report("per-frame fit", static_cast<int>(i), static_cast<int>(frames.size()));
      if (!centre_at(pelvis, f) || !centre_at(l_hip, f) || !centre_at(r_hip, f)) continue;
      if (f - previous > 10 * stride) {
        // After a gap: the root from the pelvis, hips and shoulders.
        const Eigen::Vector3d p = *centre_at(pelvis, f);
        Eigen::Vector3d above = p + Eigen::Vector3d(0.0, 0.0, 500.0);
        if (centre_at(l_shoulder, f) && centre_at(r_shoulder, f)) {
          above = 0.5 * (*centre_at(l_shoulder, f) + *centre_at(r_shoulder, f));
        }
        state.dofs.head<6>() = InitialRootDofs(skeleton, p, *centre_at(l_hip, f),
                                               *centre_at(r_hip, f), above)
                                   .head<6>();
      }
      // Limbs left in a wrong posture by the warm start are refitted from
      // a grid of starts.
      const std::vector<JointObservation> centres = joint_observations_of(f);
      std::vector<int> centre_joints;
      for (const JointObservation& o : centres) centre_joints.push_back(o.joint);
      if (options.restart_centre_fit) {
        FitWithPostureRestarts(
            skeleton,
            [&](SkeletonState* s) { return joint_fitter.FitJoints(centres, s); },
            centre_joints, options.restarts, &state);
      } else {
        joint_fitter.FitJoints(centres, &state);
      }
      previous = f;
      while (k < result.fit_frames.size() && result.fit_frames[k] == f) {
        result.fit_dofs.push_back(state.dofs);
        ++k;
      }
    }
    CHECK_EQ(result.fit_dofs.size(), result.fit_frames.size());
  }

  // 4a. Marker offsets: median of each marker's offset in its segment frame,
  // alternated with per-frame fits to the markers (bones and offsets fixed),
  // which settle what joint centres leave free (arm twist, forearm pronation).
  std::vector<Pose> poses;
  auto update_poses = [&]() {
    poses.clear();
    for (const Eigen::VectorXd& d : result.fit_dofs) {
      poses.push_back(ComputePose(skeleton, d, result.bone_lengths_mm));
    }
  };
  // Poses and positions of the fitted frames where marker k is seen.
  auto samples = [&](int k, std::vector<Pose>* pose_samples,
                     std::vector<Eigen::Vector3d>* positions) {
    pose_samples->clear();
    positions->clear();
    for (size_t i = 0; i < result.fit_frames.size(); ++i) {
      const int f = result.fit_frames[i];
      if (!trajectories.Valid(f, result.marker_columns[k])) continue;
      pose_samples->push_back(poses[i]);
      positions->push_back(trajectories.Position(f, result.marker_columns[k]));
    }
  };
  auto update_offsets = [&]() {
    update_poses();
    for (int k : used) {
      std::vector<Pose> pose_samples;
      std::vector<Eigen::Vector3d> positions;
      samples(k, &pose_samples, &positions);
      MarkerAttachment a = model.marker_model.markers[k];
      EstimateAttachmentStatistics(skeleton, pose_samples, positions, &a);
      result.fit_markers[k].offset_in_segment_mm = a.offset_in_segment_mm;
    }
  };
  std::vector<std::vector<FitObservation>> frame_markers(result.fit_frames.size());
  std::vector<std::vector<FitObservation>> frame_centres(result.fit_frames.size());
  for (size_t i = 0; i < result.fit_frames.size(); ++i) {
    const int f = result.fit_frames[i];
    for (int k : used) {
      if (trajectories.Valid(f, result.marker_columns[k])) {
        frame_markers[i].push_back(
            FitObservation{0, k, trajectories.Position(f, result.marker_columns[k])});
      }
    }
    joint_observations(f, 0, &frame_centres[i]);
  }
  update_offsets();
  SkeletonFitter marker_fitter(skeleton, options.per_frame_fit);
  for (int round = 0; round < options.offset_rounds; ++round) {
    MarkerModel current = model.marker_model;
    for (int k : used) {
      current.markers[k].offset_in_segment_mm =
          result.fit_markers[k].offset_in_segment_mm;
      current.markers[k].has_offset = true;
    }
    for (size_t i = 0; i < result.fit_frames.size(); ++i) {
      if (stop_here()) return result;
      report("marker offsets", static_cast<int>(round * result.fit_frames.size() + i),
             static_cast<int>(options.offset_rounds * result.fit_frames.size()));
      std::vector<MarkerObservation> observations;
      for (const FitObservation& o : frame_markers[i]) {
        observations.push_back(MarkerObservation{o.target, o.position_in_world_mm, 1.0});
      }
      SkeletonState state{result.fit_dofs[i], result.bone_lengths_mm};
      const FitSummary summary =
          options.restart_offset_rounds && round + 1 == options.offset_rounds
              ? FitWithPostureRestarts(
                    skeleton,
                    [&](SkeletonState* s) {
                      return marker_fitter.FitMarkers(current, observations, s);
                    },
                    MarkerObservationJoints(skeleton, current, observations),
                    options.restarts, &state)
                    .fit
              : marker_fitter.FitMarkers(current, observations, &state);
      if (summary.usable) result.fit_dofs[i] = state.dofs;
    }
    update_offsets();
  }

  // Frames where the per-frame fit stayed in a wrong posture (a flipped arm
  // after a fast motion) would pull the global fit: after a first pass, frames
  // whose marker RMS is far above the typical frame's are dropped.
  auto drop_outlier_frames = [&]() {
    update_poses();
    std::vector<double> frame_rms(result.fit_frames.size(), 0.0);
    for (size_t i = 0; i < result.fit_frames.size(); ++i) {
      double sum_sq = 0.0;
      for (const FitObservation& o : frame_markers[i]) {
        MarkerAttachment a = model.marker_model.markers[o.target];
        a.offset_in_segment_mm = result.fit_markers[o.target].offset_in_segment_mm;
        a.has_offset = true;
        sum_sq +=
            (PredictMarker(skeleton, poses[i], a) - o.position_in_world_mm).squaredNorm();
      }
      frame_rms[i] =
          frame_markers[i].empty() ? 0.0 : std::sqrt(sum_sq / frame_markers[i].size());
    }
    const double median = Quantile(frame_rms, 0.5);
    const double limit = std::max(options.outlier_frame_factor * median,
                                  median + options.outlier_frame_margin_mm);
    std::vector<size_t> keep;
    for (size_t i = 0; i < frame_rms.size(); ++i) {
      if (frame_rms[i] <= limit) keep.push_back(i);
    }
    if (keep.size() >= 5 && keep.size() < frame_rms.size()) {
      LOG(INFO) << fmt::format(
          "calibration: {} of {} frames left out of the global fit "
          "(marker RMS above {:.1f} mm)",
          frame_rms.size() - keep.size(), frame_rms.size(), limit);
      std::vector<int> frames;
      std::vector<Eigen::VectorXd> dofs;
      std::vector<std::vector<FitObservation>> markers_kept, centres_kept;
      for (size_t i : keep) {
        frames.push_back(result.fit_frames[i]);
        dofs.push_back(result.fit_dofs[i]);
        markers_kept.push_back(std::move(frame_markers[i]));
        centres_kept.push_back(std::move(frame_centres[i]));
      }
      result.fit_frames = std::move(frames);
      result.fit_dofs = std::move(dofs);
      frame_markers = std::move(markers_kept);
      frame_centres = std::move(centres_kept);
      model.fitted_frames = static_cast<int>(result.fit_frames.size());
      update_offsets();
    }
  };

  // 4b. Global fit: bone lengths, marker offsets and every frame's DOF, in two
  // passes, the outlier frames of the first left out of the second.
  double first_pass_radius = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass > 0) drop_outlier_frames();
    std::vector<FitObservation> marker_obs;
    std::vector<FitObservation> centre_obs;
    for (size_t i = 0; i < result.fit_frames.size(); ++i) {
      for (FitObservation obs : frame_markers[i]) {
        obs.frame = static_cast<int>(i);
        marker_obs.push_back(obs);
      }
      for (FitObservation obs : frame_centres[i]) {
        obs.frame = static_cast<int>(i);
        centre_obs.push_back(obs);
      }
    }
    SkeletonFitOptions global = options.global_fit;
    global.active_joints.clear();
    // Bones left to the prior because their measurement was implausible are
    // held near it: the motion that misled the centres cannot settle them.
    if (!plausibility.rejected_bones.empty()) {
      global.bone_prior_fractions.assign(skeleton.NumBones(), global.bone_prior_fraction);
      for (int b : plausibility.rejected_bones) {
        global.bone_prior_fractions[b] = options.rejected_bone_prior_fraction;
      }
    }
    // The second pass starts converged but for the dropped frames, with the
    // first pass's trust region.
    if (pass > 0) {
      global.max_iterations = std::max(1, global.max_iterations / 3);
      if (first_pass_radius > 0.0) global.initial_trust_region_radius = first_pass_radius;
    }
    const int first_iteration = pass * options.global_fit.max_iterations;
    const int total_iterations = options.global_fit.max_iterations +
                                 std::max(1, options.global_fit.max_iterations / 3);
    const SkeletonFitSummary summary = FitSkeleton(
        skeleton, marker_obs, centre_obs, global, &result.fit_dofs,
        &result.bone_lengths_mm, &result.fit_markers, prior, [&](int iteration) {
          report("global fit", std::min(first_iteration + iteration, total_iterations),
                 total_iterations);
          return !stop_here();
        });
    LOG(INFO) << "calibration global fit: " << summary.message;
    first_pass_radius = summary.final_trust_region_radius;
    if (summary.aborted || stop_here()) {
      result.stopped = true;
      return result;
    }
  }
  report("statistics", 0, 1);

  // 5. Statistics.
  update_poses();
  std::vector<double> all_residuals;
  for (int k : used) {
    MarkerAttachment& attachment = model.marker_model.markers[k];
    MarkerStatistics& stats = model.marker_statistics[k];
    std::vector<Pose> pose_samples;
    std::vector<Eigen::Vector3d> positions;
    samples(k, &pose_samples, &positions);
    if (positions.empty()) continue;
    EstimateAttachmentStatistics(skeleton, pose_samples, positions, &attachment);
    // The fitted offset is the least-squares one, consistent with the bones.
    attachment.offset_in_segment_mm = result.fit_markers[k].offset_in_segment_mm;
    std::vector<double> distances;
    double sum_sq = 0.0;
    for (size_t i = 0; i < positions.size(); ++i) {
      distances.push_back(DistanceToJointMm(pose_samples[i], attachment, positions[i]));
      const double r =
          (PredictMarker(skeleton, pose_samples[i], attachment) - positions[i]).norm();
      sum_sq += r * r;
      all_residuals.push_back(r);
    }
    stats.frames = static_cast<int>(distances.size());
    for (double q : kDistanceQuantiles) {
      stats.distance_quantiles_mm.push_back(Quantile(distances, q));
    }
    const double lo = *std::min_element(distances.begin(), distances.end());
    const double hi = *std::max_element(distances.begin(), distances.end());
    stats.histogram_min_mm = std::floor(lo);
    stats.histogram_bin_mm =
        std::max(0.1, (std::ceil(hi) - stats.histogram_min_mm) / options.histogram_bins);
    stats.histogram_counts.assign(options.histogram_bins, 0);
    for (double d : distances) {
      const int b = std::clamp(
          static_cast<int>((d - stats.histogram_min_mm) / stats.histogram_bin_mm), 0,
          options.histogram_bins - 1);
      ++stats.histogram_counts[b];
    }
    stats.fit_residual_rms_mm = std::sqrt(sum_sq / distances.size());
  }
  if (!all_residuals.empty()) {
    double sum_sq = 0.0;
    for (double r : all_residuals) sum_sq += r * r;
    model.marker_rms_mm = std::sqrt(sum_sq / all_residuals.size());
    model.marker_median_mm = Quantile(all_residuals, 0.5);
    model.marker_p95_mm = Quantile(all_residuals, 0.95);
  }
  for (JointStatistics& s : model.joints) {
    const int j = skeleton.FindJoint(s.joint);
    if (j < 0 || centre_of[j] == nullptr) continue;
    double sum_sq = 0.0;
    int n = 0;
    for (size_t k = 0; k < result.fit_frames.size(); ++k) {
      const auto& c = centre_of[j]->position_in_world[result.fit_frames[k]];
      if (!c) continue;
      sum_sq += (poses[k].joint_in_world_mm[j] - *c).squaredNorm();
      ++n;
    }
    s.skeleton_fit_rms_mm = n > 0 ? std::sqrt(sum_sq / n) : 0.0;
  }
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    model.bone_names.push_back(skeleton.bones()[b].name);
    model.bone_lengths_mm.push_back(result.bone_lengths_mm(b));
    model.bones.push_back(BoneStatistics{
        skeleton.bones()[b].name, result.bone_lengths_mm(b), initial_lengths(b), prior(b),
        measured(b) > 0.0          ? "joint_centres"
        : through_missing(b) > 0.0 ? "joint_centre_geometry"
                                   : "anthropometry"});
  }
  return result;
}

MotionFit FitMotion(const MarkerTrajectories& trajectories,
                    const SkeletonDefinition& skeleton,
                    const CalibrationResult& calibration, const FitterOptions& options,
                    int frame_stride, const std::atomic<bool>* stop,
                    const PostureRestartOptions& restarts) {
  CHECK_GE(frame_stride, 1);
  MotionFit out;
  out.per_marker_rms_mm.assign(calibration.fit_markers.size(), 0.0);
  if (calibration.fit_dofs.empty()) return out;
  SkeletonFitter fitter(skeleton, options);
  const MarkerModel& model = calibration.model.marker_model;
  std::vector<double> residuals;
  std::vector<double> per_marker_sq(model.markers.size(), 0.0);
  std::vector<int> per_marker_n(model.markers.size(), 0);
  SkeletonState state{Eigen::VectorXd(), calibration.bone_lengths_mm};
  int previous_frame = -1000000;
  for (int f = 0; f < trajectories.num_frames; f += frame_stride) {
    if (stop != nullptr && stop->load()) {
      out.stopped = true;
      break;
    }
    std::vector<MarkerObservation> observations;
    for (size_t i = 0; i < model.markers.size(); ++i) {
      const int column = calibration.marker_columns[i];
      if (column >= 0 && model.markers[i].has_offset && trajectories.Valid(f, column)) {
        observations.push_back(MarkerObservation{static_cast<int>(i),
                                                 trajectories.Position(f, column), 1.0});
      }
    }
    if (observations.size() < 6) continue;
    // Warm start from the previous frame, or from the nearest calibrated
    // frame after a gap.
    if (f - previous_frame > 10 * frame_stride) {
      size_t best = 0;
      for (size_t k = 1; k < calibration.fit_frames.size(); ++k) {
        if (std::abs(calibration.fit_frames[k] - f) <
            std::abs(calibration.fit_frames[best] - f)) {
          best = k;
        }
      }
      state.dofs = calibration.fit_dofs[best];
      AlignRootToMarkers(skeleton, model, observations, state.bone_lengths_mm,
                         &state.dofs);
    }
    // The nearest calibrated frame's posture (a restart point).
    auto nearest_fit_dofs = [&]() {
      size_t best = 0;
      for (size_t k = 1; k < calibration.fit_frames.size(); ++k) {
        if (std::abs(calibration.fit_frames[k] - f) <
            std::abs(calibration.fit_frames[best] - f)) {
          best = k;
        }
      }
      return calibration.fit_dofs[best];
    };
    auto frame_rms = [&](const SkeletonState& s) {
      const Pose p = ComputePose(skeleton, s.dofs, s.bone_lengths_mm);
      double sum_sq = 0.0;
      for (const MarkerObservation& obs : observations) {
        sum_sq += (PredictMarker(skeleton, p, model.markers[obs.marker]) -
                   obs.position_in_world_mm)
                      .squaredNorm();
      }
      return std::sqrt(sum_sq / observations.size());
    };
    const SkeletonState start = state;
    const std::vector<int> observation_joints =
        MarkerObservationJoints(skeleton, model, observations);
    auto fit = [&](SkeletonState* s) {
      return fitter.FitMarkers(model, observations, s);
    };
    FitSummary summary =
        FitWithPostureRestarts(skeleton, fit, observation_joints, restarts, &state).fit;
    // A warm start can stay in a wrong posture (an arm turned over after a
    // fast motion): a frame fitted far worse than the calibration's frames
    // is fitted again from the nearest calibrated posture, the better kept.
    const double limit_mm = std::max(5.0, 3.0 * calibration.model.marker_rms_mm);
    if (!summary.usable || frame_rms(state) > limit_mm) {
      SkeletonState restart{nearest_fit_dofs(), start.bone_lengths_mm};
      AlignRootToMarkers(skeleton, model, observations, restart.bone_lengths_mm,
                         &restart.dofs);
      const FitSummary again =
          FitWithPostureRestarts(skeleton, fit, observation_joints, restarts, &restart)
              .fit;
      if (again.usable && (!summary.usable || frame_rms(restart) < frame_rms(state))) {
        state = restart;
        summary = again;
      }
    }
    if (!summary.usable) continue;
    const Pose pose = ComputePose(skeleton, state.dofs, state.bone_lengths_mm);
    for (const MarkerObservation& obs : observations) {
      const double r = (PredictMarker(skeleton, pose, model.markers[obs.marker]) -
                        obs.position_in_world_mm)
                           .norm();
      residuals.push_back(r);
      per_marker_sq[obs.marker] += r * r;
      ++per_marker_n[obs.marker];
    }
    out.frames.push_back(f);
    out.dofs.push_back(state.dofs);
    previous_frame = f;
  }
  if (!residuals.empty()) {
    double sum_sq = 0.0;
    for (double r : residuals) sum_sq += r * r;
    out.marker_rms_mm = std::sqrt(sum_sq / residuals.size());
    out.marker_median_mm = Quantile(residuals, 0.5);
    out.marker_p95_mm = Quantile(residuals, 0.95);
  }
  for (size_t i = 0; i < model.markers.size(); ++i) {
    if (per_marker_n[i] > 0) {
      out.per_marker_rms_mm[i] = std::sqrt(per_marker_sq[i] / per_marker_n[i]);
    }
  }
  return out;
}

}  // namespace skeltrack
