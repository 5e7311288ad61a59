#pragma once

// A scratch directory of the running test's own. ctest runs every GoogleTest case as
// its own process, two at a time, so tests of one file that wrote into one shared
// folder raced each other (one truncating a file the other was reading).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <string_view>

namespace skeltrack::testing_support {

inline std::filesystem::path TestScratchDir(std::string_view area) {
  std::filesystem::path dir = std::filesystem::path(SKELTRACK_TEST_TMP_DIR) / area;
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    std::replace(name.begin(), name.end(), '/', '_');  // parameterised test names
    dir /= name;
  }
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace skeltrack::testing_support
