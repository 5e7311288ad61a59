#include "core/io/toml_reader.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <cmath>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

const char* TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time:
      return "a date/time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

toml::table ParseOrThrow(std::string_view text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& error) {
    throw InputError(file, static_cast<int>(error.source().begin.line), "",
                     fmt::format("TOML syntax error: {}", error.description()));
  }
}

}  // namespace

TomlReader::TomlReader(const std::filesystem::path& path)
    : TomlReader(ReadFileToString(path), path.string()) {}

TomlReader::TomlReader(std::string_view text, std::string file)
    : file_(std::move(file)), root_(ParseOrThrow(text, file_)) {}

int TomlReader::Line(const toml::node& node) {
  return static_cast<int>(node.source().begin.line);
}

void TomlReader::Fail(const toml::node& node, const std::string& field,
                      const std::string& what) const {
  Fail(Line(node), field, what);
}

void TomlReader::Fail(int line, const std::string& field, const std::string& what) const {
  throw InputError(file_, line, field, what);
}

const toml::node& TomlReader::Require(const toml::table& table, std::string_view key,
                                      const std::string& field) const {
  const toml::node* node = table.get(key);
  if (node == nullptr) Fail(table, field, "required key is missing");
  return *node;
}

const toml::table& TomlReader::Table(const toml::node& node,
                                     const std::string& field) const {
  const toml::table* table = node.as_table();
  if (table == nullptr) {
    Fail(node, field, fmt::format("expected a table, found {}", TypeName(node)));
  }
  return *table;
}

std::string TomlReader::String(const toml::node& node, const std::string& field) const {
  const toml::value<std::string>* value = node.as_string();
  if (value == nullptr) {
    Fail(node, field, fmt::format("expected a string, found {}", TypeName(node)));
  }
  return value->get();
}

double TomlReader::Number(const toml::node& node, const std::string& field) const {
  double number = 0.0;
  if (const auto* integer = node.as_integer()) {
    number = static_cast<double>(integer->get());
  } else if (const auto* floating = node.as_floating_point()) {
    number = floating->get();
  } else {
    Fail(node, field, fmt::format("expected a number, found {}", TypeName(node)));
  }
  if (!std::isfinite(number)) Fail(node, field, "number is not finite (nan or inf)");
  return number;
}

long long TomlReader::Integer(const toml::node& node, const std::string& field) const {
  const auto* integer = node.as_integer();
  if (integer == nullptr) {
    Fail(node, field, fmt::format("expected an integer, found {}", TypeName(node)));
  }
  return integer->get();
}

std::vector<double> TomlReader::NumberArray(const toml::node& node,
                                            const std::string& field, int size) const {
  const toml::array* array = node.as_array();
  if (array == nullptr) {
    Fail(node, field,
         fmt::format("expected an array of numbers, found {}", TypeName(node)));
  }
  if (size >= 0 && static_cast<int>(array->size()) != size) {
    Fail(node, field,
         fmt::format("expected {} numbers, found {}", size,
                     static_cast<int>(array->size())));
  }
  std::vector<double> numbers;
  numbers.reserve(array->size());
  for (size_t i = 0; i < array->size(); ++i) {
    numbers.push_back(Number(*array->get(i), fmt::format("{}[{}]", field, i)));
  }
  return numbers;
}

Eigen::MatrixXd TomlReader::Matrix(const toml::node& node, const std::string& field,
                                   int rows, int cols) const {
  const toml::array* array = node.as_array();
  if (array == nullptr || static_cast<int>(array->size()) != rows) {
    Fail(
        node, field,
        fmt::format("expected a {}x{} matrix (an array of {} arrays)", rows, cols, rows));
  }
  Eigen::MatrixXd matrix(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const std::vector<double> row = NumberArray(*array->get(static_cast<size_t>(r)),
                                                fmt::format("{}[{}]", field, r), cols);
    for (int c = 0; c < cols; ++c) matrix(r, c) = row[static_cast<size_t>(c)];
  }
  return matrix;
}

std::string TomlQuote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          out += fmt::format("\\u{:04X}",
                             static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

std::string TomlKey(std::string_view key) {
  bool bare = !key.empty();
  for (const char c : key) {
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
          c == '_' || c == '-')) {
      bare = false;
    }
  }
  return bare ? std::string(key) : TomlQuote(key);
}

std::string TomlDouble(double value) {
  CHECK(std::isfinite(value)) << "TOML writer given a non-finite number";
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

}  // namespace skeltrack
