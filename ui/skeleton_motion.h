#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/calibration_model.h"
#include "core/skeleton/body_solids.h"
#include "core/skeleton/bvh.h"
#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/skeleton.h"
#include "ui/studio_data.h"

namespace skeltrack::ui {

// A body posture to draw in the 3-D view, world coordinates, mm: the skeleton's
// bones as lines, the body solids of the posture (Herda et al. 2.2.3) as
// cylinders and the head as a sphere.
struct BodyPose {
  struct Bone {
    Eigen::Vector3d from_in_world = Eigen::Vector3d::Zero();
    Eigen::Vector3d to_in_world = Eigen::Vector3d::Zero();
  };
  struct Cylinder {
    int segment = -1;  // skeleton segment index
    Eigen::Vector3d from_in_world = Eigen::Vector3d::Zero();
    Eigen::Vector3d to_in_world = Eigen::Vector3d::Zero();
    double radius_mm = 30.0;
  };
  std::vector<Bone> bones;  // one per skeleton bone
  std::vector<Cylinder> cylinders;
  std::optional<Eigen::Vector3d> head_center_in_world;
  double head_radius_mm = 100.0;
  int head_segment = -1;
  std::vector<Eigen::Vector3d> joints_in_world;  // per joint
};

// The bones, cylinders and head of a posture and its body solids.
BodyPose MakeBodyPose(const SkeletonDefinition& skeleton, const Pose& pose,
                      const BodySolids& solids);

// The bones of BVH frame `frame` (core/skeleton/bvh.h BvhNodePositions): one
// line from every node to its parent; no solids (a BVH has no marker model).
BodyPose BodyPoseFromBvh(const BvhMotion& motion, int frame);

// The fitted skeleton of a track result or a calibration motion, per frame:
// the posture (forward kinematics of the fitted DOF with the model's bone
// lengths), its body solids, and what the 3-D view draws. Immutable once
// built (shared with the GUI as std::shared_ptr<const SkeletonMotion>).
struct SkeletonMotion {
  std::filesystem::path model_path;  // MODEL.json it came from ("" for BVH only)
  std::filesystem::path bvh_path;    // skeleton.bvh it came from ("" for DOF)
  // Null when only a BVH was found (bones drawn, no solids, no ray tests).
  std::shared_ptr<const CalibrationModel> model;
  // Result label -> index into model->marker_model (-1: not a model marker).
  std::vector<int> model_of_label;
  // Per frame, parallel; a frame before the first fit has no DOF (size 0)
  // and no pose.
  std::vector<Eigen::VectorXd> dofs;
  std::vector<std::optional<Pose>> poses;
  std::vector<BodySolids> solids;
  std::vector<std::shared_ptr<const BodyPose>> bodies;  // null: nothing to draw

  int NumFrames() const { return static_cast<int>(bodies.size()); }
  // The body of a frame, or null.
  std::shared_ptr<const BodyPose> BodyAt(int frame) const;
};

// The per-frame DOF of a skeleton-based run's report.json ("skeleton"."dofs",
// WriteSkeletonTrackReportJson); a frame before the first fit is an empty
// vector. Empty when the report has none. Throws InputError naming `file`
// when a row has the wrong size.
std::vector<Eigen::VectorXd> DofsFromReportJson(const std::string& report_json,
                                                int num_dofs, const std::string& file);

// Postures, solids and bodies of `dofs` (one vector per frame) with the
// model's bone lengths and marker model (core/skeleton ComputePose and
// BuildBodySolids); `labels` are the result's labels.
std::shared_ptr<const SkeletonMotion> MakeSkeletonMotion(
    std::shared_ptr<const CalibrationModel> model,
    const std::vector<Eigen::VectorXd>& dofs, const std::vector<std::string>& labels,
    const BodySolidsOptions& options = {});

// The MODEL.json a track output was made with: `hint` (a session's model)
// when given, else the first of OUT/MODEL.json, CAPTURE/MODEL.json,
// CAPTURE/../MODEL.json and CAPTURE/../calibration/MODEL.json (the demo's
// layout). Empty when none exists.
std::filesystem::path FindModelFile(const std::filesystem::path& result_dir,
                                    const std::filesystem::path& capture_dir,
                                    const std::filesystem::path& hint = {});

// The fitted skeleton of a track output, when it has one: report.json's DOF
// with MODEL.json (FindModelFile), else OUT/skeleton.bvh alone. Null when the
// result was tracked without the skeleton. Throws InputError on a malformed
// model or BVH. `note` (optional) says what was loaded.
std::shared_ptr<const SkeletonMotion> LoadSkeletonMotion(
    const ResultSnapshot& result, const std::filesystem::path& capture_dir,
    const std::filesystem::path& model_hint = {}, std::string* note = nullptr);

// How the line from a marker to one camera fares (Herda et al. 2.2.3).
enum class RayVisibility {
  kSeen,       // the camera contributed a centroid to the marker
  kOccluded,   // in view and facing it, but a body solid blocks the line
  kFacesAway,  // the marker's skin normal points away from the camera
  kOutOfView,  // the marker projects outside the image
  kNotSeen,    // in view, no centroid, and no body model says why
};
std::string ToString(RayVisibility visibility);

// The rays of the selected marker to every camera (capture camera order).
struct MarkerRays {
  Eigen::Vector3d marker_in_world = Eigen::Vector3d::Zero();
  std::vector<RayVisibility> visibility;
  // kOccluded: where the ray enters the solid and the solid's segment.
  std::vector<std::optional<Eigen::Vector3d>> solid_hit_in_world;
  std::vector<int> hit_segment;  // -1 unless kOccluded
};

// Classifies the rays of result label `label` in `frame`: cameras that
// contributed are kSeen, cameras it projects outside of kOutOfView; with a
// fitted skeleton, core's visibility test (VisibilityTester::FacesCamera with
// the skin normal of core/identification SkinNormal) gives kFacesAway and its
// occlusion test (VisibilityTester::Occluded over core/skeleton FindOcclusion
// on the frame's body solids) kOccluded with the solid hit.
MarkerRays ClassifyMarkerRays(const CaptureSnapshot& capture,
                              const ResultSnapshot& result, int frame, int label,
                              const SkeletonMotion* skeleton = nullptr);

// Where the skeleton prediction puts `label` in each frame of [first, last]:
// the model's local-offset placement on the frame's fitted posture
// (core/skeleton PredictMarker). nullopt for frames without a posture or a
// label without a reliable offset.
std::vector<std::optional<Eigen::Vector3d>> PredictLabel(const SkeletonMotion& skeleton,
                                                         int label, int first_frame,
                                                         int last_frame);

}  // namespace skeltrack::ui
