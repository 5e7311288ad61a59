#include "core/identification/label_state.h"

#include <glog/logging.h>

#include "core/identification/inventory_geometry.h"

namespace skeltrack {

std::string FlagsToString(uint32_t flags) {
  static constexpr std::pair<uint32_t, const char*> kNames[] = {
      {kFlagBinocularOnly, "binocular_only"},
      {kFlagRigidityFailure, "rigidity_failure"},
      {kFlagPredicted, "predicted"},
      {kFlagBound, "bound"},
      {kFlagEnvelope, "off_body"},
      {kFlagFitRejected, "fit_rejected"},
      {kFlagDiscovered, "discovered"},
      {kFlagGapFilled, "gap_filled"},
      {kFlagRaySnapped, "ray_snapped"},
  };
  std::string text;
  for (const auto& [bit, name] : kNames) {
    if ((flags & bit) == 0) continue;
    if (!text.empty()) text += ';';
    text += name;
  }
  return text;
}

void LabelEstimate::SetFromPoint(const ReconstructedPoint& p, int point_index,
                                 MarkerSource from) {
  found = true;
  position_in_world_mm = p.position_in_world_mm;
  source = from;
  point = point_index;
  residual_px = p.residual_px;
  centroids = p.centroids;
  placed_on_rays = false;
  if (p.NumCameras() == 2) flags |= kFlagBinocularOnly;
}

void LabelEstimate::Clear() {
  found = false;
  source = MarkerSource::kMissing;
  point = -1;
  residual_px = std::numeric_limits<double>::quiet_NaN();
  centroids.clear();
  placed_on_rays = false;
}

LabelHistory::LabelHistory(int num_labels) : entries_(num_labels) {}

void LabelHistory::Push(const std::vector<LabelEstimate>& labels,
                        const std::vector<Eigen::Vector3d>& joint_in_world_mm) {
  CHECK_EQ(labels.size(), entries_.size());
  CHECK_EQ(joint_in_world_mm.size(), entries_.size());
  for (size_t l = 0; l < labels.size(); ++l) {
    Entry& e = entries_[l];
    const LabelEstimate& estimate = labels[l];
    if (!estimate.found) {
      e.depth = 0;
      ++e.gap_frames;
      continue;
    }
    for (int k = kDepth - 1; k > 0; --k) {
      e.position[k] = e.position[k - 1];
      e.joint[k] = e.joint[k - 1];
      e.measured[k] = e.measured[k - 1];
    }
    e.measured[0] = estimate.source == MarkerSource::kTrinocular ||
                    estimate.source == MarkerSource::kBinocular ||
                    estimate.source == MarkerSource::kTracked ||
                    estimate.source == MarkerSource::kClosestLimb;
    e.ever_measured = e.ever_measured || e.measured[0];
    e.position[0] = estimate.position_in_world_mm;
    e.joint[0] = joint_in_world_mm[l];
    e.depth = std::min(kDepth, e.depth + 1);
    if (estimate.source == MarkerSource::kPredicted) {
      ++e.gap_frames;
    } else {
      e.gap_frames = 0;
    }
  }
}

void LabelHistory::Push(const std::vector<LabelEstimate>& labels, const BodyState& body) {
  std::vector<Eigen::Vector3d> joints(labels.size());
  for (size_t l = 0; l < labels.size(); ++l) {
    const bool anchored =
        body.valid && l < body.anchors.size() && body.anchors[l].joint >= 0;
    joints[l] =
        anchored ? body.anchors[l].joint_in_world_mm : labels[l].position_in_world_mm;
    if (!anchored || !labels[l].found || labels[l].source == MarkerSource::kPredicted ||
        labels[l].placed_on_rays) {
      continue;
    }
    const MarkerAnchor& anchor = body.anchors[l];
    if (!anchor.has_segment_frame) continue;
    entries_[l].has_local = true;
    entries_[l].local_in_segment_mm =
        anchor.world_from_segment.transpose() *
        (labels[l].position_in_world_mm - anchor.segment_origin_in_world_mm);
  }
  Push(labels, joints);
}

bool LabelHistory::Measured(int label, int frames) const {
  const Entry& e = entries_[label];
  if (frames > e.depth) return false;
  for (int k = 0; k < frames; ++k) {
    if (!e.measured[k]) return false;
  }
  return true;
}

std::optional<Eigen::Vector3d> LabelHistory::LastLocal(int label) const {
  if (!entries_[label].has_local) return std::nullopt;
  return entries_[label].local_in_segment_mm;
}

const Eigen::Vector3d& LabelHistory::Position(int label, int age) const {
  CHECK(age >= 1 && age <= entries_[label].depth);
  return entries_[label].position[age - 1];
}

const Eigen::Vector3d& LabelHistory::Joint(int label, int age) const {
  CHECK(age >= 1 && age <= entries_[label].depth);
  return entries_[label].joint[age - 1];
}

std::optional<Eigen::Vector3d> LabelHistory::Predict(int label) const {
  const Entry& e = entries_[label];
  switch (e.depth) {
    case 0:
      return std::nullopt;
    case 1:
      return e.position[0];
    case 2:
      return 2.0 * e.position[0] - e.position[1];
    default:
      return PredictConstantAcceleration(e.position[2], e.position[1], e.position[0]);
  }
}

}  // namespace skeltrack
