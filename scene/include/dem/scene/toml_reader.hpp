// Checked access to a TOML table: every error names the file, the key and the line, and
// keys that nobody asked for are errors too (a misspelt key must not be ignored).
// The parser is toml++ (Debian libtomlplusplus-dev); only toml_reader.cpp includes it.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/vec3.hpp"

namespace toml {
inline namespace v3 {  // toml++ 3.x; toml_reader.cpp asserts the version
class node;
class table;
class array;
}  // namespace v3
}  // namespace toml

namespace dem::scene {

/// An error in an input file: the message already names the file, key and line.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class TableReader {
 public:
  bool has(const std::string& key) const;
  double number(const std::string& key) const;
  double number_or(const std::string& key, double fallback) const;
  std::int64_t integer(const std::string& key) const;
  std::int64_t integer_or(const std::string& key, std::int64_t fallback) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;
  /// The string at key (fallback when absent), which must be one of `options`; the error
  /// lists them and what the file has.
  std::string choice_or(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& options) const;
  /// The string at key if there is one, without marking the key read (for a first pass).
  std::optional<std::string> peek_string(const std::string& key) const;
  Vec3 vec3(const std::string& key) const;
  Vec3 vec3_or(const std::string& key, const Vec3& fallback) const;
  std::vector<double> numbers(const std::string& key) const;  // an array of numbers
  /// An array of arrays of numbers, e.g. [[x, y, z, r], ...]; the rows may differ in length.
  std::vector<std::vector<double>> number_rows(const std::string& key) const;
  std::vector<std::string> strings(const std::string& key) const;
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
  friend class TomlDocument;
  /// `where` is the table's path, e.g. "simulation" or "wall[2]"; `file` the scene file.
  TableReader(const toml::node& table, std::string where, std::string file);
  const toml::node& at(const std::string& key) const;
  std::vector<double> array_numbers(const std::string& key, const toml::array& a) const;
  std::string locate(const toml::node& v) const;
  const toml::table* table_;
  std::string where_, file_;
  mutable std::set<std::string> used_;
};

/// A parsed TOML file; syntax errors become InputError with the file, line and column.
class TomlDocument {
 public:
  explicit TomlDocument(const std::string& path);
  ~TomlDocument();
  TomlDocument(const TomlDocument&) = delete;
  TomlDocument& operator=(const TomlDocument&) = delete;
  /// The top-level table (it must outlive the readers made from it).
  TableReader root() const;

 private:
  std::unique_ptr<toml::table> table_;
  std::string path_;
};

}  // namespace dem::scene
