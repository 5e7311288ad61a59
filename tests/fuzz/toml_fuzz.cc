// libFuzzer target: the TOML readers (markerset.toml, calibration.toml).
// Inputs with an odd first byte are appended to a valid camera table, so that
// the field checks are reached from an empty corpus too.
#include <cstdint>
#include <string>

#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_file.h"

namespace {

constexpr char kCameraPrefix[] =
    "[cam_0]\n"
    "name = \"cam_0\"\n"
    "size = [1280, 1024]\n"
    "matrix = [[1400.0, 0.0, 640.0], [0.0, 1400.0, 512.0], [0.0, 0.0, 1.0]]\n"
    "distortions = [0.0, 0.0, 0.0, 0.0, 0.0]\n"
    "rotation = [0.1, -2.3, 0.05]\n"
    "translation = [120.0, 900.0, 5200.0]\n";

constexpr char kMarkerPrefix[] =
    "[markers]\n"
    "LSHO = { joint = \"l_shoulder\" }\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  const bool prefixed = size > 0 && (data[0] & 1);
  const std::string tail = prefixed ? raw.substr(1) : raw;
  const auto calibration =
      skeltrack::WriteFuzzFile("calibration.toml", prefixed ? kCameraPrefix + tail : raw);
  try {
    skeltrack::LoadCalibration(calibration, 1.0);
  } catch (const skeltrack::InputError&) {
  }
  const auto markers =
      skeltrack::WriteFuzzFile("markerset.toml", prefixed ? kMarkerPrefix + tail : raw);
  try {
    const skeltrack::MarkerSet set = skeltrack::LoadMarkerSet(markers);
    (void)set.Find("LSHO");
  } catch (const skeltrack::InputError&) {
  }
  return 0;
}
