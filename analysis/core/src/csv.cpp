#include "dem/analysis/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace dem::analysis {

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), columns_(columns.size()) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  for (const auto& c : columns) field(c);
  end_row();
  rows_ = 0;
}

CsvWriter::~CsvWriter() {
  if (f_) std::fclose(f_);
}

void CsvWriter::field(const std::string& text) {
  if (in_row_++ > 0) std::fputc(',', f_);
  // Labels are ours (region names, classes): quote only if they need it.
  if (text.find_first_of(",\"\n") != std::string::npos) {
    std::fputc('"', f_);
    for (char c : text) {
      if (c == '"') std::fputc('"', f_);
      std::fputc(c, f_);
    }
    std::fputc('"', f_);
  } else {
    std::fputs(text.c_str(), f_);
  }
}

CsvWriter& CsvWriter::operator<<(double v) {
  if (std::isnan(v)) {
    field("");
    return *this;
  }
  char s[40];
  std::snprintf(s, sizeof s, "%.10g", v);
  field(s);
  return *this;
}

CsvWriter& CsvWriter::operator<<(std::int64_t v) {
  field(std::to_string(v));
  return *this;
}

CsvWriter& CsvWriter::operator<<(std::uint64_t v) {
  field(std::to_string(v));
  return *this;
}

CsvWriter& CsvWriter::operator<<(const std::string& s) {
  field(s);
  return *this;
}

void CsvWriter::end_row() {
  if (in_row_ != columns_)
    throw std::logic_error(path_ + ": a row of " + std::to_string(in_row_) + " fields for " +
                           std::to_string(columns_) + " columns");
  std::fputc('\n', f_);
  in_row_ = 0;
  ++rows_;
}

void CsvWriter::close() {
  if (!f_) return;
  const bool bad = std::ferror(f_) != 0;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (bad || !closed) throw std::runtime_error(path_ + ": write error");
}

}  // namespace dem::analysis
