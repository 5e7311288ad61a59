#include "core/calibration/calibrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>

#include "core/calibration/calibration_model.h"
#include "core/calibration/procedural_subject_test_util.h"
#include "core/skeleton/forward_kinematics.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

using testing::MakeSubject;
using testing::MarkerSetOf;
using testing::Observe;
using testing::Subject;
using testing::TruthMarker;

TEST(CalibratorTest, RecoversProceduralSubject) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const Subject subject = MakeSubject(s, 200);
  const MarkerTrajectories trajectories = Observe(s, subject, 0.5, 0.03, 17);
  CalibrationOptions options;
  options.max_fit_frames = 60;
  const CalibrationResult result =
      Calibrate(trajectories, MarkerSetOf(subject), s, options, "procedural");
  const CalibrationModel& model = result.model;
  ASSERT_EQ(model.marker_model.NumMarkers(), 41);
  EXPECT_TRUE(model.unattached_markers.empty());
  ASSERT_GE(result.fit_frames.size(), 50u);

  // Functional centres for the ball and hinge joints, fallbacks documented.
  for (const JointStatistics& j : model.joints) {
    SCOPED_TRACE(j.joint + ": " + j.note);
    if (j.joint == "pelvis") {
      EXPECT_EQ(j.method, "hip_midpoint");
    } else {
      EXPECT_EQ(j.method, "sphere_fit");
      EXPECT_LT(j.residual_mm, 3.0);
      EXPECT_GT(j.coverage_deg, 30.0);
    }
  }

  // Bone lengths within 5 mm of the truth.
  double worst_bone = 0.0;
  double worst_joint = 0.0;
  double worst_distance = 0.0;
  for (const char* joint :
       {"l_elbow", "r_elbow", "l_wrist", "r_wrist", "l_knee", "r_knee", "l_ankle",
        "r_ankle", "l_hip", "r_hip", "l_shoulder", "r_shoulder"}) {
    const int b = s.joint(s.FindJoint(joint)).bone;
    SCOPED_TRACE(s.bones()[b].name);
    EXPECT_NEAR(result.bone_lengths_mm(b), subject.bone_lengths_mm(b), 5.0);
    worst_bone = std::max(
        worst_bone, std::abs(result.bone_lengths_mm(b) - subject.bone_lengths_mm(b)));
  }

  // Joint centres of the fitted skeleton within 10 mm of the truth (RMS over
  // the fitted frames, every key joint).
  std::vector<double> sum_sq(s.NumJoints(), 0.0);
  for (size_t k = 0; k < result.fit_frames.size(); ++k) {
    const Pose fitted = ComputePose(s, result.fit_dofs[k], result.bone_lengths_mm);
    const Pose truth =
        ComputePose(s, subject.dofs[result.fit_frames[k]], subject.bone_lengths_mm);
    for (int j = 0; j < s.NumJoints(); ++j) {
      sum_sq[j] +=
          (fitted.joint_in_world_mm[j] - truth.joint_in_world_mm[j]).squaredNorm();
    }
  }
  for (const JointStatistics& j : model.joints) {
    const int joint = s.FindJoint(j.joint);
    SCOPED_TRACE(j.joint);
    EXPECT_LT(std::sqrt(sum_sq[joint] / result.fit_frames.size()), 10.0);
    worst_joint =
        std::max(worst_joint, std::sqrt(sum_sq[joint] / result.fit_frames.size()));
  }

  // Marker-to-joint distances within 3 mm, and the fit residual near the noise.
  const Pose rest = ComputePose(s, RestDofs(s), subject.bone_lengths_mm);
  for (const TruthMarker& m : subject.markers) {
    const int k = model.marker_model.Find(m.label);
    ASSERT_GE(k, 0);
    const MarkerAttachment& a = model.marker_model.markers[k];
    const int segment_joint = s.segments()[a.segment].joint;
    const Eigen::Vector3d marker_at_rest =
        rest.joint_in_world_mm[segment_joint] +
        rest.world_from_joint[segment_joint] * m.offset_mm;
    const double truth_distance =
        (marker_at_rest - rest.joint_in_world_mm[a.joint]).norm();
    SCOPED_TRACE(m.label);
    EXPECT_NEAR(a.distance_to_joint_mm, truth_distance, 3.0);
    worst_distance =
        std::max(worst_distance, std::abs(a.distance_to_joint_mm - truth_distance));
    EXPECT_TRUE(a.has_offset);
    EXPECT_LT(model.marker_statistics[k].fit_residual_rms_mm, 2.5);
  }
  EXPECT_LT(model.marker_rms_mm, 1.5);

  // The distances the motion kept: every pair of one segment, at its true
  // distance (pairs across a joint that moved little are kept too, pairs of
  // segments farther apart never).
  int same_segment_pairs = 0;
  for (const TruthMarker& a : subject.markers) {
    for (const TruthMarker& b : subject.markers) {
      if (a.label < b.label &&
          model.marker_model.markers[model.marker_model.Find(a.label)].segment ==
              model.marker_model.markers[model.marker_model.Find(b.label)].segment)
        ++same_segment_pairs;
    }
  }
  int found_same_segment = 0;
  for (const MarkerPairStatistics& q : model.marker_pairs) {
    SCOPED_TRACE(q.a + "-" + q.b);
    const MarkerAttachment& a = model.marker_model.markers[model.marker_model.Find(q.a)];
    const MarkerAttachment& b = model.marker_model.markers[model.marker_model.Find(q.b)];
    EXPECT_LE(q.range_mm, CalibrationOptions{}.joint_centres.rigid.max_distance_range_mm);
    // Only pairs of one segment or of two that meet at a joint.
    const int ja = s.segments()[a.segment].joint, jb = s.segments()[b.segment].joint;
    EXPECT_TRUE(ja == jb || s.joint(ja).parent == jb || s.joint(jb).parent == ja);
    if (a.segment != b.segment) continue;
    ++found_same_segment;
    const auto truth_offset = [&](const std::string& label) {
      for (const TruthMarker& m : subject.markers)
        if (m.label == label) return m.offset_mm;
      return Eigen::Vector3d(Eigen::Vector3d::Zero());
    };
    EXPECT_NEAR(q.distance_mm, (truth_offset(q.a) - truth_offset(q.b)).norm(), 2.0);
    EXPECT_LT(q.spread_mm, 2.0);
  }
  EXPECT_EQ(found_same_segment, same_segment_pairs);
  std::printf(
      "procedural subject (0.5 mm noise, 3%% gaps): worst bone error %.2f mm, worst "
      "joint "
      "RMS error %.2f mm, worst marker-to-joint distance error %.2f mm, marker RMS %.2f "
      "mm\n",
      worst_bone, worst_joint, worst_distance, model.marker_rms_mm);

  // MODEL.json round trip.
  const std::filesystem::path dir = SKELTRACK_TEST_TMP_DIR;
  std::filesystem::create_directories(dir);
  SaveModel(dir / "calibrator_model.json", s, model);
  const CalibrationModel loaded = LoadModel(dir / "calibrator_model.json", s);
  EXPECT_EQ(loaded.marker_model.NumMarkers(), 41);
  EXPECT_EQ(loaded.joints.size(), model.joints.size());
  EXPECT_EQ(loaded.marker_pairs.size(), model.marker_pairs.size());
  EXPECT_NEAR(loaded.BoneLengths(s)(3), result.bone_lengths_mm(3), 1e-9);
  EXPECT_EQ(loaded.marker_statistics[5].histogram_counts,
            model.marker_statistics[5].histogram_counts);

  // The whole motion fitted frame by frame with the calibrated model.
  const MotionFit motion = FitMotion(trajectories, s, result, options.per_frame_fit, 20);
  EXPECT_EQ(motion.frames.size(), 80u);
  EXPECT_LT(motion.marker_rms_mm, 1.5);
}

}  // namespace
}  // namespace skeltrack
