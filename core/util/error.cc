#include "core/util/error.h"

#include <fmt/format.h>

namespace skeltrack {

std::string FormatInputError(const std::string& file, int line, const std::string& field,
                             const std::string& what) {
  std::string out = file;
  if (line > 0) out += fmt::format(":{}", line);
  if (!out.empty()) out += ": ";
  if (!field.empty()) out += fmt::format("{}: ", field);
  out += what;
  return out;
}

InputError::InputError(const std::string& file, int line, const std::string& field,
                       const std::string& what)
    : std::runtime_error(FormatInputError(file, line, field, what)),
      file_(file),
      line_(line),
      field_(field) {}

}  // namespace skeltrack
