#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/marker_trajectories.h"

namespace skeltrack {

// The processor (byte order and float format) a C3D file was written on;
// the value is the parameter-section byte 4 of the C3D specification
// (C3D.org, "The C3D File Format User Guide", 2008, ch. 3).
enum class C3dProcessor : uint8_t { kIntel = 84, kDec = 85, kMips = 86 };
std::string_view ToString(C3dProcessor processor);

// VAX F-floating bytes (DEC processor files) to IEEE-754 and back: the 16-bit
// halves are swapped and the exponent bias is 128 with the hidden bit at 0.1b
// (VAX Architecture Reference Manual 1.3.4). Zero exponent reads as 0.
float DecToFloat(const uint8_t* bytes);
void FloatToDec(float value, uint8_t* bytes);

// Element type of a C3D parameter (User Guide ch. 3, "parameter records").
enum class C3dType : int8_t { kChar = -1, kByte = 1, kInt16 = 2, kFloat = 4 };

// One parameter as read. `data` always holds the elements in Intel order
// (little-endian int16, IEEE-754 little-endian float), whatever the file's
// processor was, so that a rewrite (always Intel) can copy it unchanged.
struct C3dParameter {
  std::string name;  // upper case as in the file
  std::string description;
  bool locked = false;
  C3dType type = C3dType::kInt16;
  std::vector<int> dimensions;  // empty: a scalar
  std::vector<uint8_t> data;

  // Number of elements (product of the dimensions; 1 for a scalar).
  size_t NumElements() const;
  // Element i as a number (int16 signed, byte unsigned, float). Chars give 0.
  double Number(size_t i) const;
  // All elements as numbers.
  std::vector<double> Numbers() const;
  // A char parameter as strings: dimensions [length, n...] give n strings,
  // trailing blanks and NULs trimmed; dimensions [length] give one string.
  std::vector<std::string> Strings() const;

  static C3dParameter FromStrings(const std::string& name,
                                  const std::vector<std::string>& strings,
                                  const std::string& description = "");
  static C3dParameter FromString(const std::string& name, const std::string& text,
                                 const std::string& description = "");
  static C3dParameter FromInt16s(const std::string& name, const std::vector<int>& values,
                                 bool scalar, const std::string& description = "");
  static C3dParameter FromFloats(const std::string& name,
                                 const std::vector<float>& values, bool scalar,
                                 const std::string& description = "");
};

// A parameter group (POINT, ANALOG, TRIAL, FORCE_PLATFORM, a vendor's own...).
struct C3dGroup {
  int id = 0;  // positive group number
  std::string name;
  std::string description;
  bool locked = false;
  std::vector<C3dParameter> parameters;

  // Parameter by name (case-insensitive), or nullptr.
  const C3dParameter* Find(std::string_view name) const;
  // Replaces (or appends) a parameter of the same name.
  void Set(C3dParameter parameter);
  // Removes a parameter by name when present.
  void Remove(std::string_view name);
};

// A whole C3D file: the marker trajectories (mm, as every skeltrack core type),
// the parameter section as read (every group, including ones skeltrack does
// not know, so that a rewrite keeps them) and the raw analog samples.
struct C3dFile {
  MarkerTrajectories trajectories;
  std::vector<C3dGroup> groups;
  C3dProcessor processor = C3dProcessor::kIntel;  // of the file read
  bool integer_data = false;  // the file stored int16 (POINT:SCALE > 0)
  // |POINT:SCALE| converted to mm: the unit of the residual byte.
  float residual_scale_mm = 0.1f;
  std::string units = "mm";  // POINT:UNITS as found in the file
  // Analog samples per point frame (channels x samples per channel), and the
  // raw analog values (unscaled ADC counts or floats), frame-major.
  int analog_values_per_frame = 0;
  std::vector<float> analog;
  // Defects of the file that were worked around (one readable line each).
  std::vector<std::string> warnings;

  // Group by name (case-insensitive), or nullptr.
  const C3dGroup* FindGroup(std::string_view name) const;
  C3dGroup* FindGroup(std::string_view name);
  // Parameter GROUP:NAME, or nullptr.
  const C3dParameter* FindParameter(std::string_view group, std::string_view name) const;
};

// Parses a C3D file held in memory (`file` names it in errors). Handles Intel,
// DEC (VAX F-float) and MIPS (big-endian) files, integer and float data,
// POINT:LABELS/LABELS2.., DESCRIPTIONS.., UNITS (mm, cm, m -> mm), residual and
// camera-mask word, the analog block, more than 65535 frames
// (TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD, POINT:LONG_FRAMES, float FRAMES)
// and the defects of real files (DATA_START=0, zero-length descriptions,
// missing description bytes, header/parameter disagreements, broken
// parameter records), listing each in `warnings`. Throws InputError naming the
// file, the byte offset and the field for anything it cannot read.
C3dFile ParseC3d(std::string_view bytes, const std::string& file);
// Reads and parses a file.
C3dFile ReadC3dFile(const std::filesystem::path& path);

// Serialises a C3D file: Intel processor, float data, one parameter section
// with every group of `c3d.groups` (POINT, ANALOG and TRIAL frame fields
// rewritten from the trajectories; other groups kept as they are), the points
// in mm with residual and camera mask, invalid points as residual -1, and the
// analog samples when `analog` holds analog_values_per_frame per frame.
std::string SerializeC3d(const C3dFile& c3d);
// Writes SerializeC3d atomically.
void WriteC3dFile(const std::filesystem::path& path, const C3dFile& c3d);

// Convenience: the trajectories of a C3D file.
MarkerTrajectories ReadC3d(const std::filesystem::path& path);
// Convenience: a new C3D file of these trajectories (residual resolution
// chosen from the largest residual).
void WriteC3d(const std::filesystem::path& path, const MarkerTrajectories& trajectories);
// The C3dFile WriteC3d writes (no parameter groups beyond the ones derived).
C3dFile C3dFileFromTrajectories(const MarkerTrajectories& trajectories);

}  // namespace skeltrack
