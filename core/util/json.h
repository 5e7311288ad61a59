#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace skeltrack {

// Parses JSON `text` read from `file`; a syntax error throws InputError
// naming the file and the line of the error (nlohmann's byte offset counted
// into lines) with nlohmann's message.
nlohmann::json ParseJsonText(const std::string& text, const std::string& file);

}  // namespace skeltrack
