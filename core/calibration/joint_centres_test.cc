#include "core/calibration/joint_centres.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace skeltrack
