// The marker-set templates in resources/markersets against the real trials
// they describe (../shared/data): every label present, and every marker on
// the side and at the height its joint says.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "core/io/c3d.h"
#include "core/io/markerset.h"
#include "core/skeleton/marker_model.h"
#include "core/util/resources.h"

namespace skeltrack {
namespace {

struct Template {
  const char* file;
  const char* trial;  // under SKELTRACK_SHARED_DATA_DIR
  int num_markers;
  int num_in_trial;  // how many of the template's labels the trial has
  const char* left_pelvis;
  const char* right_pelvis;
};

const Template kTemplates[] = {
    {"cmu41.toml", "mocaprecovery_numediart/135_02.c3d", 41, 41, "LFWT", "RFWT"},
    {"plugin_gait.toml", "btkdata/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d", 39, 35,
     "LASI", "RASI"},
    {"optitrack36.toml", "btkdata/C3DSamples/others/mocap36.c3d", 36, 36, "Skeleton_Hip1",
     "Skeleton_Hip2"},
};

class MarkerSetTemplateTest : public ::testing::TestWithParam<Template> {};

TEST_P(MarkerSetTemplateTest, ResolvesAgainstTheDefaultSkeleton) {
  const Template& t = GetParam();
  const MarkerSet set = LoadMarkerSet(ResourceDir() / "markersets" / t.file);
  EXPECT_EQ(set.NumMarkers(), t.num_markers);
  const MarkerModel model = MarkerModelFromMarkerSet(DefaultSkeleton(), set, t.file);
  EXPECT_EQ(model.NumMarkers(), t.num_markers);
  for (const MarkerDefinition& m : set.markers)
    EXPECT_FALSE(m.segment.empty()) << m.label;
}

TEST_P(MarkerSetTemplateTest, MatchesTheRealTrial) {
  const Template& t = GetParam();
  const std::filesystem::path trial_path =
      std::filesystem::path(SKELTRACK_SHARED_DATA_DIR) / t.trial;
  if (!std::filesystem::exists(trial_path))
    GTEST_SKIP() << "no shared data: " << trial_path;
  const SkeletonDefinition& s = DefaultSkeleton();
  const MarkerSet set = LoadMarkerSet(ResourceDir() / "markersets" / t.file);
  const MarkerModel model = MarkerModelFromMarkerSet(s, set, t.file);
  const MarkerTrajectories trial = ReadC3d(trial_path);
  // Index of each template marker in the trial.
  std::vector<int> column(model.NumMarkers(), -1);
  int found = 0;
  for (int m = 0; m < model.NumMarkers(); ++m) {
    column[m] = trial.Find(model.markers[m].label);
    if (column[m] >= 0) ++found;
  }
  EXPECT_EQ(found, t.num_in_trial);
  // The first frame where every present marker is valid.
  int frame = -1;
  for (int f = 0; f < trial.num_frames && frame < 0; ++f) {
    bool all = true;
    for (int m = 0; m < model.NumMarkers(); ++m) {
      if (column[m] >= 0 && !trial.Valid(f, column[m])) all = false;
    }
    if (all) frame = f;
  }
  ASSERT_GE(frame, 0);
  // Mean lateral offset (along right -> left pelvis marker) over the trial,
  // and mean height (Z up in all three trials), of each marker.
  const int left_column = trial.Find(t.left_pelvis);
  const int right_column = trial.Find(t.right_pelvis);
  std::vector<double> lateral(model.NumMarkers(), 0.0);
  std::vector<int> samples(model.NumMarkers(), 0);
  for (int f = 0; f < trial.num_frames; ++f) {
    if (!trial.Valid(f, left_column) || !trial.Valid(f, right_column)) continue;
    const Eigen::Vector3d l = trial.Position(f, left_column);
    const Eigen::Vector3d r = trial.Position(f, right_column);
    const Eigen::Vector3d centre = 0.5 * (l + r);
    const Eigen::Vector3d left = (l - r).normalized();
    for (int m = 0; m < model.NumMarkers(); ++m) {
      if (column[m] < 0 || !trial.Valid(f, column[m])) continue;
      lateral[m] += (trial.Position(f, column[m]) - centre).dot(left);
      ++samples[m];
    }
  }
  std::map<std::string, std::pair<double, int>> height;
  for (int m = 0; m < model.NumMarkers(); ++m) {
    if (column[m] < 0) continue;
    ASSERT_GT(samples[m], 0) << model.markers[m].label;
    const double mean_lateral = lateral[m] / samples[m];
    const std::string& joint = s.joint(model.markers[m].joint).name;
    if (joint.rfind("l_", 0) == 0) {
      EXPECT_GT(mean_lateral, 20.0) << model.markers[m].label;
    }
    if (joint.rfind("r_", 0) == 0) {
      EXPECT_LT(mean_lateral, -20.0) << model.markers[m].label;
    }
    height[joint].first += trial.Position(frame, column[m]).z();
    height[joint].second += 1;
  }
  auto mean_height = [&](const std::string& joint) {
    return height.at(joint).first / height.at(joint).second;
  };
  for (const char* side : {"l_", "r_"}) {
    const std::string p(side);
    EXPECT_LT(mean_height(p + "ankle"), mean_height(p + "knee")) << t.file;
    EXPECT_LT(mean_height(p + "knee"), mean_height(p + "hip")) << t.file;
    EXPECT_LT(mean_height(p + "hip"), mean_height(p + "shoulder")) << t.file;
  }
  EXPECT_LT(mean_height("lumbar"), mean_height("neck")) << t.file;
}

INSTANTIATE_TEST_SUITE_P(Templates, MarkerSetTemplateTest,
                         ::testing::ValuesIn(kTemplates),
                         [](const ::testing::TestParamInfo<Template>& info) {
                           std::string name = info.param.file;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace skeltrack
