#pragma once

#include <filesystem>

#include "core/io/marker_trajectories.h"
#include "core/io/track_result.h"

namespace skeltrack {

// A track result as labelled trajectories (for writing C3D/TRC): rate and
// labels as they are, first_frame 0 (markers.csv counts from 0), a point valid
// unless its source is `missing`, residual_px as the residual (0 when none),
// and cameras 0..6 of TrackResult::camera_names as the C3D camera-mask bits.
MarkerTrajectories TrajectoriesFromTrackResult(const TrackResult& result);

// Labelled trajectories as a track result (for writing markers.csv): valid
// samples become `tracked` points (the file does not say how they were
// obtained), invalid ones `missing`; the residual is kept when >= 0; camera
// mask bit b becomes camera "cam_b" (camera_names cam_0 .. cam_6 when any mask
// bit is set). Frames are renumbered from 0.
TrackResult TrackResultFromTrajectories(const MarkerTrajectories& trajectories);

// Reads labelled trajectories by extension: .c3d, .trc, or .csv (markers.csv).
// Throws InputError for another extension or a malformed file.
MarkerTrajectories ReadTrajectories(const std::filesystem::path& path);
// Writes them by extension (.c3d, .trc, .csv), atomically.
void WriteTrajectories(const std::filesystem::path& path,
                       const MarkerTrajectories& trajectories);

// The lower-cased extension of a path ("trial.C3D" -> ".c3d").
std::string LowerExtension(const std::filesystem::path& path);

}  // namespace skeltrack
