#include "ui/labelling_model.h"

#include <algorithm>

#include "core/reconstruction/frame_observations.h"

namespace skeltrack::ui {

FramePoints ReconstructFramePoints(const Capture& capture, int frame,
                                   const ReconstructionOptions& options) {
  FramePoints result;
  result.frame = frame;
  if (frame < 0 || frame >= capture.NumFrames()) return result;
  const Reconstructor reconstructor(capture.cameras, options);
  const FrameObservations observations =
      MakeFrameObservations(capture.cameras, capture.frames[frame], frame);
  CentroidOwners owners = observations.EmptyOwners();
  reconstructor.MatchStereo(observations, /*binocular=*/false, &result.points, &owners);
  reconstructor.MatchStereo(observations, /*binocular=*/true, &result.points, &owners);
  int merged = 0;
  reconstructor.MergeDuplicates(observations, &result.points, &owners, &merged);
  return result;
}

LabellingModel::LabellingModel(FramePoints points, MarkerSet marker_set)
    : points_(std::move(points)), marker_set_(std::move(marker_set)) {
  label_of_point_.assign(points_.points.size(), -1);
  point_of_label_.assign(marker_set_.markers.size(), -1);
  rejected_.assign(points_.points.size(), false);
  current_label_ = marker_set_.markers.empty() ? -1 : 0;
}

void LabellingModel::SetCurrentLabel(int label) {
  current_label_ = (label >= 0 && label < NumLabels()) ? label : -1;
}

bool LabellingModel::Assign(int label, int point) {
  if (label < 0 || label >= NumLabels() || point < 0 || point >= NumPoints())
    return false;
  if (rejected_[point]) return false;
  if (const int old_point = point_of_label_[label]; old_point >= 0) {
    label_of_point_[old_point] = -1;
  }
  if (const int old_label = label_of_point_[point]; old_label >= 0) {
    point_of_label_[old_label] = -1;
  }
  point_of_label_[label] = point;
  label_of_point_[point] = label;
  return true;
}

bool LabellingModel::AssignCurrent(int point) {
  if (!Assign(current_label_, point)) return false;
  const int next = NextUnlabelled(current_label_);
  current_label_ = next >= 0 ? next : current_label_;
  return true;
}

void LabellingModel::ClearLabel(int label) {
  if (label < 0 || label >= NumLabels()) return;
  if (const int point = point_of_label_[label]; point >= 0) label_of_point_[point] = -1;
  point_of_label_[label] = -1;
}

void LabellingModel::Skip() {
  if (NumLabels() == 0) return;
  // The next label in order, whether labelled or not, when all are labelled.
  const int next = NextUnlabelled(current_label_);
  current_label_ =
      next >= 0 && next != current_label_ ? next : (current_label_ + 1) % NumLabels();
}

int LabellingModel::NextUnlabelled(int label) const {
  const int n = NumLabels();
  for (int k = 1; k <= n; ++k) {
    const int candidate = ((label < 0 ? -1 : label) + k) % n;
    if (point_of_label_[candidate] < 0) return candidate;
  }
  return -1;
}

int LabellingModel::NumAssigned() const {
  return static_cast<int>(std::count_if(point_of_label_.begin(), point_of_label_.end(),
                                        [](int p) { return p >= 0; }));
}

void LabellingModel::RejectPoint(int point) {
  if (point < 0 || point >= NumPoints()) return;
  if (const int label = label_of_point_[point]; label >= 0) point_of_label_[label] = -1;
  label_of_point_[point] = -1;
  rejected_[point] = true;
}

void LabellingModel::ReplacePoint(int point, const ReconstructedPoint& replacement) {
  if (point < 0 || point >= NumPoints()) return;
  points_.points[point] = replacement;
  rejected_[point] = false;
}

bool LabellingModel::AddMarker(const MarkerDefinition& marker) {
  if (marker.label.empty() || marker_set_.Find(marker.label) >= 0) return false;
  marker_set_.markers.push_back(marker);
  point_of_label_.push_back(-1);
  if (current_label_ < 0) current_label_ = NumLabels() - 1;
  return true;
}

void LabellingModel::RemoveMarker(int label) {
  if (label < 0 || label >= NumLabels()) return;
  ClearLabel(label);
  marker_set_.markers.erase(marker_set_.markers.begin() + label);
  point_of_label_.erase(point_of_label_.begin() + label);
  for (int& l : label_of_point_) {
    if (l > label) --l;
  }
  if (current_label_ >= NumLabels()) current_label_ = NumLabels() - 1;
}

void LabellingModel::SetMarkerSet(MarkerSet marker_set) {
  std::vector<int> point_of_label(marker_set.markers.size(), -1);
  for (int l = 0; l < static_cast<int>(marker_set.markers.size()); ++l) {
    const int old = marker_set_.Find(marker_set.markers[l].label);
    if (old >= 0) point_of_label[l] = point_of_label_[old];
  }
  marker_set_ = std::move(marker_set);
  point_of_label_ = std::move(point_of_label);
  std::fill(label_of_point_.begin(), label_of_point_.end(), -1);
  for (int l = 0; l < NumLabels(); ++l) {
    if (point_of_label_[l] >= 0) label_of_point_[point_of_label_[l]] = l;
  }
  current_label_ = NumLabels() == 0 ? -1 : std::max(0, NextUnlabelled(-1));
}

std::vector<SeedMarker> LabellingModel::Seed() const {
  std::vector<SeedMarker> seed;
  for (int l = 0; l < NumLabels(); ++l) {
    const int p = point_of_label_[l];
    if (p >= 0)
      seed.push_back(
          {marker_set_.markers[l].label, points_.points[p].position_in_world_mm});
  }
  return seed;
}

}  // namespace skeltrack::ui
