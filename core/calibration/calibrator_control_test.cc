// Calibrate's stop flag and progress (a cancel button, Ctrl-C), and the
// reviewer's per-joint verdicts (re-run with other options, reject, accept).

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <string>

#include "core/calibration/calibration_model.h"
#include "core/calibration/calibrator.h"
#include "core/calibration/joint_review.h"
#include "core/calibration/procedural_subject_test_util.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

using testing::MakeSubject;
using testing::MarkerSetOf;
using testing::Observe;
using testing::Subject;

// A short calibration motion of the procedural subject (800 frames).
struct Motion {
  Subject subject;
  MarkerTrajectories trajectories;
};
const Motion& ShortMotion() {
  static const Motion motion = [] {
    Motion m;
    m.subject = MakeSubject(DefaultSkeleton(), 100);
    m.trajectories = Observe(DefaultSkeleton(), m.subject, 0.5, 0.02, 5);
    return m;
  }();
  return motion;
}

CalibrationOptions FastOptions() {
  CalibrationOptions options;
  options.max_fit_frames = 30;
  options.global_fit.max_iterations = 10;
  return options;
}

// Progress reports per phase, and a stop flag set at a chosen report.
struct Recorder {
  std::map<std::string, int> calls;
  std::atomic<bool> stop{false};
  std::string stop_phase;
  int stop_at = -1;  // set the flag at this report's `done` of stop_phase
  CalibrationProgressCallback Callback() {
    return [this](const CalibrationProgress& p) {
      ++calls[p.phase];
      EXPECT_GE(p.done, 0);
      EXPECT_LE(p.done, p.total) << p.phase;
      if (p.phase == stop_phase && p.done >= stop_at) stop = true;
    };
  }
};

TEST(CalibratorControlTest, RunsEveryPhaseWithoutStop) {
  const Motion& m = ShortMotion();
  Recorder r;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_FALSE(result.stopped);
  EXPECT_EQ(r.calls["joint centres"], 15);
  EXPECT_GT(r.calls["per-frame fit"], 30);
  // Two offset rounds over the fit frames (some dropped as outliers later).
  EXPECT_GE(r.calls["marker offsets"], 2 * static_cast<int>(result.fit_frames.size()));
  EXPECT_EQ(r.calls["marker offsets"] % 2, 0);
  EXPECT_GT(r.calls["global fit"], 2);
  EXPECT_EQ(r.calls["statistics"], 1);
  EXPECT_EQ(result.model.bones.size(), static_cast<size_t>(DefaultSkeleton().NumBones()));
}

TEST(CalibratorControlTest, PresetStopReturnsAtOnce) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop = true;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  EXPECT_TRUE(r.calls.empty());
  EXPECT_TRUE(result.model.joints.empty());
  EXPECT_TRUE(result.fit_frames.empty());
}

TEST(CalibratorControlTest, StopDuringJointCentres) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop_phase = "joint centres";
  r.stop_at = 3;  // after the hips and the pelvis
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  EXPECT_EQ(r.calls["joint centres"], 4);  // done = 0, 1, 2, 3
  EXPECT_EQ(result.joint_centres.size(), 3u);
  EXPECT_EQ(r.calls.count("per-frame fit"), 0u);
  EXPECT_EQ(r.calls.count("global fit"), 0u);
}

TEST(CalibratorControlTest, StopDuringPerFrameFitSkipsTheRest) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop_phase = "per-frame fit";
  r.stop_at = 5;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  EXPECT_EQ(r.calls["joint centres"], 15);
  EXPECT_EQ(r.calls["per-frame fit"], 6);  // done = 0 .. 5, then the check
  EXPECT_EQ(r.calls.count("marker offsets"), 0u);
  EXPECT_EQ(r.calls.count("global fit"), 0u);
  EXPECT_EQ(r.calls.count("statistics"), 0u);
}

TEST(CalibratorControlTest, StopAbortsTheGlobalFitSolve) {
  const Motion& m = ShortMotion();
  Recorder r;
  r.stop_phase = "global fit";
  r.stop_at = 2;
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), DefaultSkeleton(), FastOptions(),
                "procedural", "markerset.toml", r.Callback(), &r.stop);
  EXPECT_TRUE(result.stopped);
  // Iterations 0, 1 and 2 reported; the callback's SOLVER_ABORT ends the solve
  // there, and the second pass never starts.
  EXPECT_EQ(r.calls["global fit"], 3);
  EXPECT_EQ(r.calls.count("statistics"), 0u);
  EXPECT_TRUE(result.model.bones.empty());
}

TEST(CalibratorControlTest, FitMotionStops) {
  const Motion& m = ShortMotion();
  const CalibrationResult calibration = Calibrate(m.trajectories, MarkerSetOf(m.subject),
                                                  DefaultSkeleton(), FastOptions(), "p");
  ASSERT_FALSE(calibration.stopped);
  std::atomic<bool> stop{true};
  const MotionFit stopped = FitMotion(m.trajectories, DefaultSkeleton(), calibration,
                                      FitterOptions{}, 50, &stop);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_TRUE(stopped.frames.empty());
  stop = false;
  const MotionFit full = FitMotion(m.trajectories, DefaultSkeleton(), calibration,
                                   FitterOptions{}, 50, &stop);
  EXPECT_FALSE(full.stopped);
  EXPECT_EQ(full.frames.size(), 16u);
}

const JointCentreEstimate& Estimate(const CalibrationResult& r, const std::string& j) {
  for (const JointCentreEstimate& e : r.joint_centres) {
    if (e.joint == j) return e;
  }
  ADD_FAILURE() << "no estimate of " << j;
  return r.joint_centres.front();
}

const JointStatistics& Stats(const CalibrationModel& m, const std::string& j) {
  for (const JointStatistics& s : m.joints) {
    if (s.joint == j) return s;
  }
  ADD_FAILURE() << "no statistics of " << j;
  return m.joints.front();
}

// Mean distance between two estimates' centres over the frames both have, mm.
double MeanDistance(const JointCentreEstimate& a, const JointCentreEstimate& b) {
  double sum = 0.0;
  int n = 0;
  for (size_t f = 0; f < a.position_in_world.size(); ++f) {
    if (a.position_in_world[f] && b.position_in_world[f]) {
      sum += (*a.position_in_world[f] - *b.position_in_world[f]).norm();
      ++n;
    }
  }
  return n > 0 ? sum / n : -1.0;
}

TEST(CalibratorControlTest, ReviewsChangeTheEstimatesAndTheModel) {
  const Motion& m = ShortMotion();
  const SkeletonDefinition& s = DefaultSkeleton();
  const CalibrationOptions base_options = FastOptions();
  const CalibrationResult base =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), s, base_options, "p");
  ASSERT_EQ(Stats(base.model, "l_knee").method, "sphere_fit");
  ASSERT_EQ(Stats(base.model, "r_elbow").method, "sphere_fit");
  ASSERT_EQ(Stats(base.model, "lumbar").method, "sphere_fit");

  CalibrationOptions reviewed = base_options;
  // l_knee re-run with a coverage bar above its coverage: the fallback (the
  // LKNE marker's midpoint, 55 mm lateral of the true centre).
  JointCentreReview knee{JointVerdict::kRerun, base_options.joint_centres};
  knee.options.min_coverage_deg = 175.0;
  reviewed.joint_reviews["l_knee"] = knee;
  // r_knee re-run with the calibration's own options: the same estimate.
  reviewed.joint_reviews["r_knee"] = {JointVerdict::kRerun, base_options.joint_centres};
  reviewed.joint_reviews["r_elbow"] = {JointVerdict::kRejected, {}};
  reviewed.joint_reviews["lumbar"] = {JointVerdict::kRejected, {}};
  reviewed.joint_reviews["l_hip"] = {JointVerdict::kAccepted, {}};
  ASSERT_EQ(reviewed.Check(), "");
  const CalibrationResult result =
      Calibrate(m.trajectories, MarkerSetOf(m.subject), s, reviewed, "p");
  ASSERT_FALSE(result.stopped);

  const JointStatistics& l_knee = Stats(result.model, "l_knee");
  EXPECT_EQ(l_knee.method, "marker_midpoint");
  EXPECT_EQ(l_knee.review, "rerun");
  EXPECT_NE(l_knee.note.find("re-run by the reviewer (min coverage 175.0 deg"),
            std::string::npos)
      << l_knee.note;
  EXPECT_NEAR(MeanDistance(Estimate(base, "l_knee"), Estimate(result, "l_knee")), 55.0,
              10.0);
  // The thigh's initial length (median hip-knee centre distance) follows the
  // knee's new centre; the global fit to the markers then settles it.
  const int thigh = s.joint(s.FindJoint("l_knee")).bone;
  EXPECT_GT(
      std::abs(result.model.bones[thigh].initial_mm - base.model.bones[thigh].initial_mm),
      1.0);
  EXPECT_NE(result.bone_lengths_mm(thigh), base.bone_lengths_mm(thigh));

  const JointStatistics& r_knee = Stats(result.model, "r_knee");
  EXPECT_EQ(r_knee.method, "sphere_fit");
  EXPECT_EQ(r_knee.review, "rerun");
  EXPECT_NEAR(r_knee.residual_mm, Stats(base.model, "r_knee").residual_mm, 1e-9);
  EXPECT_NEAR(MeanDistance(Estimate(base, "r_knee"), Estimate(result, "r_knee")), 0.0,
              1e-6);

  const JointStatistics& r_elbow = Stats(result.model, "r_elbow");
  EXPECT_EQ(r_elbow.method, "marker_midpoint");
  EXPECT_EQ(r_elbow.review, "rejected");
  EXPECT_NE(r_elbow.note.find("rejected by the reviewer"), std::string::npos);
  const JointStatistics& lumbar = Stats(result.model, "lumbar");
  EXPECT_EQ(lumbar.method, "missing");  // no fallback: the anthropometric table
  EXPECT_EQ(lumbar.review, "rejected");
  const int lumbar_bone = s.joint(s.FindJoint("lumbar")).bone;
  EXPECT_NE(result.model.bones[lumbar_bone].source, "joint_centres");
  EXPECT_EQ(base.model.bones[lumbar_bone].source, "joint_centres");

  const JointStatistics& l_hip = Stats(result.model, "l_hip");
  EXPECT_EQ(l_hip.review, "accepted");
  EXPECT_EQ(l_hip.method, "sphere_fit");
  EXPECT_NEAR(l_hip.residual_mm, Stats(base.model, "l_hip").residual_mm, 1e-9);
  EXPECT_EQ(Stats(result.model, "l_elbow").review, "");

  // MODEL.json keeps the verdicts.
  const CalibrationModel back =
      ModelFromJson(s, ModelToJson(s, result.model), "MODEL.json");
  EXPECT_EQ(Stats(back, "l_knee").review, "rerun");
  EXPECT_EQ(Stats(back, "r_elbow").review, "rejected");
  EXPECT_EQ(Stats(back, "l_elbow").review, "");
}

// A reviewer who re-runs a wrist with a coverage bar of 10 deg gets that bar,
// though the wrist's bar (WRA, WRB) would otherwise hold it to the bracketed
// joints' 60; a rejected joint passes no functional estimate at all.
TEST(JointReviewTest, TheReviewersCoverageHoldsForABracketedJoint) {
  const JointCentreOptions base;
  ASSERT_GT(base.min_coverage_bracketed_deg, 10.0);
  JointCentreReviews reviews;
  JointCentreReview wrist{JointVerdict::kRerun, base};
  wrist.options.min_coverage_deg = 10.0;
  reviews["l_wrist"] = wrist;
  reviews["r_wrist"] = {JointVerdict::kRejected, {}};
  const JointCentreOverrides overrides = JointCentreOverridesOf(reviews, base);
  EXPECT_EQ(overrides.at("l_wrist").min_coverage_deg, 10.0);
  EXPECT_EQ(overrides.at("l_wrist").min_coverage_bracketed_deg, 10.0);
  EXPECT_EQ(overrides.at("r_wrist").min_coverage_deg, 180.0);
}

TEST(JointReviewTest, JsonRoundTripAndMalformedFiles) {
  const JointCentreOptions base;
  JointCentreReviews reviews;
  JointCentreReview knee{JointVerdict::kRerun, base};
  knee.options.min_coverage_deg = 42.0;
  knee.options.rigid.max_distance_range_mm = 7.5;
  knee.options.cor.outlier_mad_factor = 0.0;
  reviews["l_knee"] = knee;
  reviews["r_hip"] = {JointVerdict::kAccepted, base};
  reviews["neck"] = {JointVerdict::kRejected, base};
  const std::string text = JointReviewsToJson(reviews, "MODEL.json").dump(2);
  const JointCentreReviews back = JointReviewsFromJson(text, "MODEL.review.json", base);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back.at("l_knee").verdict, JointVerdict::kRerun);
  EXPECT_EQ(back.at("l_knee").options.min_coverage_deg, 42.0);
  EXPECT_EQ(back.at("l_knee").options.rigid.max_distance_range_mm, 7.5);
  EXPECT_EQ(back.at("l_knee").options.cor.outlier_mad_factor, 0.0);
  EXPECT_EQ(back.at("l_knee").options.max_residual_mm, base.max_residual_mm);
  EXPECT_EQ(back.at("r_hip").verdict, JointVerdict::kAccepted);
  EXPECT_EQ(back.at("neck").verdict, JointVerdict::kRejected);

  auto error_of = [&](const std::string& bad) -> InputError {
    try {
      JointReviewsFromJson(bad, "MODEL.review.json", base);
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << "accepted: " << bad;
    return InputError("", 0, "", "");
  };
  const InputError syntax = error_of("{\n  \"joints\": [\n    {\"joint\": }\n]}");
  EXPECT_EQ(syntax.file(), "MODEL.review.json");
  EXPECT_EQ(syntax.line(), 3);
  EXPECT_EQ(error_of("{}").field(), "/joints");
  EXPECT_EQ(error_of(R"({"joints": [{"joint": "l_knee", "verdict": "maybe"}]})").field(),
            "/joints/0/verdict");
  EXPECT_EQ(error_of(R"({"joints": [{"joint": "l_toe", "verdict": "rerun"}]})").field(),
            "/joints/0/joint");
  EXPECT_EQ(error_of(R"({"joints": [{"joint": "l_knee", "verdict": "rerun",
                                     "options": {"min_coverage": 10}}]})")
                .field(),
            "/joints/0/options/min_coverage");
  EXPECT_EQ(error_of(R"({"joints": [{"joint": "l_knee", "verdict": "rerun",
                                     "options": {"min_coverage_deg": 500}}]})")
                .field(),
            "/joints/0/options");
  EXPECT_EQ(error_of(R"({"joints": [{"joint": "l_knee", "verdict": "accepted"},
                                    {"joint": "l_knee", "verdict": "rejected"}]})")
                .field(),
            "/joints/1/joint");
  EXPECT_EQ(error_of(R"({"format": "skeltrack-model", "joints": []})").field(),
            "/format");
}

}  // namespace
}  // namespace skeltrack
