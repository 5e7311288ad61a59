#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace skeltrack {

// One marker of a marker set: the joint it is attached to and, optionally,
// the segment it sits on (capture-format.md section 2).
struct MarkerDefinition {
  std::string label;
  std::string joint;
  std::string segment;  // empty when not given
};

// markerset.toml in memory, markers in file order.
struct MarkerSet {
  std::vector<MarkerDefinition> markers;

  int NumMarkers() const { return static_cast<int>(markers.size()); }
  // Index by label, or -1. A subject prefix ("male:LFHD") is ignored.
  int Find(const std::string& label) const;
};

// Strips a subject prefix: "male:LFHD" -> "LFHD".
std::string StripSubjectPrefix(const std::string& label);

MarkerSet LoadMarkerSet(const std::filesystem::path& path);
void WriteMarkerSet(const std::filesystem::path& path, const MarkerSet& set);

// seed.csv: approximate first-frame positions of labelled markers, mm.
struct SeedMarker {
  std::string label;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
};
std::vector<SeedMarker> LoadSeed(const std::filesystem::path& path,
                                 double mm_per_unit = 1.0);
// seed.csv beside a capture whose files are in `capture_mm_per_unit` mm
// (Capture::mm_per_unit): read in that unit, unless the seeded markers then
// span less than 50 mm or more than 50 m (no body does), and in the other
// unit (mm for a capture in m, m for one in mm) a body's size; `note`, when
// given, gets a line saying so ("" otherwise).
std::vector<SeedMarker> LoadSeedForCapture(const std::filesystem::path& path,
                                           double capture_mm_per_unit,
                                           std::string* note = nullptr);
void WriteSeed(const std::filesystem::path& path, const std::vector<SeedMarker>& seed);

}  // namespace skeltrack
