#include "core/util/resources.h"

#include <unistd.h>

#include <cstdlib>
#include <system_error>

#include "core/util/error.h"

namespace skeltrack {
namespace {

std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

std::filesystem::path ResourceDir() {
  if (const char* env = std::getenv("SKELTRACK_RESOURCES"); env && *env) return env;
  const std::filesystem::path exe_dir = ExecutableDir();
  if (!exe_dir.empty()) {
    const auto installed = exe_dir.parent_path() / "share" / "skeltrack";
    if (std::filesystem::is_directory(installed / "skeleton")) return installed;
  }
  return SKELTRACK_RESOURCE_DIR;
}

std::filesystem::path ResourcePath(const std::string& relative) {
  const auto path = ResourceDir() / relative;
  if (!std::filesystem::exists(path)) {
    throw InputError(path.string(), 0, "",
                     "resource not found (set SKELTRACK_RESOURCES?)");
  }
  return path;
}

}  // namespace skeltrack
