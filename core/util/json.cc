#include "core/util/json.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/util/error.h"

namespace skeltrack {

nlohmann::json ParseJsonText(const std::string& text, const std::string& file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const size_t end = std::min<size_t>(e.byte, text.size());
    const int line =
        1 + static_cast<int>(std::count(text.begin(), text.begin() + end, '\n'));
    throw InputError(file, line, "", fmt::format("invalid JSON: {}", e.what()));
  }
}

}  // namespace skeltrack
