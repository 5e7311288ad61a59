// Scores a real calibration (core/calibration) of the procedural subject's
// calibration motion against its truth/subject.json: the end-to-end use of
// EvaluateModel that `skeltrack evaluate --model` makes.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/calibration/calibration_model.h"
#include "core/calibration/calibrator.h"
#include "core/evaluation/evaluation.h"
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
  EXPECT_GT(e.joint_centre_samples, 10);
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
}

}  // namespace
}  // namespace skeltrack
