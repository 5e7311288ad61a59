// libFuzzer target: the C3D reader, and the writer on whatever it accepted.
// Each input is tried twice: as a C3D file as it is, and as (offset, byte)
// patches over a valid file, so that even an empty corpus reaches the
// parameter and data code instead of stopping at the header key.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/io/c3d.h"
#include "core/util/error.h"

namespace {

using skeltrack::C3dFile;

std::string MakeSeed() {
  skeltrack::MarkerTrajectories t;
  t.labels = {"LFHD", "RFHD", "C7"};
  t.descriptions = {"head", "", "neck"};
  t.frame_rate_hz = 100.0;
  t.Resize(6);
  for (int f = 0; f < 6; ++f) {
    for (int m = 0; m < 3; ++m) {
      if (f == 2 && m == 1) continue;
      const size_t i = t.Index(f, m);
      t.valid[i] = 1;
      t.positions_mm[i] = Eigen::Vector3d(100.0 * m, 50.0 * f, 1500.0);
      t.residuals[i] = 0.5f;
      t.camera_masks[i] = 0x15;
    }
  }
  C3dFile c3d = skeltrack::C3dFileFromTrajectories(t);
  skeltrack::C3dGroup vendor;
  vendor.id = 9;
  vendor.name = "VENDOR";
  vendor.parameters.push_back(skeltrack::C3dParameter::FromStrings("NAMES", {"a", "bc"}));
  vendor.parameters.push_back(skeltrack::C3dParameter::FromInt16s("N", {1, 2, 3}, false));
  c3d.groups.push_back(vendor);
  c3d.analog_values_per_frame = 2;
  c3d.analog.assign(12, 1.5f);
  return skeltrack::SerializeC3d(c3d);
}

void Exercise(std::string_view bytes) {
  C3dFile c3d;
  try {
    c3d = skeltrack::ParseC3d(bytes, "fuzz.c3d");
  } catch (const skeltrack::InputError&) {
    return;
  }
  // Whatever was read must be writable (or cleanly refused) and read back.
  std::string written;
  try {
    written = skeltrack::SerializeC3d(c3d);
  } catch (const skeltrack::InputError&) {
    return;
  }
  const C3dFile back = skeltrack::ParseC3d(written, "rewritten.c3d");
  if (back.trajectories.NumMarkers() != c3d.trajectories.NumMarkers() ||
      back.trajectories.num_frames != c3d.trajectories.num_frames ||
      back.trajectories.valid != c3d.trajectories.valid) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Exercise(std::string_view(reinterpret_cast<const char*>(data), size));
  static const std::string seed = MakeSeed();
  std::string patched = seed;
  size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    const size_t offset =
        (static_cast<size_t>(data[i]) | (static_cast<size_t>(data[i + 1]) << 8)) %
        patched.size();
    patched[offset] = static_cast<char>(data[i + 2]);
  }
  if (i < size) patched.resize(patched.size() - (data[i] % 64) * 16);
  Exercise(patched);
  return 0;
}
