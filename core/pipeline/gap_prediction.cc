#include "core/pipeline/gap_prediction.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/skeleton/forward_kinematics.h"
#include "core/skeleton/marker_model.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

bool Found(MarkerSource source) {
  return source != MarkerSource::kMissing && source != MarkerSource::kPredicted;
}

bool Reliable(MarkerSource source) {
  return source == MarkerSource::kTrinocular || source == MarkerSource::kBinocular ||
         source == MarkerSource::kTracked || source == MarkerSource::kEdited;
}

}  // namespace

std::string GapPredictionOptions::Check() const {
  if (std::string e = fitter.Check(); !e.empty()) return "fitter: " + e;
  if (min_fit_markers < 1) return "min_fit_markers must be at least 1";
  if (!(unreliable_fit_weight > 0.0 && unreliable_fit_weight <= 1.0)) {
    return "unreliable_fit_weight must be in (0, 1]";
  }
  return "";
}

GapPrediction PredictGapFromSkeleton(
    const TrackResult& result, int label, int first_frame, int last_frame,
    const SkeletonDefinition& skeleton, const CalibrationModel& model,
    const GapPredictionOptions& options,
    const std::vector<Eigen::VectorXd>* warm_start_dofs) {
  CHECK_EQ(options.Check(), "");
  if (label < 0 || label >= result.NumLabels()) {
    throw InputError("", 0, "label", fmt::format("no label {}", label));
  }
  const std::string& name = result.labels[label];
  if (first_frame < 0 || last_frame < first_frame || last_frame >= result.num_frames) {
    throw InputError("", 0, "first_frame",
                     fmt::format("frames {}..{} outside the {} frames", first_frame,
                                 last_frame, result.num_frames));
  }
  const MarkerModel& markers = model.marker_model;
  const int target = markers.Find(name);
  if (target < 0 || !markers.markers[target].has_offset) {
    throw InputError("", 0, "label",
                     fmt::format("the model has no local offset for {}", name));
  }
  // Result label -> model marker.
  std::vector<int> model_of(result.NumLabels(), -1);
  for (int l = 0; l < result.NumLabels(); ++l) {
    const int k = markers.Find(result.labels[l]);
    if (k >= 0 && markers.markers[k].has_offset) model_of[l] = k;
  }
  const MarkerAttachment& attachment = markers.markers[target];
  const Eigen::VectorXd bone_lengths = model.BoneLengths(skeleton);

  SkeletonFitter fitter(skeleton, options.fitter);
  auto observations_of = [&](int f, bool with_label) {
    std::vector<MarkerObservation> out;
    for (int l = 0; l < result.NumLabels(); ++l) {
      if (model_of[l] < 0 || (l == label && !with_label)) continue;
      const LabelledPoint& p = result.At(f, l);
      if (!Found(p.source)) continue;
      out.push_back({model_of[l], p.position_mm,
                     Reliable(p.source) ? 1.0 : options.unreliable_fit_weight});
    }
    return out;
  };
  SkeletonState state{Eigen::VectorXd(), bone_lengths};
  auto warm_start = [&](int f) -> bool {
    if (warm_start_dofs == nullptr || f >= static_cast<int>(warm_start_dofs->size()))
      return false;
    const Eigen::VectorXd& d = (*warm_start_dofs)[f];
    if (d.size() != skeleton.NumDofs()) return false;
    state.dofs = d;
    return true;
  };
  // Fits frame f; a cold start goes coarse (the trunk and limbs' main joints)
  // first, then everything, as the tracker's first fit does.
  auto fit = [&](int f, bool with_label, bool cold) -> std::optional<FitSummary> {
    const std::vector<MarkerObservation> observations = observations_of(f, with_label);
    if (static_cast<int>(observations.size()) < options.min_fit_markers)
      return std::nullopt;
    if (cold && !warm_start(f)) {
      state.dofs = RootDofsFromMarkers(skeleton, markers, observations);
      SkeletonFitter coarse(skeleton, options.fitter);
      coarse.UseFewObservationActiveJoints();
      coarse.FitMarkers(markers, observations, &state);
    }
    const FitSummary summary = fitter.FitMarkers(markers, observations, &state);
    if (!summary.usable) return std::nullopt;
    return summary;
  };
  // The label's offset in its segment frame in frame f (measured there), on
  // the posture in `state`.
  auto offset_at = [&](int f) -> Eigen::Vector3d {
    const Pose pose = ComputePose(skeleton, state.dofs, bone_lengths);
    return SegmentRotation(skeleton, pose, attachment).transpose() *
           (result.At(f, label).position_mm - SegmentOrigin(skeleton, pose, attachment));
  };
  auto measured = [&](int f) {
    return f >= 0 && f < result.num_frames && Found(result.At(f, label).source);
  };

  GapPrediction out;
  out.first_frame = first_frame;
  out.last_frame = last_frame;
  // The posture before the gap: the run's, else tracked from frame 0 as the
  // skeleton tracker does (a rough start on a posture in mid-motion can
  // settle in a wrong local minimum: an arm turned over).
  std::optional<Eigen::Vector3d> before;
  bool cold = true;
  if (first_frame > 0) {
    const int b = first_frame - 1;
    if (!warm_start(b)) {
      for (int g = 0; g < b; ++g) {
        if (fit(g, true, cold)) cold = false;
      }
    } else {
      cold = false;
    }
    if (fit(b, true, cold)) {
      cold = false;
      if (measured(b)) {
        before = offset_at(b);
        out.offset_frame_before = b;
      }
    }
  }

  // Fit first: every gap frame to the other markers.
  const int n = last_frame - first_frame + 1;
  std::vector<Eigen::VectorXd> gap_dofs(n);
  double sum_sq = 0.0;
  int residuals = 0;
  for (int f = first_frame; f <= last_frame; ++f) {
    const std::optional<FitSummary> summary = fit(f, false, cold);
    if (!summary) {
      cold = true;  // the next fit cannot start from this frame's posture
      continue;
    }
    cold = false;
    gap_dofs[f - first_frame] = state.dofs;
    ++out.frames_fitted;
    sum_sq +=
        summary->rms_residual_mm * summary->rms_residual_mm * summary->num_observations;
    residuals += summary->num_observations;
  }
  // The frame after the gap, on from the last one.
  std::optional<Eigen::Vector3d> after;
  if (measured(last_frame + 1) && fit(last_frame + 1, true, cold)) {
    after = offset_at(last_frame + 1);
    out.offset_frame_after = last_frame + 1;
  }

  // Then place: the offset blended from the measured ones (Herda et al. 2.4
  // place a marker by its model; the measured offset is this subject's in
  // this trial, skin and all), else the model's.
  out.positions_mm.assign(n, std::nullopt);
  for (int i = 0; i < n; ++i) {
    if (gap_dofs[i].size() == 0) continue;
    const double t = static_cast<double>(i + 1) / (n + 1);
    Eigen::Vector3d offset = attachment.offset_in_segment_mm;
    if (before && after) {
      offset = (1.0 - t) * *before + t * *after;
    } else if (before) {
      offset = *before;
    } else if (after) {
      offset = *after;
    }
    const Pose pose = ComputePose(skeleton, gap_dofs[i], bone_lengths);
    out.positions_mm[i] = SegmentOrigin(skeleton, pose, attachment) +
                          SegmentRotation(skeleton, pose, attachment) * offset;
  }
  out.fit_rms_mm = residuals > 0 ? std::sqrt(sum_sq / residuals) : 0.0;
  std::string offsets;
  if (before && after) {
    offsets = fmt::format("offset measured in frames {} and {}", first_frame - 1,
                          last_frame + 1);
  } else if (before || after) {
    offsets = fmt::format("offset measured in frame {}",
                          before ? first_frame - 1 : last_frame + 1);
  } else {
    offsets = "the model's offset";
  }
  out.summary = fmt::format(
      "skeleton prediction re-run: fitted to the other markers in {} of {} frames (RMS "
      "{:.1f} mm), {}",
      out.frames_fitted, n, out.fit_rms_mm, offsets);
  return out;
}

}  // namespace skeltrack
