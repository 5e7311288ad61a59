#pragma once

#include <toml++/toml.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace skeltrack {

// Typed access to a parsed TOML document for the capture-format readers:
// every failure throws InputError naming the file, the line of the offending
// node (or of its table when a key is missing) and the dotted field name.
class TomlReader {
 public:
  // Reads and parses `path`; a syntax error becomes an InputError with the
  // line toml++ reports.
  explicit TomlReader(const std::filesystem::path& path);
  // Parses `text` (named `file` in errors).
  TomlReader(std::string_view text, std::string file);

  const std::string& file() const { return file_; }
  const toml::table& root() const { return root_; }

  // 1-based line of a node (0 when unknown).
  static int Line(const toml::node& node);

  // The node at `key` of `table`; throws naming `field` when it is missing.
  const toml::node& Require(const toml::table& table, std::string_view key,
                            const std::string& field) const;
  // A table; throws when `node` is not one.
  const toml::table& Table(const toml::node& node, const std::string& field) const;
  std::string String(const toml::node& node, const std::string& field) const;
  // A finite number (integer or float).
  double Number(const toml::node& node, const std::string& field) const;
  long long Integer(const toml::node& node, const std::string& field) const;
  // An array of finite numbers; `size` -1 accepts any length.
  std::vector<double> NumberArray(const toml::node& node, const std::string& field,
                                  int size = -1) const;
  // A rows x cols array of arrays of finite numbers.
  Eigen::MatrixXd Matrix(const toml::node& node, const std::string& field, int rows,
                         int cols) const;

  [[noreturn]] void Fail(const toml::node& node, const std::string& field,
                         const std::string& what) const;
  [[noreturn]] void Fail(int line, const std::string& field,
                         const std::string& what) const;

 private:
  std::string file_;
  toml::table root_;
};

// TOML text of a string (basic string with escapes) and of a key (bare when
// it can be, quoted otherwise).
std::string TomlQuote(std::string_view text);
std::string TomlKey(std::string_view key);
// A float that reads back bit-identical, always with a '.' or exponent.
// Non-finite values are the caller's error (CHECK).
std::string TomlDouble(double value);

}  // namespace skeltrack
