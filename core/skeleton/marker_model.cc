#include "core/skeleton/marker_model.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "core/util/error.h"

namespace skeltrack {
namespace {

std::string WithoutPrefix(const std::string& label) {
  const size_t colon = label.rfind(':');
  return colon == std::string::npos ? label : label.substr(colon + 1);
}

double Median(std::vector<double> values) {
  CHECK(!values.empty());
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + mid);
  return 0.5 * (lower + upper);
}

// 1.4826 x median absolute deviation: the standard deviation for Gaussian data.
double RobustSpread(const std::vector<double>& values, double median) {
  std::vector<double> deviations(values.size());
  for (size_t i = 0; i < values.size(); ++i) deviations[i] = std::abs(values[i] - median);
  return 1.4826 * Median(std::move(deviations));
}

}  // namespace

int MarkerModel::Find(const std::string& label) const {
  for (int m = 0; m < NumMarkers(); ++m) {
    if (markers[m].label == label) return m;
  }
  const std::string bare = WithoutPrefix(label);
  for (int m = 0; m < NumMarkers(); ++m) {
    if (WithoutPrefix(markers[m].label) == bare) return m;
  }
  return -1;
}

MarkerModel MarkerModelFromMarkerSet(const SkeletonDefinition& skeleton,
                                     const MarkerSet& marker_set,
                                     const std::string& source) {
  MarkerModel model;
  for (const MarkerDefinition& definition : marker_set.markers) {
    MarkerAttachment marker;
    marker.label = definition.label;
    const std::string field = "markers." + definition.label;
    if (definition.joint.empty() && !definition.segment.empty() &&
        skeleton.FindSegment(definition.segment) >= 0) {
      // Only a segment given: the sphere is centred on the segment's joint.
      marker.joint = skeleton.segments()[skeleton.FindSegment(definition.segment)].joint;
    } else {
      marker.joint = skeleton.FindJoint(definition.joint);
    }
    if (marker.joint < 0) {
      throw InputError(source, 0, field + ".joint",
                       fmt::format("\"{}\" is not a joint of skeleton \"{}\"",
                                   definition.joint, skeleton.name()));
    }
    if (definition.segment.empty()) {
      marker.segment = skeleton.DefaultSegmentOfJoint(marker.joint);
    } else {
      marker.segment = skeleton.FindSegment(definition.segment);
      if (marker.segment < 0) {
        throw InputError(source, 0, field + ".segment",
                         fmt::format("\"{}\" is not a segment of skeleton \"{}\"",
                                     definition.segment, skeleton.name()));
      }
    }
    const bool duplicate =
        std::any_of(model.markers.begin(), model.markers.end(),
                    [&](const MarkerAttachment& m) { return m.label == marker.label; });
    if (duplicate) {
      throw InputError(source, 0, field, "duplicate marker label");
    }
    model.markers.push_back(marker);
  }
  return model;
}

const Eigen::Matrix3d& SegmentRotation(const SkeletonDefinition& skeleton,
                                       const Pose& pose, const MarkerAttachment& marker) {
  return pose.world_from_joint[skeleton.segments()[marker.segment].joint];
}

const Eigen::Vector3d& SegmentOrigin(const SkeletonDefinition& skeleton, const Pose& pose,
                                     const MarkerAttachment& marker) {
  return pose.joint_in_world_mm[skeleton.segments()[marker.segment].joint];
}

Eigen::Vector3d PredictMarker(const SkeletonDefinition& skeleton, const Pose& pose,
                              const MarkerAttachment& marker) {
  CHECK(marker.has_offset) << marker.label;
  return SegmentOrigin(skeleton, pose, marker) +
         SegmentRotation(skeleton, pose, marker) * marker.offset_in_segment_mm;
}

double DistanceToJointMm(const Pose& pose, const MarkerAttachment& marker,
                         const Eigen::Vector3d& marker_in_world_mm) {
  return (marker_in_world_mm - pose.joint_in_world_mm[marker.joint]).norm();
}

bool PassesDistanceTest(const Pose& pose, const MarkerAttachment& marker,
                        const Eigen::Vector3d& marker_in_world_mm, double num_spreads,
                        double min_tolerance_mm) {
  CHECK(marker.has_distance) << marker.label;
  const double tolerance =
      std::max(num_spreads * marker.distance_spread_mm, min_tolerance_mm);
  return std::abs(DistanceToJointMm(pose, marker, marker_in_world_mm) -
                  marker.distance_to_joint_mm) <= tolerance;
}

void EstimateAttachmentStatistics(const SkeletonDefinition& skeleton,
                                  const std::vector<Pose>& poses,
                                  const std::vector<Eigen::Vector3d>& marker_in_world_mm,
                                  MarkerAttachment* marker) {
  CHECK_EQ(poses.size(), marker_in_world_mm.size());
  marker->num_samples = static_cast<int>(poses.size());
  if (poses.empty()) {
    marker->has_distance = false;
    marker->has_offset = false;
    return;
  }
  std::vector<double> distances(poses.size());
  std::vector<double> offsets[3];
  for (auto& o : offsets) o.resize(poses.size());
  for (size_t f = 0; f < poses.size(); ++f) {
    distances[f] = DistanceToJointMm(poses[f], *marker, marker_in_world_mm[f]);
    const Eigen::Vector3d local =
        SegmentRotation(skeleton, poses[f], *marker).transpose() *
        (marker_in_world_mm[f] - SegmentOrigin(skeleton, poses[f], *marker));
    for (int c = 0; c < 3; ++c) offsets[c][f] = local[c];
  }
  marker->distance_to_joint_mm = Median(distances);
  marker->distance_spread_mm = RobustSpread(distances, marker->distance_to_joint_mm);
  for (int c = 0; c < 3; ++c) {
    marker->offset_in_segment_mm[c] = Median(offsets[c]);
    marker->offset_spread_mm[c] =
        RobustSpread(offsets[c], marker->offset_in_segment_mm[c]);
  }
  marker->has_distance = true;
  marker->has_offset = true;
}

nlohmann::json MarkerModelToJson(const SkeletonDefinition& skeleton,
                                 const MarkerModel& model) {
  nlohmann::json markers = nlohmann::json::array();
  for (const MarkerAttachment& m : model.markers) {
    nlohmann::json j;
    j["label"] = m.label;
    j["joint"] = skeleton.joint(m.joint).name;
    j["segment"] = skeleton.segments()[m.segment].name;
    j["has_distance"] = m.has_distance;
    j["distance_to_joint_mm"] = m.distance_to_joint_mm;
    j["distance_spread_mm"] = m.distance_spread_mm;
    j["has_offset"] = m.has_offset;
    j["offset_in_segment_mm"] = {m.offset_in_segment_mm.x(), m.offset_in_segment_mm.y(),
                                 m.offset_in_segment_mm.z()};
    j["offset_spread_mm"] = {m.offset_spread_mm.x(), m.offset_spread_mm.y(),
                             m.offset_spread_mm.z()};
    j["num_samples"] = m.num_samples;
    markers.push_back(j);
  }
  return markers;
}

MarkerModel MarkerModelFromJson(const SkeletonDefinition& skeleton,
                                const nlohmann::json& json, const std::string& source) {
  if (!json.is_array()) throw InputError(source, 0, "markers", "must be an array");
  MarkerModel model;
  for (size_t i = 0; i < json.size(); ++i) {
    const nlohmann::json& j = json[i];
    const std::string field = fmt::format("markers[{}]", i);
    try {
      MarkerAttachment m;
      m.label = j.at("label").get<std::string>();
      const std::string joint = j.at("joint").get<std::string>();
      m.joint = skeleton.FindJoint(joint);
      if (m.joint < 0) {
        throw InputError(source, 0, field + ".joint", "unknown joint \"" + joint + "\"");
      }
      const std::string segment = j.at("segment").get<std::string>();
      m.segment = skeleton.FindSegment(segment);
      if (m.segment < 0) {
        throw InputError(source, 0, field + ".segment",
                         "unknown segment \"" + segment + "\"");
      }
      m.has_distance = j.value("has_distance", false);
      m.distance_to_joint_mm = j.value("distance_to_joint_mm", 0.0);
      m.distance_spread_mm = j.value("distance_spread_mm", 0.0);
      m.has_offset = j.value("has_offset", false);
      if (j.contains("offset_in_segment_mm")) {
        const auto v = j.at("offset_in_segment_mm").get<std::vector<double>>();
        if (v.size() != 3) {
          throw InputError(source, 0, field + ".offset_in_segment_mm", "needs 3 numbers");
        }
        m.offset_in_segment_mm = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      if (j.contains("offset_spread_mm")) {
        const auto v = j.at("offset_spread_mm").get<std::vector<double>>();
        if (v.size() != 3) {
          throw InputError(source, 0, field + ".offset_spread_mm", "needs 3 numbers");
        }
        m.offset_spread_mm = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      m.num_samples = j.value("num_samples", 0);
      model.markers.push_back(m);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(source, 0, field, e.what());
    }
  }
  return model;
}

}  // namespace skeltrack
