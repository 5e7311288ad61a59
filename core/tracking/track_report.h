#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/reconstruction/camera_refinement.h"

namespace skeltrack {

// Statistics of a track run, written to report.json (capture-format.md 3):
// per-frame counts of every step of the loop (the paper's Fig. 11), the
// seeds that found nothing, markers lost, timings and the settings used.
struct TrackReport {
  std::string mode;                     // "no-skeleton" for the baseline
  std::vector<std::string> step_names;  // in loop order
  // counts[f][s]: what step s reported in frame f.
  std::vector<std::vector<int>> counts;
  std::vector<double> step_seconds;          // total wall time per step, s
  std::vector<int> centroids;                // per frame: centroids in all cameras
  std::vector<int> points;                   // per frame: 3-D points after reconstruction
  std::vector<int> identified;               // per frame: labels with a position
  std::vector<int> flagged;                  // per frame: labels flagged
  std::vector<std::string> seeds_not_found;  // seed labels with no point near
  std::vector<std::string> labels_not_seeded;  // marker-set labels absent from the seed
  std::vector<std::pair<std::string, int>> lost;  // label, frame it was lost for good
  // A shiny floor found by its mirror images (FloorLearner): the frame and
  // its height along the world's up axis; floor_frame -1 when none.
  int floor_frame = -1;
  double floor_height_mm = 0.0;
  // Per camera, how far its images of the labelled points of three or more
  // cameras lie from where those points project (sampled frames): a camera
  // whose calibration moved stands out from the rig (SummariseCameraResiduals).
  struct CameraResidual {
    std::string camera;
    int samples = 0;
    double median_px = 0.0;
    double p90_px = 0.0;
    bool suspect = false;
  };
  std::vector<CameraResidual> camera_residuals;
  // What refining the cameras' poses before tracking found (set by the
  // caller of RefineCaptureCameras; `looked` false when not run).
  CameraRefinement camera_refinement;
  std::vector<std::string> camera_names;  // the capture's, for the refinement
  std::vector<std::pair<std::string, std::string>> settings;  // option name, value
  int num_frames = 0;                                         // frames of the trial
  int frames_processed = 0;  // frames done (fewer when stopped)
  bool stopped = false;      // the stop flag ended the run early
  double total_seconds = 0.0;

  // Index of a step by name, or -1.
  int StepIndex(const std::string& name) const;
  // Sum of a step's counts over all frames (0 for an unknown step).
  long long Total(const std::string& name) const;
};

// Per camera (names and residual samples in px, parallel), the median and
// 90th percentile; a camera is suspect when it has at least 50 samples and
// its median is over twice the median of the cameras' medians and over
// 0.5 px (a rig calibrated well reprojects within a few tenths of a pixel;
// a camera bumped after calibration by a tenth of a degree lies 1-3 px off).
// `samples` is reordered.
std::vector<TrackReport::CameraResidual> SummariseCameraResiduals(
    const std::vector<std::string>& names, std::vector<std::vector<float>>* samples);

// A note per suspect camera for the user (none when the rig agrees).
std::vector<std::string> SuspectCameraNotes(const TrackReport& report);

// Writes report.json (atomically).
void WriteTrackReportJson(const std::filesystem::path& path, const TrackReport& report);

}  // namespace skeltrack
