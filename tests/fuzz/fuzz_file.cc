#include "tests/fuzz/fuzz_file.h"

#include <unistd.h>

#include <fstream>
#include <string>

namespace skeltrack {

std::filesystem::path WriteFuzzFile(std::string_view name, std::string_view content) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base =
        std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
    std::filesystem::path d = base / ("skeltrack_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path path = dir / std::string(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  return path;
}

}  // namespace skeltrack
