// Re-running the skeleton prediction over a gap (the studio's "fill gap by
// the skeleton prediction"), against the truth of a simulated capture and
// against a spline.

#include "core/pipeline/gap_prediction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/io/trajectory_io.h"
#include "core/pipeline/edits.h"
#include "core/simulation/motion_generator.h"
#include "core/simulation/procedural_subject.h"
#include "core/util/error.h"
#include "tests/support/exact_model.h"

namespace skeltrack {
namespace {

constexpr int kGapFrames = 40;  // 0.4 s at 100 Hz

// The procedural subject's karate at 100 Hz (its markers rigid on the default
// skeleton, 0.5 mm noise) and its exact skeleton-and-marker model (what
// calibration estimates: the bone lengths and the markers' offsets).
struct Scene {
  TrackResult truth;     // every marker in every frame
  TrackResult measured;  // the truth with noise
  CalibrationModel model;
  std::vector<Eigen::VectorXd> dofs;  // the motion's DOF per frame
};

const Scene& KarateScene() {
  static const Scene scene = [] {
    Scene out;
    const ProceduralSubject subject = MakeDefaultSubject(SubjectOptions{});
    MotionOptions karate;
    karate.frame_rate_hz = 100.0;
    karate.duration_s = 4.0;
    out.dofs = GenerateMotion(subject, MotionKind::kKarate, karate);
    const SubjectMotion motion = AnimateSubject(subject, out.dofs, 100.0);
    out.truth = TrackResultFromTrajectories(motion.markers);
    out.measured = out.truth;
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.5);
    for (int f = 0; f < out.measured.num_frames; ++f) {
      for (int l = 0; l < out.measured.NumLabels(); ++l) {
        out.measured.At(f, l).position_mm +=
            Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      }
    }
    out.model = testing_support::ExactModel(subject);
    return out;
  }();
  return scene;
}

struct Errors {
  double rms_mm = 0.0;
  double max_mm = 0.0;
};

// Errors of `filled` against `truth` for `label` over [first, last].
Errors ErrorsOf(const TrackResult& filled, const TrackResult& truth, int label, int first,
                int last) {
  Errors e;
  double sum_sq = 0.0;
  for (int f = first; f <= last; ++f) {
    const double d =
        (filled.At(f, label).position_mm - truth.At(f, label).position_mm).norm();
    sum_sq += d * d;
    e.max_mm = std::max(e.max_mm, d);
  }
  e.rms_mm = std::sqrt(sum_sq / (last - first + 1));
  return e;
}

TEST(GapPredictionTest, BeatsTheSplineOverAFastGap) {
  const Scene& scene = KarateScene();
  const TrackResult& truth = scene.truth;
  ASSERT_GT(truth.num_frames, 300);
  // The wrist or ankle gap a spline fills worst (a punch or a kick).
  int label = -1;
  int first = -1;
  double worst_spline_mm = 0.0;
  for (const char* name : {"LWRA", "RWRA", "LWRB", "RWRB", "LANK", "RANK"}) {
    const int l = truth.FindLabel(name);
    if (l < 0 || scene.model.marker_model.Find(name) < 0 ||
        !scene.model.marker_model.markers[scene.model.marker_model.Find(name)]
             .has_offset) {
      continue;
    }
    for (int f0 = 20; f0 + kGapFrames + 20 < truth.num_frames; f0 += 20) {
      TrackResult gap = scene.measured;
      ApplyEdit({EditKind::kUnlabel, name, "", f0, f0 + kGapFrames - 1}, &gap);
      ApplyEdit({EditKind::kFillGap, name, "", f0, f0 + kGapFrames - 1}, &gap);
      const Errors e = ErrorsOf(gap, truth, l, f0, f0 + kGapFrames - 1);
      if (e.rms_mm > worst_spline_mm) {
        worst_spline_mm = e.rms_mm;
        label = l;
        first = f0;
      }
    }
  }
  ASSERT_GE(label, 0);
  const int last = first + kGapFrames - 1;
  const std::string name = truth.labels[label];
  SCOPED_TRACE(name + " frames " + std::to_string(first) + ".." + std::to_string(last));
  ASSERT_GT(worst_spline_mm, 40.0) << "no gap where a spline is bad";

  // The marker deleted over the gap; the re-run prediction from the others.
  TrackResult gap = scene.measured;
  ApplyEdit({EditKind::kUnlabel, name, "", first, last}, &gap);
  const GapPrediction prediction =
      PredictGapFromSkeleton(gap, label, first, last, DefaultSkeleton(), scene.model);
  EXPECT_EQ(prediction.frames_fitted, kGapFrames);
  EXPECT_EQ(prediction.offset_frame_before, first - 1);
  EXPECT_EQ(prediction.offset_frame_after, last + 1);
  EXPECT_LT(prediction.fit_rms_mm, 2.0);
  EXPECT_NE(prediction.summary.find("re-run"), std::string::npos);
  TrackEdit fill{EditKind::kFillPredicted, name, "", first, last};
  for (const auto& p : prediction.positions_mm) {
    ASSERT_TRUE(p.has_value());
    fill.positions_mm.push_back(*p);
  }
  TrackResult predicted = gap;
  ApplyEdit(fill, &predicted);

  const Errors skeleton_errors = ErrorsOf(predicted, truth, label, first, last);
  // Stated tolerance: with the subject's model and 0.5 mm noise, the marker
  // within 5 mm RMS (10 mm at worst) of the truth over a 0.4 s gap of a fast
  // limb, tracked from frame 0 without any posture given.
  EXPECT_LT(skeleton_errors.rms_mm, 5.0);
  EXPECT_LT(skeleton_errors.max_mm, 10.0);
  // Started from a run's posture before the gap (the studio passes the run's
  // fitted DOF) instead of tracking from frame 0: the same placement.
  std::vector<Eigen::VectorXd> run_postures(truth.num_frames);
  run_postures[first - 1] = scene.dofs[first - 1];
  const GapPrediction warm = PredictGapFromSkeleton(
      gap, label, first, last, DefaultSkeleton(), scene.model, {}, &run_postures);
  ASSERT_EQ(warm.frames_fitted, kGapFrames);
  for (int i = 0; i < kGapFrames; ++i) {
    EXPECT_LT((*warm.positions_mm[i] - *prediction.positions_mm[i]).norm(), 1.0) << i;
  }
  // ... where the spline is several times off.
  EXPECT_GT(worst_spline_mm, 3.0 * skeleton_errors.rms_mm)
      << "skeleton " << skeleton_errors.rms_mm << " mm, spline " << worst_spline_mm;
}

TEST(GapPredictionTest, WarmStartsAndBadInput) {
  const Scene& scene = KarateScene();
  const TrackResult& truth = scene.truth;
  const int label = truth.FindLabel("LKNE");
  ASSERT_GE(label, 0);
  TrackResult gap = scene.measured;
  ApplyEdit({EditKind::kUnlabel, "LKNE", "", 0, 9}, &gap);
  // A gap at the start: the offset from the frame after it only.
  const GapPrediction start =
      PredictGapFromSkeleton(gap, label, 0, 9, DefaultSkeleton(), scene.model);
  EXPECT_EQ(start.offset_frame_before, -1);
  EXPECT_EQ(start.offset_frame_after, 10);
  EXPECT_EQ(start.frames_fitted, 10);
  for (int f = 0; f <= 9; ++f) {
    ASSERT_TRUE(start.positions_mm[f].has_value());
    EXPECT_LT((*start.positions_mm[f] - truth.At(f, label).position_mm).norm(), 5.0)
        << "frame " << f;
  }
  // Too few other markers: no fit, no position.
  TrackResult sparse = gap;
  for (int l = 0; l < sparse.NumLabels(); ++l) {
    if (l % 10 != 0) ApplyEdit({EditKind::kUnlabel, sparse.labels[l], "", 3, 5}, &sparse);
  }
  const GapPrediction holes =
      PredictGapFromSkeleton(sparse, label, 0, 9, DefaultSkeleton(), scene.model);
  EXPECT_FALSE(holes.positions_mm[4].has_value());
  EXPECT_TRUE(holes.positions_mm[7].has_value());
  EXPECT_EQ(holes.frames_fitted, 7);
  EXPECT_THROW(PredictGapFromSkeleton(gap, label, 5, 2, DefaultSkeleton(), scene.model),
               InputError);
  EXPECT_THROW(PredictGapFromSkeleton(gap, -1, 0, 2, DefaultSkeleton(), scene.model),
               InputError);
}

}  // namespace
}  // namespace skeltrack
