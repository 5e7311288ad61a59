#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/skeleton/marker_model.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// The calibrated skeleton-and-marker model, MODEL.json in memory (Herda et
// al. 2.1 and 3.3, with local marker offsets as Vicon VSK markers have them).
// The format is documented in core/calibration/README.md.

// Per marker: the distribution of its marker-to-joint distance over the
// fitted calibration frames, and how well the fitted model predicts it.
struct MarkerStatistics {
  std::string label;
  // Quantiles of the distance at kDistanceQuantiles, mm.
  std::vector<double> distance_quantiles_mm;
  // Histogram of the distance: counts of equal bins from histogram_min_mm.
  double histogram_min_mm = 0.0;
  double histogram_bin_mm = 1.0;
  std::vector<int> histogram_counts;
  int frames = 0;  // fitted frames the marker was seen in
  // RMS distance between the marker and its model prediction after the fit, mm.
  double fit_residual_rms_mm = 0.0;
};

// The quantile levels of MarkerStatistics::distance_quantiles_mm.
inline constexpr double kDistanceQuantiles[] = {0.05, 0.25, 0.5, 0.75, 0.95};

// Per key joint: how its centre was found and how well (Herda et al. 3.2).
struct JointStatistics {
  std::string joint;
  std::string method;         // sphere_fit, marker_midpoint, hip_midpoint, missing
  std::string note;           // why a fallback was used
  double residual_mm = 0.0;   // RMS sphere-fit residual
  double coverage_deg = 0.0;  // range of motion of the child about the centre
  bool weak_direction = false;
  int frames_used = 0;
  double parent_rigidity_mm = 0.0;
  std::vector<std::string> parent_markers;
  std::vector<std::string> child_markers;
  // RMS distance between the fitted skeleton's joint and the estimated centre, mm.
  double skeleton_fit_rms_mm = 0.0;
  // A reviewer's verdict applied by the calibration (core/calibration/
  // joint_review.h): "accepted", "rerun", "rejected", or "" when none.
  std::string review;
};

// A rigid marker set found in the motion.
struct MarkerSetStatistics {
  std::string name;  // the segment most of its markers sit on, or "set<i>"
  std::vector<std::string> markers;
  double rigidity_mm = 0.0;          // RMS std of inter-marker distances
  double max_distance_std_mm = 0.0;  // worst pair
};

// A pair of markers that kept its distance over the calibration motion (robust
// range within RigidClusterOptions::max_distance_range_mm), on one segment or
// not: the tracker's pair swap check (MarkerInventory::ResolvePairSwaps).
struct MarkerPairStatistics {
  std::string a, b;          // labels
  double distance_mm = 0.0;  // mean distance
  double spread_mm = 0.0;    // its standard deviation
  double range_mm = 0.0;     // 97.5th minus 2.5th percentile
  int frames = 0;            // frames both were seen in
};

// Per bone: the fitted length against the anthropometric prior.
struct BoneStatistics {
  std::string name;         // "<parent>-><child>"
  double fitted_mm = 0.0;   // the model's length
  double initial_mm = 0.0;  // median joint-centre distance (or the prior)
  double prior_mm = 0.0;    // anthropometric length for the subject's height
  std::string source;       // "joint_centres", "anthropometry"
};

// The whole model.
struct CalibrationModel {
  int version = 1;
  std::string skeleton_name;  // SkeletonDefinition::name()
  double height_mm = 0.0;     // height the anthropometric priors were scaled to
  std::vector<std::string> bone_names;
  std::vector<double> bone_lengths_mm;  // same order as bone_names
  // The marker model (core/skeleton/marker_model.h), indices into the skeleton.
  MarkerModel marker_model;
  std::vector<MarkerStatistics> marker_statistics;  // same order as marker_model
  std::vector<JointStatistics> joints;
  std::vector<MarkerSetStatistics> marker_sets;
  std::vector<MarkerPairStatistics> marker_pairs;
  std::vector<BoneStatistics> bones;
  // Where the model came from and how well it fits.
  std::string source;     // input file or capture
  int source_frames = 0;  // frames of the calibration motion
  int fitted_frames = 0;  // frames used in the global fit
  double frame_rate_hz = 0.0;
  double marker_rms_mm = 0.0;     // RMS marker residual of the fitted skeleton
  double marker_median_mm = 0.0;  // median of the per-observation residuals
  double marker_p95_mm = 0.0;     // 95th percentile
  std::vector<std::string> unattached_markers;  // labels the calibration could not use

  // Index of a bone by name, or -1.
  int FindBone(const std::string& name) const;
  // The bone lengths in `skeleton`'s bone order, mm; throws InputError (naming
  // the bone) when one is missing.
  Eigen::VectorXd BoneLengths(const SkeletonDefinition& skeleton) const;
};

// The model as JSON text (2-space indented); `skeleton` names joints and
// segments of the marker model.
std::string ModelToJson(const SkeletonDefinition& skeleton,
                        const CalibrationModel& model);
// Parses JSON text; `file` names it in errors. Throws InputError naming the
// file, line (for syntax errors) and field (a JSON pointer) on malformed input,
// and when the model was made for another skeleton definition.
CalibrationModel ModelFromJson(const SkeletonDefinition& skeleton,
                               const std::string& text, const std::string& file);
// Writes MODEL.json atomically (core/util/atomic_file.h).
void SaveModel(const std::filesystem::path& path, const SkeletonDefinition& skeleton,
               const CalibrationModel& model);
// Reads MODEL.json; throws InputError on a missing or malformed file.
CalibrationModel LoadModel(const std::filesystem::path& path,
                           const SkeletonDefinition& skeleton = DefaultSkeleton());

}  // namespace skeltrack
