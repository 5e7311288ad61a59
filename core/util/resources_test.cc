#include "core/util/resources.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include "core/util/error.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

TEST(Resources, EnvironmentOverridesAndMissingFilesAreNamed) {
  const auto dir = testing_support::TestScratchDir("resources_test");
  std::filesystem::create_directories(dir / "skeleton");
  ::setenv("SKELTRACK_RESOURCES", dir.c_str(), 1);
  EXPECT_EQ(ResourceDir(), dir);
  EXPECT_EQ(ResourcePath("skeleton"), dir / "skeleton");
  try {
    ResourcePath("nope.toml");
    FAIL() << "missing resource accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.toml"), std::string::npos);
  }
  ::unsetenv("SKELTRACK_RESOURCES");
  EXPECT_TRUE(std::filesystem::is_directory(ResourceDir()));
}

}  // namespace
}  // namespace skeltrack
