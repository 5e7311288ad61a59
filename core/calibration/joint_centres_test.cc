#include "core/calibration/joint_centres.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "core/calibration/procedural_subject_test_util.h"
#include "core/skeleton/forward_kinematics.h"

namespace skeltrack {
namespace {

// Every joint's centre from the markers of the procedural calibration motion,
// against the truth, frame by frame: the 13 key joints and, the torso moving
// rigidly here, lumbar and neck as functional joints too.
TEST(JointCentresTest, ProceduralSubjectCentresWithin10mm) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const testing::Subject subject = testing::MakeSubject(s, 200);
  const MarkerTrajectories t = testing::Observe(s, subject, 0.5, 0.03, 17);
  const std::vector<JointCentreEstimate> estimates =
      EstimateJointCentres(t, testing::MarkerSetOf(subject), s, JointCentreOptions{});
  ASSERT_EQ(estimates.size(), 15u);
  for (const JointCentreEstimate& e : estimates) {
    const int j = s.FindJoint(e.joint);
    double sum_sq = 0.0;
    int n = 0;
    for (int f = 0; f < t.num_frames; ++f) {
      if (!e.position_in_world[f]) continue;
      const Pose truth = ComputePose(s, subject.dofs[f], subject.bone_lengths_mm);
      sum_sq += (*e.position_in_world[f] - truth.joint_in_world_mm[j]).squaredNorm();
      ++n;
    }
    std::string parents, children;
    for (const auto& p : e.parent_markers) parents += p + " ";
    for (const auto& c : e.child_markers) children += c + " ";
    SCOPED_TRACE(fmt::format("{} {} [{}] parent [{}] child [{}] res {:.2f} cov {:.1f}",
                             e.joint, ToString(e.method), e.note, parents, children,
                             e.residual_mm, e.coverage_deg));
    ASSERT_GT(n, t.num_frames * 0.8);
    const double rms = std::sqrt(sum_sq / n);
    EXPECT_LT(rms, 10.0);
    EXPECT_NE(e.method, JointCentreMethod::kMissing);
    if (e.joint != "pelvis") {
      EXPECT_EQ(e.method, JointCentreMethod::kSphereFit);
      EXPECT_LT(e.residual_mm, 2.0);
      EXPECT_GT(e.coverage_deg, 40.0);
    }
  }
}

const JointCentreEstimate& Find(const std::vector<JointCentreEstimate>& estimates,
                                const std::string& joint) {
  for (const JointCentreEstimate& e : estimates) {
    if (e.joint == joint) return e;
  }
  ADD_FAILURE() << "no estimate of " << joint;
  return estimates.front();
}

// A wrist bar (WRA and WRB on the forearm, either side of the wrist) brackets
// its joint: below the bracketed coverage the wrist takes their midpoint, where
// a knee (one marker of the thigh at it) keeps its functional centre; the
// midpoint of a procedural subject's bar is within 10 mm of the true centre (8).
TEST(JointCentresTest, ABracketedJointTakesItsMarkersMidpointBelowItsCoverage) {
  const SkeletonDefinition& s = DefaultSkeleton();
  const testing::Subject subject = testing::MakeSubject(s, 200);
  const MarkerTrajectories t = testing::Observe(s, subject, 0.5, 0.03, 17);
  JointCentreOptions options;
  options.min_coverage_bracketed_deg = 0.0;
  const std::vector<JointCentreEstimate> functional =
      EstimateJointCentres(t, testing::MarkerSetOf(subject), s, options);
  const JointCentreEstimate& wrist = Find(functional, "l_wrist");
  const JointCentreEstimate& knee = Find(functional, "l_knee");
  ASSERT_EQ(wrist.method, JointCentreMethod::kSphereFit);
  ASSERT_EQ(knee.method, JointCentreMethod::kSphereFit);

  // Just above the wrist's coverage, and above the knee's too.
  options.min_coverage_bracketed_deg =
      std::max(wrist.coverage_deg, knee.coverage_deg) + 1.0;
  const std::vector<JointCentreEstimate> bracketed =
      EstimateJointCentres(t, testing::MarkerSetOf(subject), s, options);
  const JointCentreEstimate& midpoint = Find(bracketed, "l_wrist");
  EXPECT_EQ(midpoint.method, JointCentreMethod::kMarkerMidpoint);
  EXPECT_NE(midpoint.note.find("a joint its markers bracket"), std::string::npos)
      << midpoint.note;
  EXPECT_EQ(midpoint.child_markers, (std::vector<std::string>{"sim:LWRA", "sim:LWRB"}));
  EXPECT_EQ(Find(bracketed, "l_knee").method, JointCentreMethod::kSphereFit);
  const int j = s.FindJoint("l_wrist");
  double sum = 0.0;
  int n = 0;
  for (int f = 0; f < t.num_frames; ++f) {
    if (!midpoint.position_in_world[f]) continue;
    const Pose truth = ComputePose(s, subject.dofs[f], subject.bone_lengths_mm);
    sum += (*midpoint.position_in_world[f] - truth.joint_in_world_mm[j]).norm();
    ++n;
  }
  ASSERT_GT(n, t.num_frames / 2);
  EXPECT_LT(sum / n, 10.0);

  // The option is checked like the plain coverage bar.
  options.min_coverage_bracketed_deg = 181.0;
  EXPECT_NE(options.Check(), "");
}

}  // namespace
}  // namespace skeltrack
