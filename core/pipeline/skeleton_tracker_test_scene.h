#pragma once

// Test-only: the procedural subject calibrated on its calibration motion and
// a simulated capture of another of its motions, as plain io types (the
// simulator's headers stay out of the test's translation unit).

#include <vector>

#include "core/calibration/calibration_model.h"
#include "core/io/capture.h"
#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/io/truth.h"

namespace skeltrack::testing {

struct TrackingScene {
  CalibrationModel model;
  Capture capture;
  MarkerTrajectories truth_markers;
  TruthCentroids truth_centroids;
  std::vector<SeedMarker> seed;
};

// Calibration motion at 50 Hz (labelled truth trajectories) -> MODEL; a
// karate sequence of `duration_s` at 100 Hz seen by `num_cameras` with the
// simulator's default corruption.
TrackingScene MakeTrackingScene(int num_cameras, double duration_s);

}  // namespace skeltrack::testing
