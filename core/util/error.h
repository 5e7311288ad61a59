#pragma once

#include <stdexcept>
#include <string>

namespace skeltrack {

// A problem with something a user handed in (a file, an option). The message
// names the file, the line (1-based, 0 when not applicable) and the field, so
// that the CLI and the GUI can show it as is.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, int line, const std::string& field,
             const std::string& what);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_ = 0;
  std::string field_;
};

// Builds "file:line: field: what" (parts left out when empty or zero).
std::string FormatInputError(const std::string& file, int line, const std::string& field,
                             const std::string& what);

}  // namespace skeltrack
