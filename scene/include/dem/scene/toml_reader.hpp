// Checked access to a TOML table: every error names the file, the key and the line, and
// keys that nobody asked for are errors too (a misspelt key must not be ignored).
#pragma once
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <toml.hpp>
#include <vector>

#include "dem/vec3.hpp"

namespace dem::scene {

/// An error in an input file: the message already names the file, key and line.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class TableReader {
 public:
  /// `where` is the table's path, e.g. "simulation" or "wall[2]"; `file` the scene file.
  TableReader(const toml::value& table, std::string where, std::string file);

  bool has(const std::string& key) const;
  double number(const std::string& key) const;
  double number_or(const std::string& key, double fallback) const;
  std::int64_t integer(const std::string& key) const;
  std::int64_t integer_or(const std::string& key, std::int64_t fallback) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;
  Vec3 vec3(const std::string& key) const;
  Vec3 vec3_or(const std::string& key, const Vec3& fallback) const;
  std::vector<double> numbers(const std::string& key) const;  // an array of numbers
  std::vector<std::string> strings(const std::string& key) const;
  const toml::value& raw(const std::string& key) const;  // marks the key used
  /// Sub-table reader (marks the key used); throws if it is not a table.
  TableReader table(const std::string& key) const;
  /// Array of tables ([[key]]); empty if absent.
  std::vector<TableReader> tables(const std::string& key) const;

  /// Throws for any key of the table that was never read.
  void finish() const;

  /// Error at a key (or at the table when key is empty).
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  /// Checks a condition on a value read from key.
  void require(bool ok, const std::string& key, const std::string& message) const {
    if (!ok) fail(key, message);
  }
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  const toml::value& at(const std::string& key) const;
  std::string locate(const toml::value& v) const;
  const toml::value* table_;
  std::string where_, file_;
  mutable std::set<std::string> used_;
};

/// Parses a TOML file; syntax errors become InputError with the parser's location.
toml::value parse_toml_file(const std::string& path);

}  // namespace dem::scene
