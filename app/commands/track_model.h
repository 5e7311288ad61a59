#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <iosfwd>

#include "app/commands/track.h"
#include "core/pipeline/skeleton_tracker.h"

namespace skeltrack {

// `skeltrack track CAPTURE --model MODEL.json --seed SEED.csv -o OUT`: the
// skeleton-based tracker (Herda et al. 2.2.3, 2.4; core/pipeline/
// skeleton_tracker.h) with the calibrated model; writes OUT/markers.csv,
// OUT/labelled.c3d, OUT/skeleton.bvh and OUT/report.json. Called by
// RunTrack when --no-skeleton is not given; the labels are the model's
// markers (a --markerset, when given, must name the same labels).
// `progress` (may be empty) is called after each frame. Returns 0, or 130
// when `stop` ended the run (what was done is written).
int RunTrackWithModel(const TrackCommandOptions& options, std::ostream& out,
                      std::ostream& err, const std::atomic<bool>* stop,
                      const TrackProgressCallback& progress);

// Adds the skeleton-based tracker's options (visibility tests, inventory,
// fit) to the `track` command, in their own --help groups.
void AddSkeletonTrackOptions(CLI::App* sub, SkeletonTrackerOptions* options);

}  // namespace skeltrack
