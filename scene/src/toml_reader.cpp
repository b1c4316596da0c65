#include "dem/scene/toml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace dem::scene {

namespace {
const char* type_name(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return "a boolean";
    case toml::value_t::integer:
      return "an integer";
    case toml::value_t::floating:
      return "a number";
    case toml::value_t::string:
      return "a string";
    case toml::value_t::array:
      return "an array";
    case toml::value_t::table:
      return "a table";
    default:
      return "a date or time";
  }
}
}  // namespace

TableReader::TableReader(const toml::value& table, std::string where, std::string file)
    : table_(&table), where_(std::move(where)), file_(std::move(file)) {
  if (!table.is_table()) fail("", std::string("expected a table, got ") + type_name(table));
}

std::string TableReader::locate(const toml::value& v) const {
  const auto loc = v.location();
  if (loc.line() == 0) return file_;
  return file_ + ":" + std::to_string(loc.line());
}

void TableReader::fail(const std::string& key, const std::string& message) const {
  const std::string where = where_.empty() ? "" : "[" + where_ + "] ";
  if (!key.empty() && table_->is_table() && table_->as_table().count(key)) {
    throw InputError(locate(table_->as_table().at(key)) + ": " + where + "key '" + key +
                     "': " + message);
  }
  const std::string at = locate(*table_);
  if (key.empty()) throw InputError(at + ": " + where + message);
  throw InputError(at + ": " + where + "key '" + key + "': " + message);
}

bool TableReader::has(const std::string& key) const {
  return table_->as_table().count(key) > 0;
}

const toml::value& TableReader::at(const std::string& key) const {
  const auto& t = table_->as_table();
  auto it = t.find(key);
  if (it == t.end()) fail(key, "is required but missing");
  used_.insert(key);
  return it->second;
}

const toml::value& TableReader::raw(const std::string& key) const {
  return at(key);
}

double TableReader::number(const std::string& key) const {
  const toml::value& v = at(key);
  double d;
  if (v.is_floating())
    d = v.as_floating();
  else if (v.is_integer())
    d = static_cast<double>(v.as_integer());
  else
    fail(key, std::string("expected a number, got ") + type_name(v));
  if (!std::isfinite(d)) fail(key, "must be finite, got " + std::to_string(d));
  return d;
}

double TableReader::number_or(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

std::int64_t TableReader::integer(const std::string& key) const {
  const toml::value& v = at(key);
  if (!v.is_integer()) fail(key, std::string("expected an integer, got ") + type_name(v));
  return v.as_integer();
}

std::int64_t TableReader::integer_or(const std::string& key, std::int64_t fallback) const {
  return has(key) ? integer(key) : fallback;
}

bool TableReader::boolean_or(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const toml::value& v = at(key);
  if (!v.is_boolean()) fail(key, std::string("expected true or false, got ") + type_name(v));
  return v.as_boolean();
}

std::string TableReader::string(const std::string& key) const {
  const toml::value& v = at(key);
  if (!v.is_string()) fail(key, std::string("expected a string, got ") + type_name(v));
  return v.as_string().str;
}

std::string TableReader::string_or(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::vector<double> TableReader::numbers(const std::string& key) const {
  const toml::value& v = at(key);
  if (!v.is_array()) fail(key, std::string("expected an array of numbers, got ") + type_name(v));
  std::vector<double> out;
  for (const auto& e : v.as_array()) {
    if (e.is_floating())
      out.push_back(e.as_floating());
    else if (e.is_integer())
      out.push_back(static_cast<double>(e.as_integer()));
    else
      fail(key, std::string("expected an array of numbers, found ") + type_name(e));
    if (!std::isfinite(out.back())) fail(key, "must hold finite numbers");
  }
  return out;
}

std::vector<std::string> TableReader::strings(const std::string& key) const {
  const toml::value& v = at(key);
  if (!v.is_array()) fail(key, std::string("expected an array of strings, got ") + type_name(v));
  std::vector<std::string> out;
  for (const auto& e : v.as_array()) {
    if (!e.is_string()) fail(key, std::string("expected strings, found ") + type_name(e));
    out.push_back(e.as_string().str);
  }
  return out;
}

Vec3 TableReader::vec3(const std::string& key) const {
  const std::vector<double> v = numbers(key);
  if (v.size() != 3) fail(key, "expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
  return Vec3(v[0], v[1], v[2]);
}

Vec3 TableReader::vec3_or(const std::string& key, const Vec3& fallback) const {
  return has(key) ? vec3(key) : fallback;
}

TableReader TableReader::table(const std::string& key) const {
  const toml::value& v = at(key);
  if (!v.is_table()) fail(key, std::string("expected a table, got ") + type_name(v));
  return TableReader(v, where_.empty() ? key : where_ + "." + key, file_);
}

std::vector<TableReader> TableReader::tables(const std::string& key) const {
  std::vector<TableReader> out;
  if (!has(key)) return out;
  const toml::value& v = at(key);
  if (!v.is_array()) fail(key, "expected an array of tables [[" + key + "]]");
  const auto& a = v.as_array();
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!a[k].is_table()) fail(key, "expected an array of tables [[" + key + "]]");
    const std::string w =
        (where_.empty() ? key : where_ + "." + key) + "[" + std::to_string(k) + "]";
    out.emplace_back(a[k], w, file_);
  }
  return out;
}

void TableReader::finish() const {
  std::set<std::string> unknown;
  for (const auto& [k, v] : table_->as_table())
    if (!used_.count(k)) unknown.insert(k);
  if (!unknown.empty()) fail(*unknown.begin(), "unknown key (see docs/scene-format.md)");
}

namespace {

// toml11 3.7 (Debian 12) reads past its buffer on a string that is not closed (found by
// fuzz/fuzz_scene for '...' and '''...'''; its four string parsers share the rollback
// that overruns); such input is refused here first.
// Comments, basic strings and multi-line strings are skipped so that quotes inside them
// do not count.
void refuse_unclosed_literal_strings(const std::string& t, const std::string& path) {
  const std::size_t n = t.size();
  int line = 1;
  bool ml_basic = false, ml_literal = false;
  for (std::size_t i = 0; i < n;) {
    const char c = t[i];
    if (c == '\n') ++line;
    if (ml_basic || ml_literal) {
      if (t.compare(i, 3, ml_basic ? "\"\"\"" : "'''") == 0) {
        ml_basic = ml_literal = false;
        i += 3;
      } else {
        i += (ml_basic && c == '\\' && i + 1 < n && t[i + 1] != '\n') ? 2 : 1;
      }
      continue;
    }
    if (c == '#') {
      while (i < n && t[i] != '\n') ++i;
      continue;
    }
    if (t.compare(i, 3, "\"\"\"") == 0 || t.compare(i, 3, "'''") == 0) {
      (c == '"' ? ml_basic : ml_literal) = true;
      i += 3;
      continue;
    }
    if (c == '"') {
      ++i;
      while (i < n && t[i] != '"' && t[i] != '\n')
        i += (t[i] == '\\' && i + 1 < n && t[i + 1] != '\n') ? 2 : 1;
      if (i >= n || t[i] != '"')
        throw InputError(path + ":" + std::to_string(line) +
                         ": TOML syntax error: a string (\"...\") is not closed on its line");
      ++i;
      continue;
    }
    if (c == '\'') {
      std::size_t j = i + 1;
      while (j < n && t[j] != '\'' && t[j] != '\n') ++j;
      if (j >= n || t[j] != '\'')
        throw InputError(path + ":" + std::to_string(line) +
                         ": TOML syntax error: a literal string ('...') is not closed on its line");
      i = j + 1;
      continue;
    }
    ++i;
  }
  if (ml_basic || ml_literal)
    throw InputError(path + ": TOML syntax error: a multi-line string (" +
                     (ml_basic ? "\"\"\"" : "'''") + ") is not closed before the end of the file");
}

}  // namespace

toml::value parse_toml_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  refuse_unclosed_literal_strings(text, path);
  std::istringstream is(text);
  try {
    return toml::parse(is, path);
  } catch (const toml::syntax_error& e) {
    throw InputError(path + ": TOML syntax error:\n" + e.what());
  } catch (const std::exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace dem::scene
