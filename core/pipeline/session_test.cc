#include "core/pipeline/session.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::path(SKELTRACK_TEST_TMP_DIR) / "session_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(SessionTest, RoundTripWithRelativePaths) {
  const fs::path dir = TempDir("round_trip");
  Session session;
  session.capture_dir = dir / "capture";
  session.result_dir = dir / "capture" / "out";
  session.model = "/elsewhere/MODEL.json";
  session.frame = 42;
  session.edits = {{EditKind::kSwap, "LKNE", "RKNE", 10, -1},
                   {EditKind::kFillGap, "LANK", "", 3, 9}};
  SaveSession(dir / "review", session);
  const std::string text = ReadFileToString(dir / "review" / "session.json");
  // Below or beside the session: stored relative.
  EXPECT_NE(text.find("\"../capture\""), std::string::npos) << text;
  EXPECT_NE(text.find("/elsewhere/MODEL.json"), std::string::npos);
  const Session loaded = LoadSession(dir / "review");
  EXPECT_EQ(loaded.capture_dir, (dir / "capture").lexically_normal());
  EXPECT_EQ(loaded.result_dir, (dir / "capture" / "out").lexically_normal());
  EXPECT_EQ(loaded.model, fs::path("/elsewhere/MODEL.json"));
  EXPECT_TRUE(loaded.marker_set.empty());
  EXPECT_EQ(loaded.frame, 42);
  EXPECT_EQ(loaded.edits, session.edits);
}

TEST(SessionTest, SaveIsAtomicAndLeavesNoTemporaryFiles) {
  const fs::path dir = TempDir("atomic");
  Session session;
  session.capture_dir = dir / "c";
  for (int i = 0; i < 20; ++i) {
    session.edits.push_back({EditKind::kConfirm, "L" + std::to_string(i), "", i, i});
    SaveSession(dir / "s.json", session);
    EXPECT_EQ(LoadSession(dir / "s.json").edits.size(), session.edits.size());
  }
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "s.json");
  }
  EXPECT_EQ(files, 1);
}

TEST(SessionTest, MalformedSessionsNameTheField) {
  const fs::path dir = TempDir("bad");
  auto expect_field = [&](const std::string& json, const std::string& field) {
    WriteFileAtomically(dir / "s.json", json);
    try {
      LoadSession(dir / "s.json");
      ADD_FAILURE() << "expected InputError for " << json;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << json;
      EXPECT_EQ(e.file(), (dir / "s.json").string());
    }
  };
  expect_field("{\"format\": \"other\"}", "format");
  expect_field("{\"format\": \"skeltrack-session\", \"version\": 2}", "version");
  expect_field("{\"format\": \"skeltrack-session\", \"version\": 1}", "capture");
  expect_field(
      "{\"format\": \"skeltrack-session\", \"version\": 1, \"capture\": \"c\","
      " \"edits\": [{\"kind\": \"swap\", \"label\": \"A\"}]}",
      "edits[0].other_label");
  expect_field("[1, 2", "");
  EXPECT_THROW(LoadSession(dir / "absent.json"), InputError);
}

}  // namespace
}  // namespace skeltrack
