#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/simulation/body_model.h"
#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/skeleton.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// A marker of the procedural subject: attached to a joint, sitting on a
// segment, at `offset_mm` from the joint centre in the segment's frame.
struct SubjectMarker {
  std::string label;
  std::string joint;
  std::string segment;
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();
  int joint_index = -1;    // in the skeleton
  int segment_index = -1;  // in the skeleton
};

// Loads a subject marker set (resources/subject/default_markerset.toml:
// [markers] LABEL = { joint, segment, offset = [x, y, z] }, mm) in file order,
// resolving joints and segments against `skeleton`. Throws InputError naming
// file, line and field.
std::vector<SubjectMarker> LoadSubjectMarkers(const std::filesystem::path& path,
                                              const SkeletonDefinition& skeleton);

// How the procedural subject varies from the average adult.
struct SubjectOptions {
  double height_mm = 1750.0;  // standing height; bone lengths and offsets scale with it
  // Per-bone relative length variation (standard deviation, fraction) around
  // the anthropometric proportions.
  double bone_length_variation = 0.0;
  // Standard deviation of marker placement around the template offsets, mm.
  double marker_placement_noise_mm = 0.0;
  // Amplitude of skin-motion wobble of each marker around its attachment, mm
  // (smooth, 1-3 Hz, random phase per marker and axis).
  double skin_wobble_mm = 0.0;
  int seed = 1;  // draws of variation, placement and wobble

  static const OptionRegistry<SubjectOptions>& Registry();
  std::string Check() const;
};

// The procedural subject: the default skeleton with one person's bone lengths
// and marker placement. Positions are exact, so it is the ground truth of
// calibration (Herda et al. 3: bone lengths, joint centres, marker offsets).
struct ProceduralSubject {
  const SkeletonDefinition* skeleton = nullptr;
  Eigen::VectorXd bone_lengths_mm;
  std::vector<SubjectMarker> markers;  // offsets after scaling and placement noise
  SubjectOptions options;

  // The spec's markerset.toml view (label, joint, segment).
  MarkerSet ToMarkerSet() const;
};

// Builds the subject from the default skeleton (core/skeleton DefaultSkeleton())
// and the default marker set (resources/subject/default_markerset.toml), or
// the given ones.
ProceduralSubject MakeProceduralSubject(const SubjectOptions& options,
                                        const SkeletonDefinition& skeleton,
                                        const std::vector<SubjectMarker>& markers);
ProceduralSubject MakeDefaultSubject(const SubjectOptions& options);

// Renders a DOF stream (frames x NumDofs()) of `subject` into marker
// trajectories (mm, labels = marker labels, all valid) and the joint stream
// the simulator builds the body solids from. Skin wobble is added here.
struct SubjectMotion {
  MarkerTrajectories markers;
  JointStream joints;
  std::vector<Pose> poses;  // per frame
};
SubjectMotion AnimateSubject(const ProceduralSubject& subject,
                             const std::vector<Eigen::VectorXd>& dofs_per_frame,
                             double frame_rate_hz);

// Writes truth/subject.json (skeleton name, height, bone lengths, marker
// joints, segments, offsets and rest marker-to-joint distances, the mean
// joint-centre position in its parent's frame) and truth/joints.csv
// (frame,joint,x,y,z of every joint centre every frame, mm).
void WriteSubjectTruth(const std::filesystem::path& truth_dir,
                       const ProceduralSubject& subject, const SubjectMotion& motion,
                       const std::string& motion_name);

}  // namespace skeltrack
