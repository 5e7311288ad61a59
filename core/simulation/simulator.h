#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/capture.h"
#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/io/truth.h"
#include "core/simulation/body_model.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// The corruption an optical system adds between the markers and the 2-D
// centroids it reports. Every field has a default that resembles a
// well-set-up 8-camera studio.
struct SimulatorOptions {
  // Gaussian centroid noise, standard deviation per image axis, px (>= 0).
  double centroid_noise_px = 0.25;
  // Probability that a visible marker's blob is lost in one camera and frame
  // (threshold, partial occlusion by clothing), [0, 1].
  double dropout_probability = 0.01;
  // Mean number of random ghost reflections per camera per frame (Poisson),
  // uniformly over the image.
  double random_ghosts_per_frame = 0.05;
  // Number of static ghosts: fixed 3-D reflective spots in the room, seen by
  // several cameras at once, so that they triangulate consistently.
  int static_ghosts = 3;
  // Probability that a static ghost is in a camera's view at all (fixed per
  // camera when the room is built), [0, 1].
  double static_ghost_visibility = 0.6;
  // Probability that a static ghost flickers off in one frame, [0, 1].
  double static_ghost_flicker = 0.05;
  // A shiny floor: probability that a marker within floor_reflection_height_mm
  // of the floor shows its mirror image (below the floor, where it
  // triangulates consistently) to a camera above the floor in one frame,
  // [0, 1]; 0: a matte floor. The floor is the world's plane through the
  // origin across the trial's up axis (a lab's ground plane), or the lowest
  // marker's height when markers go below it.
  double floor_reflections = 0.0;
  double floor_reflection_height_mm = 300.0;
  // The calibration written with the capture is off from the cameras that
  // made its images (a rig bumped or drifted since it was calibrated): each
  // camera turned about a random axis through its centre by a uniform angle
  // up to calibration_error_deg and moved in a random direction by up to
  // calibration_error_mm. 0: the calibration is exact. deg, mm (>= 0).
  double calibration_error_deg = 0.0;
  double calibration_error_mm = 0.0;
  // Blobs whose images come closer than this merge into one centroid at their
  // mean (truth label merged:A+B), px.
  double merge_distance_px = 2.0;
  // Probability that a marker blob splits into two centroids, [0, 1].
  double split_probability = 0.002;
  // Distance between the two halves of a split blob, px.
  double split_distance_px = 3.0;
  // A marker projecting closer than this to the image border is not seen, px.
  double image_margin_px = 2.0;
  // Hide markers behind the body's solids (other limbs, torso, head).
  bool occlusion = true;
  // Hide markers whose skin normal faces away from the camera.
  bool facing = true;
  // Largest angle between a marker's normal and the direction to the camera
  // at which it is still seen, deg.
  double max_view_angle_deg = 90.0;
  // Scale of the body solids' default radii.
  double body_radius_scale = 1.0;
  // A marker enters seed.csv when at least this many cameras see it alone
  // (not merged) in frame 0.
  int seed_min_cameras = 2;
  // Seed of every random draw; the same seed reproduces a capture exactly.
  int seed = 1;

  static const OptionRegistry<SimulatorOptions>& Registry();
  // "" when valid, else a readable message naming the first bad field.
  std::string Check() const;
};

// Counts over a simulated capture.
struct SimulationStats {
  int64_t marker_frames = 0;     // valid (frame, marker) pairs
  int64_t marker_views = 0;      // valid (frame, marker, camera) triples
  int64_t outside_image = 0;     // views projecting outside an image / behind
  int64_t hidden_by_body = 0;    // views blocked by a body solid
  int64_t facing_away = 0;       // views with the marker facing away
  int64_t dropped = 0;           // views lost to random dropout
  int64_t seen = 0;              // views that produced a (possibly merged) blob
  int64_t merged_centroids = 0;  // centroids made of two or more markers
  int64_t split_centroids = 0;   // extra centroids from split blobs
  int64_t ghost_centroids = 0;   // random + static ghosts
  int64_t centroids = 0;         // all centroids written
  // Fraction of marker-frames seen (alone) by >= 1, >= 2, >= 3 cameras.
  double seen_by_1 = 0.0;
  double seen_by_2 = 0.0;
  double seen_by_3 = 0.0;
  double mean_cameras_per_marker = 0.0;
  // Per marker (truth label order): fraction of its valid frames seen by >= 2 cameras.
  std::vector<double> marker_seen_by_2;
};

// A simulated capture with its ground truth, in memory.
struct Simulation {
  Capture capture;
  MarkerTrajectories truth_markers;  // the marker set's markers, frames 0..N-1
  TruthCentroids truth_centroids;    // rows in the capture's centroid order
  MarkerSet marker_set;              // markers in truth_markers order
  std::vector<SeedMarker> seed;      // markers seen in frame 0
  std::vector<Eigen::Vector3d> static_ghosts_in_world;  // mm
  SimulationStats stats;
};

// Cuts a trial to the markers a marker set names (matching the label after
// any "subject:" prefix) and frames [start, start + frames) (frames < 0: to
// the end). Labels become the marker set's labels, in marker-set order;
// markers of the set missing from the trial are dropped from `marker_set`
// (their labels are returned in `missing`). Throws InputError when nothing
// of the set is in the trial or the range is empty.
MarkerTrajectories SelectTrialMarkers(const MarkerTrajectories& trial,
                                      MarkerSet* marker_set, int start, int frames,
                                      std::vector<std::string>* missing = nullptr);

// Renders what `cameras` report of `markers` (labelled 3-D trajectories, mm;
// labels as in `marker_set`): per camera and frame the centroids, with body
// occlusion (solids from `joints`, or estimated from the markers when null),
// facing, image bounds, dropout, merging, splitting, noise and ghosts, as
// `options` set them. Invalid (gap) positions give no centroid. Rows of each
// (frame, camera) are sorted by image row then column, as a camera's scanline
// blob detector reports them. Throws std::invalid_argument on bad options.
Simulation Simulate(const MarkerTrajectories& markers, const MarkerSet& marker_set,
                    const std::vector<Camera>& cameras, const SimulatorOptions& options,
                    const JointStream* joints = nullptr);

// Writes a simulation as a capture directory (capture-format.md 1 and 4):
// capture.toml, calibration.toml, centroids.csv, truth/markers.csv,
// truth/centroids.csv, seed.csv and markerset.toml.
void WriteSimulation(const std::filesystem::path& dir, const Simulation& simulation);

}  // namespace skeltrack
