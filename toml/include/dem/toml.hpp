// The TOML parser of every input file: toml++ 3 (Debian libtomlplusplus-dev), compiled once
// in toml/src/toml.cpp, behind parse_toml(), which guards it against three faults of
// toml++ 3.3 found by fuzz/fuzz_scene:
//  - a non-ASCII character that it reads outside a string or a comment (a key "densité",
//    or the end of a bad token it scans for an error message) reaches an "unreachable"
//    switch default in its Unicode whitespace test: undefined behaviour. parse_toml first
//    parses a copy with such characters replaced by '?', which is valid only in strings and
//    comments: every syntax error, and every non-ASCII character outside a string or a
//    comment, shows there with its line and column, on ASCII alone;
//  - a table header whose key starts with a character no key starts with ("[[.x]]", "[&",
//    "[[[1]]]"; upstream marzer/tomlplusplus #294 and #301) breaks a precondition that a
//    Release build turns into a compiler assumption;
//  - any other internal check: toml++'s checks stay on in every build and throw (or end the
//    program inside its noexcept functions, as assert() would) instead of being assumed.
// Include this header, never <toml++/toml.h>, so that every translation unit sees the same
// configuration.
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

namespace dem {

/// A syntax error in a TOML file; what() is "PATH:LINE:COLUMN: TOML syntax error: ...".
class TomlSyntaxError : public std::runtime_error {
 public:
  TomlSyntaxError(const std::string& path, int line, int column, const std::string& message);
  int line, column;         // 1-based; 0 when not known
  std::string description;  // the message alone
};

/// A toml++ internal check failed (thrown by the TOML_ASSERT below).
class TomlCheckFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// Throws TomlCheckFailed. A function, not a throw expression, so that a check inside one
/// of toml++'s noexcept functions ends the program as assert() would, without a warning.
[[noreturn]] void toml_check_failed(const char* expr);

}  // namespace dem

#pragma push_macro("NDEBUG")
#undef NDEBUG
#define TOML_ASSERT(expr) ((expr) ? static_cast<void>(0) : ::dem::toml_check_failed(#expr))
#include <toml++/impl/preprocessor.h>
#undef TOML_ASSUME
#define TOML_ASSUME(expr) TOML_ASSERT(expr)
#undef TOML_UNREACHABLE
#define TOML_UNREACHABLE ::dem::toml_check_failed("unreachable")
#include <toml++/toml.h>
#pragma pop_macro("NDEBUG")
#include <cassert>  // back to the build's own assert()

#include <optional>

namespace dem {
/// Parses TOML text read from `path` (named in the errors). Throws TomlSyntaxError.
toml::table parse_toml(std::string_view text, const std::string& path);

/// The number a node holds (an integer or a float), or nothing.
inline std::optional<double> toml_number(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}
}  // namespace dem
