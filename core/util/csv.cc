#include "core/util/csv.h"

#include <charconv>
#include <cmath>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(Trim(line.substr(start)));
      return out;
    }
    out.push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

}  // namespace

CsvTable CsvTable::Parse(std::string text, std::string file) {
  CsvTable table;
  table.text_ = std::move(text);
  table.file_ = std::move(file);
  std::string_view all(table.text_);
  int line_number = 0;
  bool have_header = false;
  size_t pos = 0;
  while (pos <= all.size()) {
    size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    std::string_view line = Trim(all.substr(pos, end - pos));
    ++line_number;
    pos = end + 1;
    if (line.empty() || line.front() == '#') {
      if (end == all.size()) break;
      continue;
    }
    if (!have_header) {
      for (std::string_view name : SplitFields(line)) {
        const std::string key(name);
        if (table.column_of_.count(key)) {
          throw InputError(table.file_, line_number, key,
                           "column appears twice in header");
        }
        table.column_of_[key] = static_cast<int>(table.header_.size());
        table.header_.push_back(key);
      }
      have_header = true;
    } else {
      table.rows_.push_back(Row{line_number, SplitFields(line)});
    }
    if (end == all.size()) break;
  }
  if (!have_header) throw InputError(table.file_, 0, "", "empty file: no CSV header");
  return table;
}

CsvTable CsvTable::Read(const std::string& path) {
  return Parse(ReadFileToString(path), path);
}

int CsvTable::RequireColumn(const std::string& name) const {
  auto it = column_of_.find(name);
  if (it == column_of_.end()) {
    throw InputError(file_, 1, name, "required column is missing from the header");
  }
  return it->second;
}

std::optional<int> CsvTable::FindColumn(const std::string& name) const {
  auto it = column_of_.find(name);
  if (it == column_of_.end()) return std::nullopt;
  return it->second;
}

void CsvTable::Fail(const Row& row, int col, const std::string& what) const {
  const std::string field =
      col >= 0 && col < static_cast<int>(header_.size()) ? header_[col] : "";
  throw InputError(file_, row.line, field, what);
}

std::string_view CsvTable::Text(const Row& row, int col) const {
  if (col < 0 || col >= static_cast<int>(row.fields.size())) {
    Fail(row, col,
         "missing field (row has " + std::to_string(row.fields.size()) + " fields)");
  }
  return row.fields[col];
}

double CsvTable::Double(const Row& row, int col) const {
  std::optional<double> v = OptionalDouble(row, col);
  if (!v) Fail(row, col, "empty field, a number is required");
  return *v;
}

std::optional<double> CsvTable::OptionalDouble(const Row& row, int col) const {
  std::string_view s = Text(row, col);
  if (s.empty()) return std::nullopt;
  double value = 0.0;
  const char* first = s.data();
  if (*first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size()) {
    Fail(row, col, "not a number: '" + std::string(s) + "'");
  }
  if (!std::isfinite(value))
    Fail(row, col, "not a finite number: '" + std::string(s) + "'");
  return value;
}

long long CsvTable::Integer(const Row& row, int col) const {
  std::string_view s = Text(row, col);
  if (s.empty()) Fail(row, col, "empty field, an integer is required");
  long long value = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size()) {
    Fail(row, col, "not an integer: '" + std::string(s) + "'");
  }
  return value;
}

std::string CsvEscape(std::string_view field) {
  if (field.find_first_of(",\"\n") == std::string_view::npos) return std::string(field);
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace skeltrack
