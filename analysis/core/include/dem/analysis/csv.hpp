// A small CSV writer for the analysis outputs: a header row, then rows of numbers and
// labels; numbers with 10 significant digits, NaN written as an empty field.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace dem::analysis {

class CsvWriter {
 public:
  /// Creates (truncates) the file and writes the header; throws std::runtime_error naming
  /// the file if it cannot be written.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  CsvWriter& operator<<(double v);
  CsvWriter& operator<<(std::int64_t v);
  CsvWriter& operator<<(std::uint64_t v);
  CsvWriter& operator<<(int v) { return *this << static_cast<std::int64_t>(v); }
  CsvWriter& operator<<(const std::string& s);
  CsvWriter& operator<<(const char* s) { return *this << std::string(s); }
  /// Ends the row; throws if it does not have as many fields as the header.
  void end_row();
  /// Flushes and closes; throws naming the file on a write error.
  void close();
  const std::string& path() const { return path_; }
  std::size_t rows() const { return rows_; }

 private:
  void field(const std::string& text);
  std::FILE* f_ = nullptr;
  std::string path_;
  std::size_t columns_ = 0, in_row_ = 0, rows_ = 0;
};

}  // namespace dem::analysis
