#include "core/util/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/util/error.h"

namespace skeltrack {
namespace {

TEST(AtomicFile, WritesAndReplacesWithoutLeftovers) {
  const std::filesystem::path dir =
      std::filesystem::path(SKELTRACK_TEST_TMP_DIR) / "atomic_file_test";
  std::filesystem::remove_all(dir);
  const auto path = dir / "out.txt";
  WriteFileAtomically(path, "first");
  EXPECT_EQ(ReadFileToString(path), "first");
  WriteFileAtomically(path, "second");
  EXPECT_EQ(ReadFileToString(path), "second");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, FailingWriterKeepsTheOldFile) {
  const std::filesystem::path dir =
      std::filesystem::path(SKELTRACK_TEST_TMP_DIR) / "atomic_file_test2";
  std::filesystem::remove_all(dir);
  const auto path = dir / "keep.txt";
  WriteFileAtomically(path, "precious");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << "partial";
                                     throw std::runtime_error("writer died");
                                   }),
               std::runtime_error);
  EXPECT_EQ(ReadFileToString(path), "precious");
}

TEST(AtomicFile, MissingFileIsAnInputError) {
  EXPECT_THROW(ReadFileToString("/nonexistent/skeltrack/file"), InputError);
}

}  // namespace
}  // namespace skeltrack
