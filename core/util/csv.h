#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace skeltrack {

// A comma-separated table read whole, with its header, for the capture
// format's CSV files (centroids.csv, seed.csv, markers.csv, truth/*.csv).
// Every accessor that fails throws InputError naming file, line and column.
class CsvTable {
 public:
  // One data row; `line` is the 1-based line number in the file.
  struct Row {
    int line = 0;
    std::vector<std::string_view> fields;
  };

  // Parses `text` (named `file` in errors). Blank lines and lines starting
  // with '#' are skipped; a trailing '\r' is dropped. Fields are trimmed.
  static CsvTable Parse(std::string text, std::string file);
  // Reads and parses a file.
  static CsvTable Read(const std::string& path);

  const std::string& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  const std::vector<Row>& rows() const { return rows_; }

  // Index of a column; throws when a required column is missing.
  int RequireColumn(const std::string& name) const;
  // Index of a column, or nullopt.
  std::optional<int> FindColumn(const std::string& name) const;

  // Typed access to row `row`, column `col`. Empty fields, junk, NaN and
  // infinities are errors for the numeric getters.
  std::string_view Text(const Row& row, int col) const;
  double Double(const Row& row, int col) const;
  // As Double, but an empty field gives nullopt.
  std::optional<double> OptionalDouble(const Row& row, int col) const;
  long long Integer(const Row& row, int col) const;

 private:
  [[noreturn]] void Fail(const Row& row, int col, const std::string& what) const;

  std::string text_;  // owns the memory the string_views point into
  std::string file_;
  std::vector<std::string> header_;
  std::unordered_map<std::string, int> column_of_;
  std::vector<Row> rows_;
};

// Writes one CSV field, quoting it when it contains a comma or quote.
std::string CsvEscape(std::string_view field);

}  // namespace skeltrack
