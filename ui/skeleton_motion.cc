#include "ui/skeleton_motion.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/identification/body_state_builder.h"
#include "core/identification/visibility.h"
#include "core/util/error.h"

namespace skeltrack::ui {
namespace {

namespace fs = std::filesystem;

bool IsFile(const fs::path& path) {
  std::error_code ec;
  return !path.empty() && fs::is_regular_file(path, ec);
}

}  // namespace

std::shared_ptr<const BodyPose> SkeletonMotion::BodyAt(int frame) const {
  if (frame < 0 || frame >= NumFrames()) return nullptr;
  return bodies[frame];
}

BodyPose MakeBodyPose(const SkeletonDefinition& skeleton, const Pose& pose,
                      const BodySolids& solids) {
  BodyPose body;
  body.joints_in_world = pose.joint_in_world_mm;
  for (const BoneDefinition& bone : skeleton.bones()) {
    const Eigen::Vector3d& to = bone.child_joint >= 0
                                    ? pose.joint_in_world_mm[bone.child_joint]
                                    : pose.end_site_in_world_mm[bone.end_site];
    body.bones.push_back({pose.joint_in_world_mm[bone.parent_joint], to});
  }
  for (const BodySolid& solid : solids.solids) {
    if (solid.type == SolidType::kSphere) {
      body.head_center_in_world = solid.a_in_world_mm;
      body.head_radius_mm = solid.radius_mm;
      body.head_segment = solid.segment;
    } else if (solid.type == SolidType::kCylinder) {
      body.cylinders.push_back(
          {solid.segment, solid.a_in_world_mm, solid.b_in_world_mm, solid.radius_mm});
    }
  }
  return body;
}

BodyPose BodyPoseFromBvh(const BvhMotion& motion, int frame) {
  BodyPose body;
  if (frame < 0 || frame >= motion.NumFrames()) return body;
  const std::vector<Eigen::Vector3d> positions = BvhNodePositions(motion, frame);
  for (size_t n = 0; n < motion.nodes.size(); ++n) {
    const BvhNode& node = motion.nodes[n];
    if (!node.end_site) body.joints_in_world.push_back(positions[n]);
    if (node.parent >= 0) body.bones.push_back({positions[node.parent], positions[n]});
  }
  return body;
}

std::vector<Eigen::VectorXd> DofsFromReportJson(const std::string& report_json,
                                                int num_dofs, const std::string& file) {
  std::vector<Eigen::VectorXd> dofs;
  if (report_json.empty()) return dofs;
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(report_json);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, 0, "", fmt::format("not JSON: {}", e.what()));
  }
  if (!json.contains("skeleton") || !json["skeleton"].contains("dofs")) return dofs;
  const nlohmann::json& rows = json["skeleton"]["dofs"];
  if (!rows.is_array()) throw InputError(file, 0, "/skeleton/dofs", "not an array");
  dofs.reserve(rows.size());
  for (size_t f = 0; f < rows.size(); ++f) {
    const nlohmann::json& row = rows[f];
    if (!row.is_array() || (!row.empty() && static_cast<int>(row.size()) != num_dofs)) {
      throw InputError(file, 0, fmt::format("/skeleton/dofs/{}", f),
                       fmt::format("expected {} numbers", num_dofs));
    }
    Eigen::VectorXd values(static_cast<int>(row.size()));
    for (size_t d = 0; d < row.size(); ++d) {
      if (!row[d].is_number()) {
        throw InputError(file, 0, fmt::format("/skeleton/dofs/{}/{}", f, d),
                         "not a number");
      }
      values[static_cast<int>(d)] = row[d].get<double>();
    }
    dofs.push_back(std::move(values));
  }
  return dofs;
}

std::shared_ptr<const SkeletonMotion> MakeSkeletonMotion(
    std::shared_ptr<const CalibrationModel> model,
    const std::vector<Eigen::VectorXd>& dofs, const std::vector<std::string>& labels,
    const BodySolidsOptions& options) {
  const SkeletonDefinition& skeleton = DefaultSkeleton();
  auto motion = std::make_shared<SkeletonMotion>();
  const Eigen::VectorXd lengths = model->BoneLengths(skeleton);
  for (const std::string& label : labels) {
    motion->model_of_label.push_back(model->marker_model.Find(label));
  }
  const size_t n = dofs.size();
  motion->dofs = dofs;
  motion->poses.resize(n);
  motion->solids.resize(n);
  motion->bodies.resize(n);
  for (size_t f = 0; f < n; ++f) {
    if (dofs[f].size() != skeleton.NumDofs()) continue;
    motion->poses[f] = ComputePose(skeleton, dofs[f], lengths);
    motion->solids[f] =
        BuildBodySolids(skeleton, *motion->poses[f], model->marker_model, options);
    motion->bodies[f] = std::make_shared<const BodyPose>(
        MakeBodyPose(skeleton, *motion->poses[f], motion->solids[f]));
  }
  motion->model = std::move(model);
  return motion;
}

fs::path FindModelFile(const fs::path& result_dir, const fs::path& capture_dir,
                       const fs::path& hint) {
  if (IsFile(hint)) return hint;
  std::vector<fs::path> candidates;
  if (!result_dir.empty()) candidates.push_back(result_dir / "MODEL.json");
  if (!capture_dir.empty()) {
    const fs::path dir = fs::absolute(capture_dir).lexically_normal();
    const fs::path parent = dir.has_filename() ? dir.parent_path() : dir;
    candidates.push_back(dir / "MODEL.json");
    candidates.push_back(parent / "MODEL.json");
    candidates.push_back(parent / "calibration" / "MODEL.json");
  }
  for (const fs::path& candidate : candidates) {
    if (IsFile(candidate)) return candidate;
  }
  return {};
}

std::shared_ptr<const SkeletonMotion> LoadSkeletonMotion(const ResultSnapshot& result,
                                                         const fs::path& capture_dir,
                                                         const fs::path& model_hint,
                                                         std::string* note) {
  const SkeletonDefinition& skeleton = DefaultSkeleton();
  const TrackResult& track = *result.result;
  const std::string report_file = (result.dir / "report.json").string();
  const std::vector<Eigen::VectorXd> dofs =
      DofsFromReportJson(result.report_json, skeleton.NumDofs(), report_file);
  bool any_fit = false;
  for (const Eigen::VectorXd& d : dofs) any_fit = any_fit || d.size() > 0;
  if (any_fit) {
    const fs::path model_path = FindModelFile(
        result.dir, capture_dir, model_hint.empty() ? result.model_path : model_hint);
    if (!model_path.empty()) {
      auto model =
          std::make_shared<const CalibrationModel>(LoadModel(model_path, skeleton));
      int matched = 0;
      for (const std::string& label : track.labels) {
        matched += model->marker_model.Find(label) >= 0;
      }
      // A model of another marker set is not the one this result was made with.
      if (2 * matched >= track.NumLabels()) {
        std::vector<Eigen::VectorXd> frames = dofs;
        frames.resize(std::max<size_t>(frames.size(), track.num_frames));
        auto motion = std::make_shared<SkeletonMotion>(
            *MakeSkeletonMotion(std::move(model), frames, track.labels));
        motion->model_path = model_path;
        if (note != nullptr) {
          *note = fmt::format("skeleton: {} fitted frames, model {}",
                              std::count_if(frames.begin(), frames.end(),
                                            [](const auto& d) { return d.size() > 0; }),
                              model_path.string());
        }
        return motion;
      }
    }
  }
  const fs::path bvh_path = result.dir / "skeleton.bvh";
  if (result.dir.empty() || !IsFile(bvh_path)) return nullptr;
  const BvhMotion bvh = ReadBvh(bvh_path);
  auto motion = std::make_shared<SkeletonMotion>();
  motion->bvh_path = bvh_path;
  motion->model_of_label.assign(track.NumLabels(), -1);
  const int n = std::max(bvh.NumFrames(), track.num_frames);
  motion->dofs.resize(n);
  motion->poses.resize(n);
  motion->solids.resize(n);
  motion->bodies.resize(n);
  for (int f = 0; f < bvh.NumFrames(); ++f) {
    motion->bodies[f] = std::make_shared<const BodyPose>(BodyPoseFromBvh(bvh, f));
  }
  if (note != nullptr) {
    *note =
        fmt::format("skeleton: {} frames from {} (no MODEL.json found: no body solids)",
                    bvh.NumFrames(), bvh_path.string());
  }
  return motion;
}

std::string ToString(RayVisibility visibility) {
  switch (visibility) {
    case RayVisibility::kSeen:
      return "seen";
    case RayVisibility::kOccluded:
      return "occluded";
    case RayVisibility::kFacesAway:
      return "faces_away";
    case RayVisibility::kOutOfView:
      return "out_of_view";
    case RayVisibility::kNotSeen:
      return "not_seen";
  }
  return "unknown";
}

MarkerRays ClassifyMarkerRays(const CaptureSnapshot& snapshot,
                              const ResultSnapshot& result, int frame, int label,
                              const SkeletonMotion* skeleton) {
  MarkerRays rays;
  const Capture& capture = snapshot.capture;
  const TrackResult& track = *result.result;
  const size_t num_cameras = capture.cameras.size();
  rays.visibility.assign(num_cameras, RayVisibility::kNotSeen);
  rays.solid_hit_in_world.assign(num_cameras, std::nullopt);
  rays.hit_segment.assign(num_cameras, -1);
  if (frame < 0 || frame >= track.num_frames || label < 0 || label >= track.NumLabels()) {
    return rays;
  }
  const LabelledPoint& point = track.At(frame, label);
  rays.marker_in_world = point.position_mm;
  auto mark_seen = [&](int result_camera) {
    if (result_camera < 0 ||
        result_camera >= static_cast<int>(result.capture_camera_of.size()))
      return;
    const int c = result.capture_camera_of[result_camera];
    if (c >= 0) rays.visibility[c] = RayVisibility::kSeen;
  };
  for (int rc : point.cameras) mark_seen(rc);
  for (const auto& [rc, index] : point.centroids) mark_seen(rc);

  // The skeleton's view of this marker: its attachment and the frame's solids.
  const SkeletonDefinition& definition = DefaultSkeleton();
  const Pose* pose = nullptr;
  const BodySolids* solids = nullptr;
  const MarkerAttachment* attachment = nullptr;
  if (skeleton != nullptr && skeleton->model && frame < skeleton->NumFrames() &&
      skeleton->poses[frame] &&
      label < static_cast<int>(skeleton->model_of_label.size()) &&
      skeleton->model_of_label[label] >= 0) {
    pose = &*skeleton->poses[frame];
    solids = &skeleton->solids[frame];
    attachment = &skeleton->model->marker_model.markers[skeleton->model_of_label[label]];
  }
  std::optional<VisibilityTester> tester;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  if (attachment != nullptr) {
    VisibilityOptions options;
    options.occlusion_clearance_mm = solids->options.marker_clearance_mm;
    tester.emplace(capture.cameras, options);
    normal = SkinNormal(definition, *pose, attachment->segment, attachment->joint,
                        point.position_mm);
  }
  for (size_t c = 0; c < num_cameras; ++c) {
    if (rays.visibility[c] == RayVisibility::kSeen) continue;
    const auto pixel = capture.cameras[c].Project(point.position_mm);
    if (!pixel || !capture.cameras[c].InImage(*pixel)) {
      rays.visibility[c] = RayVisibility::kOutOfView;
      continue;
    }
    if (!tester) continue;
    const int camera = static_cast<int>(c);
    if (!tester->FacesCamera(point.position_mm, normal, camera)) {
      rays.visibility[c] = RayVisibility::kFacesAway;
      continue;
    }
    OcclusionResult hit;
    Eigen::Vector3d hit_from = point.position_mm;
    Eigen::Vector3d hit_to = point.position_mm;
    const OcclusionQuery query = [&](const Eigen::Vector3d& from,
                                     const Eigen::Vector3d& to, int segment, int joint) {
      hit = FindOcclusion(definition, *solids, from, to, segment, joint);
      hit_from = from;
      hit_to = to;
      return hit.occluded;
    };
    if (tester->Occluded(point.position_mm, camera, attachment->segment,
                         attachment->joint, query)) {
      rays.visibility[c] = RayVisibility::kOccluded;
      rays.hit_segment[c] = hit.segment;
      rays.solid_hit_in_world[c] = hit_from + hit.t * (hit_to - hit_from);
    }
  }
  return rays;
}

std::vector<std::optional<Eigen::Vector3d>> PredictLabel(const SkeletonMotion& skeleton,
                                                         int label, int first_frame,
                                                         int last_frame) {
  std::vector<std::optional<Eigen::Vector3d>> out;
  if (last_frame < first_frame) return out;
  out.resize(last_frame - first_frame + 1);
  if (!skeleton.model || label < 0 ||
      label >= static_cast<int>(skeleton.model_of_label.size()) ||
      skeleton.model_of_label[label] < 0) {
    return out;
  }
  const MarkerAttachment& attachment =
      skeleton.model->marker_model.markers[skeleton.model_of_label[label]];
  if (!attachment.has_offset) return out;
  for (int f = first_frame; f <= last_frame; ++f) {
    if (f < 0 || f >= skeleton.NumFrames() || !skeleton.poses[f]) continue;
    out[f - first_frame] =
        PredictMarker(DefaultSkeleton(), *skeleton.poses[f], attachment);
  }
  return out;
}

}  // namespace skeltrack::ui
