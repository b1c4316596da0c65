// toml++'s implementation, compiled once, and the guard in front of it (see dem/toml.hpp).
#define TOML_IMPLEMENTATION
#include "dem/toml.hpp"

#include <algorithm>

namespace dem {

TomlSyntaxError::TomlSyntaxError(const std::string& path, int line_, int column_,
                                 const std::string& message)
    : std::runtime_error(path +
                         (line_ > 0 ? ":" + std::to_string(line_) + ":" + std::to_string(column_)
                                    : std::string()) +
                         ": TOML syntax error: " + message),
      line(line_),
      column(column_),
      description(message) {}

void toml_check_failed(const char* expr) {
  throw TomlCheckFailed(std::string("toml++ check failed: ") + expr);
}

namespace {

std::string_view line_of(std::string_view t, int line) {
  std::size_t b = 0;
  for (int l = 1; l < line && b != std::string_view::npos; ++l) {
    b = t.find('\n', b);
    if (b != std::string_view::npos) ++b;
  }
  if (b == std::string_view::npos) return {};
  return t.substr(b, t.find('\n', b) - b);
}

// toml++ with its internal checks turned into syntax errors.
toml::table parse_checked(std::string_view text, const std::string& path) {
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw TomlSyntaxError(path, int(b.line), int(b.column), std::string(e.description()));
  } catch (const TomlCheckFailed& e) {
    // Where toml++ stopped is not known here; the faults met so far are in table headers.
    throw TomlSyntaxError(path, 0, 0,
                          std::string("toml++ rejected the input in an internal check (") +
                              e.what() + "); look for a malformed [table] header");
  }
}

bool is_ascii(std::string_view t) {
  for (const char c : t)
    if (static_cast<unsigned char>(c) >= 0x80) return false;
  return true;
}

// Each UTF-8 sequence (or stray byte) above ASCII becomes one '?', so that lines and columns
// (which toml++ counts in characters) stay where they were.
std::string ascii_copy(std::string_view t) {
  std::string out;
  out.reserve(t.size());
  for (const char c : t) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x80)
      out += c;
    else if ((u & 0xC0) != 0x80)
      out += '?';
  }
  return out;
}

}  // namespace

toml::table parse_toml(std::string_view text, const std::string& path) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark
  if (is_ascii(text)) return parse_checked(text, path);
  // toml++ 3.3 has undefined behaviour when its whitespace test meets a non-ASCII character,
  // which it may do wherever it reads one outside a string or a comment (a key "densité", or
  // the scan to the end of a bad token for an error message). So a copy with each such
  // character replaced by '?' is parsed first: '?' is valid only inside strings and
  // comments, so if the copy parses, every non-ASCII character is inside one, where toml++
  // reads them safely, and the text itself is parsed.
  const std::string copy = ascii_copy(text);
  try {
    parse_checked(copy, path);
  } catch (const TomlSyntaxError& e) {
    const std::string_view original = line_of(text, e.line);
    if (e.line > 0 && is_ascii(original)) throw;
    // Is the error at a replaced character? Then say so plainly.
    const std::size_t at = std::size_t(std::max(e.column, 1) - 1);
    std::size_t chars = 0;
    for (const char c : original) {
      const unsigned char u = static_cast<unsigned char>(c);
      if ((u & 0xC0) == 0x80) continue;  // inside a UTF-8 sequence
      if (chars++ < at) continue;
      if (u >= 0x80)
        throw TomlSyntaxError(path, e.line, e.column,
                              "a non-ASCII character outside a string or a comment (keys, "
                              "values and spacing are ASCII; put other text in quotes or "
                              "after #)");
      break;
    }
    throw TomlSyntaxError(path, e.line, e.column,
                          e.description + " (a non-ASCII character reads as '?' here)");
  }
  return parse_checked(text, path);
}

}  // namespace dem
