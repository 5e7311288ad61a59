#pragma once

#include <filesystem>
#include <string>

namespace skeltrack {

// The folder holding skeltrack's resources (skeleton model, marker sets,
// anthropometric tables, demo recipe). Looked up in this order:
// $SKELTRACK_RESOURCES; <executable>/../share/skeltrack (installed);
// the source tree's resources/ (development builds).
std::filesystem::path ResourceDir();

// ResourceDir() / relative; throws InputError naming the path if it is absent.
std::filesystem::path ResourcePath(const std::string& relative);

}  // namespace skeltrack
