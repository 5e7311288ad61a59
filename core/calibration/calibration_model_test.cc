#include "core/calibration/calibration_model.h"

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace skeltrack {
namespace {

CalibrationModel SmallModel(const SkeletonDefinition& s) {
  CalibrationModel model;
  model.skeleton_name = s.name();
  model.height_mm = 1750.0;
  const Eigen::VectorXd lengths = s.DefaultBoneLengths(1750.0);
  for (int b = 0; b < s.NumBones(); ++b) {
    model.bone_names.push_back(s.bones()[b].name);
    model.bone_lengths_mm.push_back(lengths(b));
  }
  MarkerSet set;
  set.markers.push_back({"LKNE", "l_knee", "l_thigh"});
  model.marker_model = MarkerModelFromMarkerSet(s, set);
  model.marker_model.markers[0].offset_in_segment_mm = Eigen::Vector3d(1.0, 55.0, -400.0);
  model.marker_model.markers[0].has_offset = true;
  model.marker_model.markers[0].distance_to_joint_mm = 55.5;
  model.marker_model.markers[0].has_distance = true;
  MarkerStatistics stats;
  stats.label = "LKNE";
  stats.distance_quantiles_mm = {50, 53, 55.5, 57, 60};
  stats.histogram_min_mm = 50;
  stats.histogram_bin_mm = 2.5;
  stats.histogram_counts = {1, 4, 9, 4};
  model.marker_statistics.push_back(stats);
  model.marker_pairs.push_back({"LKNE", "LTHI", 128.5, 2.5, 9.0, 800});
  model.joints.push_back(JointStatistics{
      "l_knee", "sphere_fit", "", 1.5, 80.0, true, 900, 2.0, {"LTHI"}, {"LSHN"}, 1.1});
  return model;
}

TEST(CalibrationModelTest, RoundTripAndMalformedInput) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const std::string text = ModelToJson(s, SmallModel(s));
  const CalibrationModel back = ModelFromJson(s, text, "MODEL.json");
  EXPECT_EQ(back.BoneLengths(s), s.DefaultBoneLengths(1750.0));
  ASSERT_EQ(back.marker_model.NumMarkers(), 1);
  EXPECT_EQ(back.marker_model.markers[0].offset_in_segment_mm,
            Eigen::Vector3d(1.0, 55.0, -400.0));
  EXPECT_EQ(back.marker_statistics[0].histogram_counts, (std::vector<int>{1, 4, 9, 4}));
  EXPECT_EQ(back.joints[0].child_markers, (std::vector<std::string>{"LSHN"}));
  EXPECT_TRUE(back.joints[0].weak_direction);
  ASSERT_EQ(back.marker_pairs.size(), 1u);
  EXPECT_EQ(back.marker_pairs[0].b, "LTHI");
  EXPECT_EQ(back.marker_pairs[0].distance_mm, 128.5);
  EXPECT_EQ(back.marker_pairs[0].spread_mm, 2.5);
  EXPECT_EQ(back.marker_pairs[0].frames, 800);
  // A model without pairs (older files) reads, with none.
  std::string no_pairs = text;
  const size_t from = no_pairs.find("\"marker_pairs\"");
  ASSERT_NE(from, std::string::npos);
  no_pairs.erase(from, no_pairs.find(']', from) + 2 - from);
  EXPECT_TRUE(ModelFromJson(s, no_pairs, "old.json").marker_pairs.empty());
  // A negative spread names the pair.
  std::string bad_pair = text;
  const size_t spread = bad_pair.find("\"spread_mm\": ");
  ASSERT_NE(spread, std::string::npos);
  bad_pair.insert(spread + std::string("\"spread_mm\": ").size(), "-");
  try {
    ModelFromJson(s, bad_pair, "pair.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "/marker_pairs/0");
  }

  // A syntax error names the line.
  try {
    ModelFromJson(s, "{\n\"format\": \"skeltrack-model\",\n  oops\n}", "bad.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.line(), 3);
  }
  // A wrong field names its JSON pointer.
  std::string negative = text;
  const size_t pos = negative.find("\"l_hip->l_knee\": ");
  ASSERT_NE(pos, std::string::npos);
  negative.insert(pos + std::string("\"l_hip->l_knee\": ").size(), "-");
  try {
    ModelFromJson(s, negative, "neg.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "/skeleton/bone_lengths_mm/l_hip->l_knee");
  }
  std::string other = text;
  other.replace(other.find(s.name()), s.name().size(), "another-skeleton");
  EXPECT_THROW(ModelFromJson(s, other, "other.json"), InputError);
  EXPECT_THROW(ModelFromJson(s, "[]", "array.json"), InputError);
  EXPECT_THROW(LoadModel("/nonexistent/MODEL.json", s), InputError);
}

}  // namespace
}  // namespace skeltrack
