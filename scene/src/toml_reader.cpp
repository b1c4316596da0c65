#include "dem/scene/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include "dem/toml.hpp"

static_assert(TOML_LIB_MAJOR == 3, "toml_reader.hpp forward-declares toml::v3 (toml++ 3.x)");

namespace dem::scene {

namespace {
const char* type_name(const toml::node& v) {
  switch (v.type()) {
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}
}  // namespace

TableReader::TableReader(const toml::node& table, std::string where, std::string file)
    : table_(table.as_table()), where_(std::move(where)), file_(std::move(file)) {
  if (!table_) {
    throw InputError(locate(table) + ": " + (where_.empty() ? "" : "[" + where_ + "] ") +
                     "expected a table, got " + type_name(table));
  }
}

std::string TableReader::locate(const toml::node& v) const {
  const auto line = v.source().begin.line;
  if (line == 0) return file_;
  return file_ + ":" + std::to_string(line);
}

void TableReader::fail(const std::string& key, const std::string& message) const {
  const std::string where = where_.empty() ? "" : "[" + where_ + "] ";
  if (!key.empty()) {
    if (const toml::node* v = table_->get(key))
      throw InputError(locate(*v) + ": " + where + "key '" + key + "': " + message);
  }
  const std::string at = locate(*table_);
  if (key.empty()) throw InputError(at + ": " + where + message);
  throw InputError(at + ": " + where + "key '" + key + "': " + message);
}

bool TableReader::has(const std::string& key) const {
  return table_->contains(key);
}

const toml::node& TableReader::at(const std::string& key) const {
  const toml::node* v = table_->get(key);
  if (!v) fail(key, "is required but missing");
  used_.insert(key);
  return *v;
}

double TableReader::number(const std::string& key) const {
  const toml::node& v = at(key);
  const std::optional<double> d = toml_number(v);
  if (!d) fail(key, std::string("expected a number, got ") + type_name(v));
  if (!std::isfinite(*d)) fail(key, "must be finite, got " + std::to_string(*d));
  return *d;
}

double TableReader::number_or(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

std::int64_t TableReader::integer(const std::string& key) const {
  const toml::node& v = at(key);
  const auto* i = v.as_integer();
  if (!i) fail(key, std::string("expected an integer, got ") + type_name(v));
  return i->get();
}

std::int64_t TableReader::integer_or(const std::string& key, std::int64_t fallback) const {
  return has(key) ? integer(key) : fallback;
}

bool TableReader::boolean_or(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const toml::node& v = at(key);
  const auto* b = v.as_boolean();
  if (!b) fail(key, std::string("expected true or false, got ") + type_name(v));
  return b->get();
}

std::string TableReader::string(const std::string& key) const {
  const toml::node& v = at(key);
  const auto* s = v.as_string();
  if (!s) fail(key, std::string("expected a string, got ") + type_name(v));
  return s->get();
}

std::string TableReader::string_or(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string TableReader::choice_or(const std::string& key, const std::string& fallback,
                                   const std::vector<std::string>& options) const {
  const std::string v = string_or(key, fallback);
  if (std::find(options.begin(), options.end(), v) != options.end()) return v;
  std::string list;
  for (std::size_t k = 0; k < options.size(); ++k)
    list += (k == 0 ? "" : k + 1 == options.size() ? " or " : ", ") + ("\"" + options[k] + "\"");
  fail(key, "expected " + list + ", got \"" + v + "\"");
}

std::optional<std::string> TableReader::peek_string(const std::string& key) const {
  const toml::node* v = table_->get(key);
  if (!v || !v->is_string()) return std::nullopt;
  return v->as_string()->get();
}

std::vector<double> TableReader::array_numbers(const std::string& key, const toml::array& a) const {
  std::vector<double> out;
  for (const toml::node& e : a) {
    const std::optional<double> d = toml_number(e);
    if (!d) fail(key, std::string("expected an array of numbers, found ") + type_name(e));
    if (!std::isfinite(*d)) fail(key, "must hold finite numbers");
    out.push_back(*d);
  }
  return out;
}

std::vector<double> TableReader::numbers(const std::string& key) const {
  const toml::node& v = at(key);
  const toml::array* a = v.as_array();
  if (!a) fail(key, std::string("expected an array of numbers, got ") + type_name(v));
  return array_numbers(key, *a);
}

std::vector<std::vector<double>> TableReader::number_rows(const std::string& key) const {
  const toml::node& v = at(key);
  const toml::array* a = v.as_array();
  if (!a || a->empty()) fail(key, "expected a non-empty array of arrays of numbers");
  std::vector<std::vector<double>> out;
  for (const toml::node& row : *a) {
    const toml::array* r = row.as_array();
    if (!r) fail(key, std::string("expected arrays of numbers, found ") + type_name(row));
    out.push_back(array_numbers(key, *r));
  }
  return out;
}

std::vector<std::string> TableReader::strings(const std::string& key) const {
  const toml::node& v = at(key);
  const toml::array* a = v.as_array();
  if (!a) fail(key, std::string("expected an array of strings, got ") + type_name(v));
  std::vector<std::string> out;
  for (const toml::node& e : *a) {
    const auto* s = e.as_string();
    if (!s) fail(key, std::string("expected strings, found ") + type_name(e));
    out.push_back(s->get());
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
  const toml::node& v = at(key);
  if (!v.is_table()) fail(key, std::string("expected a table, got ") + type_name(v));
  return TableReader(v, where_.empty() ? key : where_ + "." + key, file_);
}

std::vector<TableReader> TableReader::tables(const std::string& key) const {
  std::vector<TableReader> out;
  if (!has(key)) return out;
  const toml::node& v = at(key);
  const toml::array* a = v.as_array();
  if (!a) fail(key, "expected an array of tables [[" + key + "]]");
  for (std::size_t k = 0; k < a->size(); ++k) {
    const toml::node& e = *a->get(k);
    if (!e.is_table()) fail(key, "expected an array of tables [[" + key + "]]");
    const std::string w =
        (where_.empty() ? key : where_ + "." + key) + "[" + std::to_string(k) + "]";
    out.push_back(TableReader(e, w, file_));
  }
  return out;
}

void TableReader::finish() const {
  for (const auto& kv : *table_) {
    const std::string k(kv.first.str());
    if (!used_.count(k)) fail(k, "unknown key (see docs/scene-format.md)");
  }
}

TomlDocument::TomlDocument(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    table_ = std::make_unique<toml::table>(parse_toml(text, path));
  } catch (const TomlSyntaxError& e) {
    throw InputError(e.what());
  }
}

TomlDocument::~TomlDocument() = default;

TableReader TomlDocument::root() const {
  return TableReader(*table_, "", path_);
}

}  // namespace dem::scene
