// libFuzzer target: CsvTable and the markers.csv and seed.csv readers. Inputs
// with an odd first byte get the markers.csv header in front, so that the row
// code is reached from an empty corpus too.
#include <cstdint>
#include <string>

#include "core/io/markerset.h"
#include "core/io/track_result.h"
#include "core/util/csv.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  if (size > 0 && (data[0] & 1)) {
    text = "frame,label,x,y,z,source,residual,cameras\n" + text.substr(1);
  }
  try {
    const skeltrack::CsvTable table = skeltrack::CsvTable::Parse(text, "fuzz.csv");
    for (const skeltrack::CsvTable::Row& row : table.rows()) {
      for (int c = 0; c < static_cast<int>(table.header().size()); ++c) {
        try {
          table.OptionalDouble(row, c);
        } catch (const skeltrack::InputError&) {
        }
        try {
          table.Integer(row, c);
        } catch (const skeltrack::InputError&) {
        }
      }
    }
  } catch (const skeltrack::InputError&) {
  }
  const auto path = skeltrack::WriteFuzzFile("markers.csv", text);
  try {
    const skeltrack::TrackResult result = skeltrack::ReadMarkersCsv(path);
    (void)result.FindLabel("LSHO");
  } catch (const skeltrack::InputError&) {
  }
  try {
    skeltrack::LoadSeed(path, 1000.0);
  } catch (const skeltrack::InputError&) {
  }
  return 0;
}
