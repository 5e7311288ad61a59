#include "core/calibration/joint_centres.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <limits>
#include <tuple>

namespace skeltrack {
namespace {

bool Contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Pairwise distances of a subset of the columns of `trajectories`.
PairwiseDistances SubsetDistances(const MarkerTrajectories& trajectories,
                                  const std::vector<int>& columns, int stride) {
  MarkerTrajectories subset;
  subset.num_frames = trajectories.num_frames;
  for (int c : columns) subset.labels.push_back(trajectories.labels[c]);
  const size_t n = columns.size();
  subset.positions_mm.resize(static_cast<size_t>(subset.num_frames) * n);
  subset.valid.resize(subset.positions_mm.size());
  for (int f = 0; f < subset.num_frames; ++f) {
    for (size_t i = 0; i < n; ++i) {
      subset.positions_mm[f * n + i] = trajectories.Position(f, columns[i]);
      subset.valid[f * n + i] = trajectories.valid[trajectories.Index(f, columns[i])];
    }
  }
  return ComputePairwiseDistances(subset, stride);
}

// The best cluster of `pool`: the one holding `required` when it is >= 0;
// otherwise the one with the most markers of `preferred`, then the largest,
// then the most rigid. Returns column indices.
std::vector<int> PickCluster(const MarkerTrajectories& trajectories,
                             const std::vector<int>& pool, int required,
                             const std::vector<int>& preferred,
                             const JointCentreOptions& options, double* rigidity_mm) {
  if (pool.empty()) return {};
  const PairwiseDistances distances =
      SubsetDistances(trajectories, pool, options.distance_frame_stride);
  const std::vector<RigidCluster> clusters = FindRigidClusters(distances, options.rigid);
  const RigidCluster* best = nullptr;
  std::tuple<int, int, size_t, double> best_score;
  for (const RigidCluster& c : clusters) {
    int has_required = 0;
    int num_preferred = 0;
    for (int i : c.markers) {
      has_required += pool[i] == required ? 1 : 0;
      num_preferred += Contains(preferred, pool[i]) ? 1 : 0;
    }
    const std::tuple<int, int, size_t, double> score = {has_required, num_preferred,
                                                        c.markers.size(), -c.rigidity_mm};
    if (best == nullptr || score > best_score) {
      best = &c;
      best_score = score;
    }
  }
  if (best == nullptr || (required >= 0 && std::get<0>(best_score) == 0)) return {};
  if (rigidity_mm != nullptr) *rigidity_mm = best->rigidity_mm;
  std::vector<int> out;
  for (int i : best->markers) out.push_back(pool[i]);
  return out;
}

// Appends a virtual marker column (a joint centre) to `trajectories`.
int AppendColumn(MarkerTrajectories* trajectories, const std::string& label,
                 const std::vector<std::optional<Eigen::Vector3d>>& positions) {
  const int old_n = trajectories->NumMarkers();
  const int n = old_n + 1;
  std::vector<Eigen::Vector3d> positions_mm(
      static_cast<size_t>(trajectories->num_frames) * n, Eigen::Vector3d::Zero());
  std::vector<uint8_t> valid(positions_mm.size(), 0);
  for (int f = 0; f < trajectories->num_frames; ++f) {
    for (int m = 0; m < old_n; ++m) {
      positions_mm[static_cast<size_t>(f) * n + m] = trajectories->Position(f, m);
      valid[static_cast<size_t>(f) * n + m] = trajectories->Valid(f, m) ? 1 : 0;
    }
    if (positions[f]) {
      positions_mm[static_cast<size_t>(f) * n + old_n] = *positions[f];
      valid[static_cast<size_t>(f) * n + old_n] = 1;
    }
  }
  trajectories->labels.push_back(label);
  trajectories->descriptions.resize(trajectories->labels.size());
  trajectories->positions_mm = std::move(positions_mm);
  trajectories->valid = std::move(valid);
  trajectories->residuals.clear();
  trajectories->camera_masks.clear();
  return old_n;
}

// Per-frame midpoint of the valid ones of `markers`, when all are valid.
std::vector<std::optional<Eigen::Vector3d>> Midpoints(
    const MarkerTrajectories& trajectories, const std::vector<int>& markers) {
  std::vector<std::optional<Eigen::Vector3d>> out(trajectories.num_frames);
  if (markers.empty()) return out;
  for (int f = 0; f < trajectories.num_frames; ++f) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    bool all = true;
    for (int m : markers) {
      all = all && trajectories.Valid(f, m);
      sum += trajectories.Position(f, m);
    }
    if (all) out[f] = sum / static_cast<double>(markers.size());
  }
  return out;
}

int ValidFrames(const MarkerTrajectories& trajectories, int marker) {
  int n = 0;
  for (int f = 0; f < trajectories.num_frames; ++f) n += trajectories.Valid(f, marker);
  return n;
}

int CountValid(const std::vector<std::optional<Eigen::Vector3d>>& positions) {
  int n = 0;
  for (const auto& p : positions) n += p ? 1 : 0;
  return n;
}

}  // namespace

std::string ToString(JointCentreMethod method) {
  switch (method) {
    case JointCentreMethod::kSphereFit:
      return "sphere_fit";
    case JointCentreMethod::kMarkerMidpoint:
      return "marker_midpoint";
    case JointCentreMethod::kHipMidpoint:
      return "hip_midpoint";
    case JointCentreMethod::kMissing:
      return "missing";
  }
  return "missing";
}

std::string JointCentreOptions::Check() const {
  if (std::string e = rigid.Check(); !e.empty()) return e;
  if (std::string e = cor.Check(); !e.empty()) return e;
  if (!(min_coverage_deg >= 0.0 && min_coverage_deg <= 180.0)) {
    return "min_coverage_deg must be in [0, 180]";
  }
  if (!(min_coverage_bracketed_deg >= 0.0 && min_coverage_bracketed_deg <= 180.0)) {
    return "min_coverage_bracketed_deg must be in [0, 180]";
  }
  if (!(max_residual_mm > 0.0 && max_residual_mm <= 1000.0)) {
    return "max_residual_mm must be in (0, 1000]";
  }
  if (!(extension_residual_mm > 0.0 && extension_residual_mm <= 1000.0)) {
    return "extension_residual_mm must be in (0, 1000]";
  }
  if (!(extension_quantile > 0.0 && extension_quantile <= 1.0)) {
    return "extension_quantile must be in (0, 1]";
  }
  if (!(spine_max_residual_mm > 0.0 && spine_max_residual_mm <= 1000.0)) {
    return "spine_max_residual_mm must be in (0, 1000]";
  }
  if (max_relax_steps < 0 || max_relax_steps > 10)
    return "max_relax_steps must be in [0, 10]";
  if (distance_frame_stride < 1 || distance_frame_stride > 1000) {
    return "distance_frame_stride must be in [1, 1000]";
  }
  return "";
}

std::vector<int> MarkerJoints(const MarkerTrajectories& trajectories,
                              const MarkerSet& marker_set,
                              const SkeletonDefinition& skeleton) {
  std::vector<int> out(trajectories.NumMarkers(), -1);
  for (int m = 0; m < trajectories.NumMarkers(); ++m) {
    const int k = marker_set.Find(trajectories.labels[m]);
    if (k < 0) continue;
    const MarkerDefinition& def = marker_set.markers[k];
    if (!def.segment.empty()) {
      const int s = skeleton.FindSegment(def.segment);
      if (s >= 0) {
        out[m] = skeleton.segments()[s].joint;
        continue;
      }
    }
    out[m] = skeleton.FindJoint(def.joint);
  }
  return out;
}

std::vector<JointCentreEstimate> EstimateJointCentres(
    const MarkerTrajectories& trajectories, const MarkerSet& marker_set,
    const SkeletonDefinition& skeleton, const JointCentreOptions& options,
    const JointCentreProgress& progress, const JointCentreOverrides& per_joint) {
  CHECK_EQ(options.Check(), "");
  for (const auto& [joint, o] : per_joint) CHECK_EQ(o.Check(), "") << joint;
  MarkerTrajectories augmented = trajectories;
  augmented.descriptions.resize(augmented.labels.size());
  const std::vector<int> segment_joint = MarkerJoints(trajectories, marker_set, skeleton);
  // Markers whose marker-set `joint` names this joint (they sit at it).
  std::vector<std::vector<int>> attached(skeleton.NumJoints());
  std::vector<std::vector<int>> on_segment(skeleton.NumJoints());
  // Markers whose marker set names their segment: they stay on it.
  std::vector<uint8_t> declared(trajectories.NumMarkers(), 0);
  for (int m = 0; m < trajectories.NumMarkers(); ++m) {
    if (segment_joint[m] >= 0) on_segment[segment_joint[m]].push_back(m);
    const int k = marker_set.Find(trajectories.labels[m]);
    if (k < 0) continue;
    declared[m] = !marker_set.markers[k].segment.empty() &&
                  skeleton.FindSegment(marker_set.markers[k].segment) >= 0;
    const int j = skeleton.FindJoint(marker_set.markers[k].joint);
    if (j >= 0) attached[j].push_back(m);
  }
  std::vector<int> centre_column(skeleton.NumJoints(), -1);
  auto label_of = [&](int column) { return augmented.labels[column]; };

  std::vector<JointCentreEstimate> out;
  for (const std::string& name : options.joints) {
    if (progress && !progress(static_cast<int>(out.size()),
                              static_cast<int>(options.joints.size()))) {
      break;
    }
    // The options of this joint: a reviewer's re-run, else the common ones.
    const auto override_it = per_joint.find(name);
    const JointCentreOptions& joint_options =
        override_it == per_joint.end() ? options : override_it->second;
    JointCentreEstimate estimate;
    estimate.joint = name;
    estimate.position_in_world.assign(trajectories.num_frames, std::nullopt);
    const int joint = skeleton.FindJoint(name);
    if (joint < 0) {
      estimate.note = "not a joint of skeleton " + skeleton.name();
      out.push_back(std::move(estimate));
      continue;
    }
    const int parent = skeleton.joint(joint).parent;

    // The midpoint of the markers at the joint: the documented fallback.
    const bool may_fall_back =
        std::find(joint_options.no_midpoint_fallback.begin(),
                  joint_options.no_midpoint_fallback.end(),
                  name) == joint_options.no_midpoint_fallback.end();
    // The markers at the joint that ride on the parent's segment (WRA/WRB
    // on the forearm, ANK on the shank) bracket it; those on the child's
    // segment (HEE, TOE, FIN) sit far beyond it. Markers never seen are
    // left out.
    std::vector<int> bracketing;
    for (int m : attached[joint]) {
      if (parent >= 0 && segment_joint[m] == parent && ValidFrames(augmented, m) > 0)
        bracketing.push_back(m);
    }
    auto fallback = [&](const std::string& why) {
      if (!may_fall_back) {
        estimate.method = JointCentreMethod::kMissing;
        estimate.note = why + "; no fallback (the markers at it do not surround it)";
        estimate.child_markers.clear();
        estimate.position_in_world.assign(trajectories.num_frames, std::nullopt);
        return;
      }
      std::vector<int> markers = bracketing;
      if (markers.empty()) {
        for (int m : attached[joint]) {
          if (ValidFrames(augmented, m) > 0) markers.push_back(m);
        }
      }
      if (parent < 0 && markers.empty()) markers = on_segment[joint];
      estimate.method = JointCentreMethod::kMarkerMidpoint;
      estimate.note = why + "; centre = midpoint of the markers at the joint";
      estimate.child_markers.clear();
      for (int m : markers) estimate.child_markers.push_back(label_of(m));
      estimate.position_in_world = Midpoints(augmented, markers);
      if (markers.empty() || CountValid(estimate.position_in_world) == 0) {
        estimate.method = JointCentreMethod::kMissing;
        estimate.note = why + "; no marker at the joint either";
      }
    };

    if (parent < 0) {
      // The root (pelvis): midpoint of its estimated children (the hips).
      std::vector<int> children;
      for (int c : skeleton.Children(joint)) {
        if (centre_column[c] >= 0) children.push_back(centre_column[c]);
      }
      if (children.size() >= 2) {
        estimate.method = JointCentreMethod::kHipMidpoint;
        estimate.note = "midpoint of the estimated child joint centres";
        for (int c : children) estimate.child_markers.push_back(label_of(c));
        estimate.position_in_world = Midpoints(augmented, children);
      } else {
        fallback("fewer than two child centres");
      }
    } else {
      // Markers of J's (and its siblings') segments enter the parent pool
      // only when the marker set leaves their segment open (joint only):
      // the robust distance range cannot tell a joint that moves in one
      // short phase of the motion (wrist, ankle, neck) from a rigid one.
      std::vector<int> parent_pool = on_segment[parent];
      for (int m : on_segment[joint]) {
        if (!declared[m]) parent_pool.push_back(m);
      }
      for (int s : skeleton.Children(parent)) {
        if (s == joint) continue;
        for (int m : on_segment[s]) {
          if (!declared[m]) parent_pool.push_back(m);
        }
      }
      const int parent_centre = centre_column[parent];
      if (parent_centre >= 0) parent_pool.push_back(parent_centre);
      // Skin motion and a flexing spine loosen real marker sets: the rigid
      // range is relaxed step by step until the parent set has 3 markers.
      std::vector<int> parent_set;
      JointCentreOptions relaxed = joint_options;
      for (int step = 0; step <= joint_options.max_relax_steps; ++step) {
        parent_set =
            PickCluster(augmented, parent_pool, parent_centre, on_segment[parent],
                        relaxed, &estimate.parent_rigidity_mm);
        if (parent_set.size() >= 3) break;
        relaxed.rigid.max_distance_range_mm *= 1.5;
      }
      if (relaxed.rigid.max_distance_range_mm >
              joint_options.rigid.max_distance_range_mm &&
          parent_set.size() >= 3) {
        estimate.note = fmt::format("parent set rigid within {:.0f} mm (relaxed)",
                                    relaxed.rigid.max_distance_range_mm);
      }
      for (int m : parent_set) estimate.parent_markers.push_back(label_of(m));

      std::vector<int> primary;
      for (int m : on_segment[joint]) {
        if (!Contains(parent_set, m)) primary.push_back(m);
      }
      std::vector<int> distal;
      for (int c : skeleton.Children(joint)) {
        for (int m : on_segment[c]) {
          if (!Contains(parent_set, m)) distal.push_back(m);
        }
      }
      // The child set: the rigid cluster of J's own markers (or, without
      // any, of its children's); markers of the children's segments join
      // below when they stay on the sphere about the centre.
      std::vector<int> child_set = PickCluster(
          augmented, primary.empty() ? distal : primary, -1, {}, joint_options, nullptr);
      if (primary.empty()) distal.clear();
      for (int m : child_set) estimate.child_markers.push_back(label_of(m));

      std::optional<CentreOfRotation> cor;
      std::string problem;
      if (parent_set.size() < 3) {
        problem =
            fmt::format("parent set has {} rigid markers (3 needed)", parent_set.size());
      } else if (child_set.empty()) {
        problem = "no child markers";
      } else {
        const std::optional<RigidBodyReference> reference = BuildRigidBodyReference(
            augmented, parent_set, joint_options.distance_frame_stride);
        if (!reference) {
          problem = "parent set never seen with 3 markers";
        } else {
          const auto world_from_parent = TrackRigidBody(augmented, *reference);
          // Prior for a hinge's axis: the parent's centre (the bone runs
          // perpendicular to the hinge axis), else the markers at the joint.
          std::vector<std::optional<Eigen::Vector3d>> prior;
          if (parent_centre >= 0) {
            prior = Midpoints(augmented, {parent_centre});
          } else {
            prior = Midpoints(augmented, attached[joint]);
          }
          const CentreOfRotationOptions& cor_options = joint_options.cor;
          cor = EstimateCentreOfRotation(augmented, world_from_parent, child_set,
                                         cor_options, prior);
          if (cor && !distal.empty()) {
            const double tolerance_mm = std::max(joint_options.extension_residual_mm,
                                                 2.0 * cor->fit.rms_residual_mm);
            bool extended = false;
            for (int m : distal) {
              if (Contains(child_set, m)) continue;
              if (MarkerSphereDeviation(
                      augmented, world_from_parent, m, cor->centre_in_parent,
                      joint_options.extension_quantile, joint_options.cor.frame_stride,
                      joint_options.cor.min_frames) < tolerance_mm) {
                child_set.push_back(m);
                extended = true;
              }
            }
            if (extended) {
              cor = EstimateCentreOfRotation(augmented, world_from_parent, child_set,
                                             cor_options, prior);
            }
          }
          estimate.child_markers.clear();
          for (int m : child_set) estimate.child_markers.push_back(label_of(m));
          if (!cor) {
            problem = "too few frames with parent and child seen";
          } else {
            estimate.method = JointCentreMethod::kSphereFit;
            estimate.residual_mm = cor->fit.rms_residual_mm;
            estimate.coverage_deg = cor->coverage_deg;
            estimate.weak_direction = cor->fit.has_weak_direction;
            estimate.conditioning = cor->fit.conditioning;
            estimate.frames_used = cor->frames_used;
            for (int f = 0; f < augmented.num_frames; ++f) {
              if (world_from_parent[f]) {
                estimate.position_in_world[f] =
                    *world_from_parent[f] * cor->centre_in_parent;
              }
            }
            // Two or more markers at the joint on the parent's segment
            // bracket it: the fallback is a good centre, not a last resort.
            const double min_coverage_deg =
                may_fall_back && bracketing.size() >= 2
                    ? std::max(joint_options.min_coverage_deg,
                               joint_options.min_coverage_bracketed_deg)
                    : joint_options.min_coverage_deg;
            if (cor->coverage_deg < min_coverage_deg) {
              problem = fmt::format("coverage {:.1f} deg below {:.1f}{}",
                                    cor->coverage_deg, min_coverage_deg,
                                    min_coverage_deg > joint_options.min_coverage_deg
                                        ? " (a joint its markers bracket)"
                                        : "");
            } else if (cor->fit.rms_residual_mm > joint_options.max_residual_mm) {
              problem =
                  fmt::format("sphere residual {:.1f} mm above {:.1f}",
                              cor->fit.rms_residual_mm, joint_options.max_residual_mm);
            } else if (std::find(joint_options.spine_joints.begin(),
                                 joint_options.spine_joints.end(),
                                 name) != joint_options.spine_joints.end() &&
                       cor->fit.rms_residual_mm > joint_options.spine_max_residual_mm) {
              problem = fmt::format(
                  "sphere residual {:.1f} mm above {:.1f}: the torso is not rigid",
                  cor->fit.rms_residual_mm, joint_options.spine_max_residual_mm);
            }
          }
        }
      }
      if (!problem.empty()) {
        const JointCentreEstimate functional = estimate;
        fallback("functional method ill-posed: " + problem);
        if (may_fall_back && estimate.method == JointCentreMethod::kMissing &&
            functional.method == JointCentreMethod::kSphereFit) {
          // Nothing better than the weak functional estimate: keep it, flagged.
          estimate = functional;
          estimate.note =
              "functional method weak: " + problem + " (no marker at the joint)";
        }
      }
    }
    estimate.frames_valid = CountValid(estimate.position_in_world);
    if (estimate.method != JointCentreMethod::kMissing) {
      centre_column[joint] =
          AppendColumn(&augmented, name + "@centre", estimate.position_in_world);
    }
    LOG(INFO) << fmt::format("joint {}: {} ({}), residual {:.2f} mm, coverage {:.1f} deg",
                             name, ToString(estimate.method), estimate.note,
                             estimate.residual_mm, estimate.coverage_deg);
    out.push_back(std::move(estimate));
  }
  return out;
}

}  // namespace skeltrack
