// Scores a real calibration (core/calibration) of the procedural subject's
// calibration motion against its truth/subject.json: the end-to-end use of
// EvaluateModel that `skeltrack evaluate --model` makes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "core/calibration/calibration_model.h"
#include "core/calibration/calibrator.h"
#include "core/evaluation/evaluation.h"
#include "core/evaluation/model_scoring.h"
#include "core/simulation/motion_generator.h"
#include "core/simulation/procedural_subject.h"
#include "core/util/atomic_file.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

TEST(ModelScoring, CalibrationOfTheProceduralSubjectIsScoredAgainstItsTruth) {
  const ProceduralSubject subject = MakeDefaultSubject(SubjectOptions{});
  const SubjectMotion motion = AnimateSubject(
      subject, GenerateMotion(subject, MotionKind::kCalibration, MotionOptions{}), 100.0);
  const auto dir = testing_support::TestScratchDir("model_scoring_test");
  std::filesystem::create_directories(dir);
  WriteSubjectTruth(dir, subject, motion, "calibration");
  const CalibrationResult calibration = Calibrate(
      motion.markers, subject.ToMarkerSet(), *subject.skeleton, CalibrationOptions{});
  const nlohmann::json model =
      nlohmann::json::parse(ModelToJson(*subject.skeleton, calibration.model));
  const nlohmann::json truth =
      nlohmann::json::parse(ReadFileToString(dir / "subject.json"));
  const ModelEvaluation e = EvaluateModel(model, truth);
  ASSERT_TRUE(e.available) << e.note;
  EXPECT_EQ(e.bones.size(), static_cast<size_t>(subject.skeleton->NumBones()));
  EXPECT_EQ(e.marker_distances.size(), subject.markers.size());
  std::cout << "bones rms " << e.bone_rms_mm << " max " << e.bone_max_mm
            << " | marker distances rms " << e.marker_distance_rms_mm << " max "
            << e.marker_distance_max_mm << " | joint centres rms "
            << e.joint_centre_rms_mm << " over " << e.joint_centre_samples << "\n";
  // Each bone's error is the model's length minus the subject's.
  for (const auto& b : e.bones) {
    const int bone = subject.skeleton->FindBone(b.name);
    ASSERT_GE(bone, 0) << b.name;
    EXPECT_NEAR(b.truth, subject.bone_lengths_mm[bone], 1e-6) << b.name;
    EXPECT_NEAR(b.error,
                calibration.bone_lengths_mm[bone] - subject.bone_lengths_mm[bone], 1e-6)
        << b.name;
  }
  // Segments with 3 or more markers: head, torso, pelvis, forearms, feet.
  EXPECT_EQ(e.joint_centre_samples, 7);
  // The truth subject's own offsets score zero.
  nlohmann::json perfect = model;
  for (auto& m : perfect["markers"]) {
    for (const auto& t : truth["markers"]) {
      if (t["label"] == m["label"]) {
        m["distance_to_joint_mm"] = t["distance_to_joint_mm"];
        m["offset_in_segment_mm"] = t["offset_from_segment_origin_mm"];
      }
    }
  }
  const ModelEvaluation p = EvaluateModel(perfect, truth);
  EXPECT_NEAR(p.marker_distance_max_mm, 0.0, 1e-9);
  EXPECT_NEAR(p.joint_centre_rms_mm, 0.0, 1e-9);
  // The fitted joint centres against truth/joints.csv, frame by frame.
  const JointCentreTrack truth_joints = ReadTruthJointCentres(dir / "joints.csv");
  ASSERT_EQ(truth_joints.frames.size(), motion.poses.size());
  JointCentreTrack fitted;
  for (int j = 0; j < subject.skeleton->NumJoints(); ++j)
    fitted.joints.push_back(subject.skeleton->joint(j).name);
  for (size_t i = 0; i < calibration.fit_frames.size(); ++i) {
    fitted.frames.push_back(calibration.fit_frames[i]);
    const Pose pose = ComputePose(*subject.skeleton, calibration.fit_dofs[i],
                                  calibration.bone_lengths_mm);
    fitted.positions_mm.emplace_back(pose.joint_in_world_mm.begin(),
                                     pose.joint_in_world_mm.end());
  }
  const JointCentreScore joints = ScoreJointCentres(fitted, truth_joints);
  EXPECT_EQ(joints.frames, static_cast<int>(calibration.fit_frames.size()));
  EXPECT_EQ(joints.joints.size(), 15u);
  // Exact markers: every joint within a few mm (the issue asks 10).
  EXPECT_LT(joints.rms_mm, 3.0);
  EXPECT_LT(joints.worst_joint_rms_mm, 5.0);
  EXPECT_LT(e.bone_max_mm, 3.0);
  EXPECT_LT(e.marker_distance_rms_mm, 2.0);
}

TEST(ModelScoring, SegmentOriginErrorIgnoresTheFrameOrientation) {
  const std::vector<Eigen::Vector3d> truth = {
      {10.0, 40.0, -200.0}, {-30.0, 20.0, -120.0}, {0.0, -35.0, -250.0}};
  // The model's frame twisted 30 degrees about the bone, its origin shifted
  // by (3, -4, 0) mm: offsets m = R^T (t - shift).
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d shift(3.0, -4.0, 0.0);
  std::vector<Eigen::Vector3d> model;
  for (const Eigen::Vector3d& t : truth) model.push_back(r.transpose() * (t - shift));
  const std::optional<double> e = SegmentOriginError(model, truth);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(*e, 5.0, 1e-9);
  // Two markers, or collinear ones, cannot fix the frame.
  EXPECT_FALSE(
      SegmentOriginError({model[0], model[1]}, {truth[0], truth[1]}).has_value());
  EXPECT_FALSE(SegmentOriginError({{0, 0, 1}, {0, 0, 2}, {0, 0, 3}},
                                  {{0, 0, 1}, {0, 0, 2}, {0, 0, 3}})
                   .has_value());
}

TEST(ModelScoring, JointCentresAreScoredPerFrameAndJoint) {
  JointCentreTrack truth;
  truth.joints = {"a", "b"};
  truth.frames = {0, 1, 2};
  for (int f = 0; f < 3; ++f) {
    truth.positions_mm.push_back(
        {Eigen::Vector3d(f, 0.0, 0.0), Eigen::Vector3d(0.0, f, 0.0)});
  }
  JointCentreTrack model;
  model.joints = {"b", "a", "c"};  // another order, and a joint truth lacks
  model.frames = {1, 2, 7};        // frame 7 has no truth
  model.positions_mm = {
      {Eigen::Vector3d(0, 1, 3), Eigen::Vector3d(1, 0, 0), std::nullopt},
      {Eigen::Vector3d(0, 2, 0), Eigen::Vector3d(2, 4, 0), std::nullopt},
      {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0), std::nullopt}};
  const JointCentreScore s = ScoreJointCentres(model, truth);
  EXPECT_EQ(s.frames, 2);
  ASSERT_EQ(s.joints.size(), 2u);
  EXPECT_EQ(s.joints[0].name, "b");
  EXPECT_NEAR(s.joints[0].rms_mm, std::sqrt(4.5), 1e-12);
  EXPECT_NEAR(s.joints[1].rms_mm, std::sqrt(8.0), 1e-12);
  EXPECT_NEAR(s.max_mm, 4.0, 1e-12);
  EXPECT_NEAR(s.rms_mm, std::sqrt(25.0 / 4.0), 1e-12);
  EXPECT_NEAR(s.worst_joint_rms_mm, std::sqrt(8.0), 1e-12);
}

}  // namespace
}  // namespace skeltrack
