#pragma once

// The truth trajectories as a track result: every known position, labelled
// and trinocular. What a perfect tracker would write; tests score it or feed
// it where a track output is expected.

#include <algorithm>

#include "core/io/marker_trajectories.h"
#include "core/io/track_result.h"

namespace skeltrack::testing_support {

// `frames` < 0: as many frames as the truth; more frames leave the rest missing.
inline TrackResult TruthAsResult(const MarkerTrajectories& truth, int frames = -1) {
  TrackResult result;
  result.labels = truth.labels;
  result.Resize(frames < 0 ? truth.num_frames : frames);
  for (int f = 0; f < std::min(truth.num_frames, result.num_frames); ++f) {
    for (int m = 0; m < truth.NumMarkers(); ++m) {
      if (!truth.Valid(f, m)) continue;
      result.At(f, m).position_mm = truth.Position(f, m);
      result.At(f, m).source = MarkerSource::kTrinocular;
    }
  }
  return result;
}

}  // namespace skeltrack::testing_support
