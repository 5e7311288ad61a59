#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace skeltrack {

// Joint centres over frames (world, mm): positions_mm[i][j] is joint
// `joints[j]` in frame `frames[i]` (nullopt where unknown).
struct JointCentreTrack {
  std::vector<std::string> joints;
  std::vector<int> frames;
  std::vector<std::vector<std::optional<Eigen::Vector3d>>> positions_mm;
};

// Reads a simulator's truth/joints.csv (frame,joint,x,y,z; mm). Throws
// InputError naming file, line and column on a bad row.
JointCentreTrack ReadTruthJointCentres(const std::filesystem::path& path);

// Joint-centre error of a calibrated skeleton against truth, frame by frame
// in the world: the lab's joint-centre location error (e.g. Ehrig et al.
// 2006), independent of how a model orients its segment frames.
struct JointCentreScore {
  struct Joint {
    std::string name;
    double rms_mm = 0.0;
    double max_mm = 0.0;
    int samples = 0;
  };
  std::vector<Joint> joints;  // joints present in both, in the model's order
  double rms_mm = 0.0;        // over every (frame, joint) sample
  double max_mm = 0.0;
  double worst_joint_rms_mm = 0.0;
  int frames = 0;  // model frames that have truth
};

// Scores `model` against `truth` at the model's frames (matched by frame
// number; joints by name). Frames or joints without truth are skipped.
JointCentreScore ScoreJointCentres(const JointCentreTrack& model,
                                   const JointCentreTrack& truth);

// How far a model puts a segment's origin joint relative to the segment's
// markers: the model's marker offsets (from the segment origin, in its
// frame) are aligned onto the truth's by the best rigid transform (Kabsch,
// Arun et al. 1987), which absorbs any difference in how the two orient the
// segment frame; the error is where the model's origin lands, mm. nullopt
// with fewer than 3 markers or collinear ones (the alignment is undefined).
std::optional<double> SegmentOriginError(
    const std::vector<Eigen::Vector3d>& model_offsets,
    const std::vector<Eigen::Vector3d>& truth_offsets);

}  // namespace skeltrack
