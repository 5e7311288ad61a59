#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

namespace skeltrack {

// The readers under test take paths: the fuzz input is written to a scratch
// file of this process (in /dev/shm when there is one) and its path returned.
// `name` is the file's base name (the extension matters to some readers).
std::filesystem::path WriteFuzzFile(std::string_view name, std::string_view content);

}  // namespace skeltrack
