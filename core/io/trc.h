#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/marker_trajectories.h"

namespace skeltrack {

// A TRC file (OpenSim's marker-trajectory text format, as written by Motion
// Analysis' EVaRT/Cortex and read by OpenSim's TRCFileAdapter): five header
// lines (PathFileType; DataRate CameraRate NumFrames NumMarkers Units
// OrigDataRate OrigDataStartFrame OrigNumFrames keys and their values; the
// marker name row; the X1 Y1 Z1 ... row) then one tab-separated row per frame:
// Frame#, Time, X Y Z per marker. The file's axes are kept as they are (OpenSim
// files are Y-up); lengths are converted to mm.
struct TrcFile {
  MarkerTrajectories trajectories;  // mm, first_frame = the first Frame# value
  std::string units = "mm";         // Units as found in the file
  double camera_rate_hz = 0.0;
  // Defects of the file that were worked around (one readable line each).
  std::vector<std::string> warnings;
};

// Parses TRC text (`file` names it in errors). Header values may be separated
// by single tabs, doubled tabs or padded with blanks; empty data cells, "NaN"
// (OpenSim's marker-missing value) or exactly (0, 0, 0) (the zero-fill
// convention, as in C3D) make the marker invalid in that frame, and a warning
// counts the zero-filled samples. Throws InputError naming file, line and field on
// anything else (junk numbers, a negative or non-integer Frame#, missing columns, a unit
// other than mm, cm or m).
TrcFile ParseTrc(std::string_view text, const std::string& file);
// Reads and parses a file.
TrcFile ReadTrcFile(const std::filesystem::path& path);
// Convenience: the trajectories of a TRC file.
MarkerTrajectories ReadTrc(const std::filesystem::path& path);

// Serialises trajectories in OpenSim's layout, units mm, Frame# counting from
// trajectories.first_frame, Time = frame / rate; invalid samples as empty
// cells. Numbers are written in their shortest round-trip form.
std::string SerializeTrc(const MarkerTrajectories& trajectories,
                         const std::string& path_name = "skeltrack.trc");
// Writes SerializeTrc atomically.
void WriteTrc(const std::filesystem::path& path, const MarkerTrajectories& trajectories);

}  // namespace skeltrack
