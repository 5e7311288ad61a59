#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace skeltrack {

// Writes a file atomically: the content goes to a temporary file beside the
// target, is flushed and fsync'ed, then renamed over the target, so a reader
// (or a crash) never sees a half-written file. Throws InputError naming the
// path when the file cannot be written.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

// Convenience: atomically writes `content` to `path`.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

// Reads a whole file; throws InputError naming the path when it cannot.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace skeltrack
