#include "ui/studio_paths.h"

#include <cstdlib>
#include <system_error>
#include <vector>

namespace skeltrack::ui {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> DemoRoots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("SKELTRACK_DEMO_DIR");
      env != nullptr && *env != '\0') {
    roots.emplace_back(env);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    roots.push_back(exe.parent_path().parent_path() / "demo");
    roots.push_back(exe.parent_path().parent_path() / "share" / "skeltrack" / "demo");
  }
  roots.emplace_back(SKELTRACK_BUILD_DEMO_DIR);
  return roots;
}

}  // namespace

fs::path DemoCaptureDir(const std::string& name) {
  for (const fs::path& root : DemoRoots()) {
    std::error_code ec;
    if (fs::is_regular_file(root / name / "capture.toml", ec)) return root / name;
  }
  return {};
}

std::string DemoSearchPathsText() {
  std::string text;
  for (const fs::path& root : DemoRoots()) {
    if (!text.empty()) text += ", ";
    text += root.string();
  }
  return text;
}

}  // namespace skeltrack::ui
