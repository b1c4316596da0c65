// The guarded TOML parser (toml/include/dem/toml.hpp): valid TOML with non-ASCII text, quotes
// and '#' inside every kind of string and comment must parse unchanged; non-ASCII text
// outside strings and comments, and the table headers toml++ 3.3 mishandles, must give a
// located syntax error (each of these inputs reaches undefined behaviour inside toml++ 3.3).
#include <gtest/gtest.h>

#include "dem/toml.hpp"

using dem::parse_toml;
using dem::TomlSyntaxError;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_toml(text, "t.toml");
  } catch (const TomlSyntaxError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Toml, NonAsciiInsideStringsAndCommentsIsKept) {
  const std::string text =
      "\xEF\xBB\xBF# Cui & O\xE2\x80\x99Sullivan, 90\xC2\xB0 wedge\n"
      "name = \"Cui & O\xE2\x80\x99Sullivan \\\" # not a comment \xC3\xA9\"\n"
      "lit = 'C:\\path # \xC3\xA9 \"'\n"
      "ml = \"\"\"\nline \xC3\xA9 \\\"\"\" still inside\n'' \"\"\"\n"
      "mll = '''\n\xC3\xA9 ''' \n"
      "quotes = \"\"\"a\"\"\"\"\"\n"
      "\"cl\xC3\xA9\" = 1 # \xC3\xA9\n"
      "after = 2\n";
  ASSERT_EQ(error_of(text), "");
  const toml::table t = parse_toml(text, "t.toml");
  EXPECT_EQ(t["name"].value<std::string>(),
            "Cui & O\xE2\x80\x99Sullivan \" # not a comment \xC3\xA9");
  EXPECT_EQ(t["lit"].value<std::string>(), "C:\\path # \xC3\xA9 \"");
  EXPECT_EQ(t["ml"].value<std::string>(), "line \xC3\xA9 \"\"\" still inside\n'' ");
  EXPECT_EQ(t["mll"].value<std::string>(), "\xC3\xA9 ");
  EXPECT_EQ(t["quotes"].value<std::string>(), "a\"\"");
  EXPECT_EQ(t["cl\xC3\xA9"].value<std::int64_t>(), 1);
  EXPECT_EQ(t["after"].value<std::int64_t>(), 2);
}

TEST(Toml, NonAsciiOutsideStringsIsALocatedError) {
  EXPECT_NE(error_of("a = 1\ndensit\xC3\xA9 = 2\n")
                .find("t.toml:2:7: TOML syntax error: a "
                      "non-ASCII character"),
            std::string::npos);
  EXPECT_NE(error_of("a = 1 \xC3\xA9\n").find("t.toml:1:7:"), std::string::npos);
  EXPECT_NE(error_of("a = \"x\" \xE3\x80\x81\n").find("t.toml:1:9:"), std::string::npos);
  EXPECT_NE(error_of("[a\xC3\xA9]\n").find("t.toml:1:3:"), std::string::npos);
  EXPECT_NE(error_of("a = [1,\n\xC2\xA0 2]\n").find("t.toml:2:1:"), std::string::npos);
  // after a multi-line string
  EXPECT_NE(error_of("a = '''x\ny'''\n\xC3\xA9 = 1\n").find("t.toml:3:1:"), std::string::npos);
  // toml++ scans past a bad token for its message, into the non-ASCII text (fuzz_scene)
  EXPECT_NE(error_of("a = [0.0, 0.0St9'''\xEF\xBB\xAFt x\n")
                .find("t.toml:1:14: TOML syntax error: Error while parsing floating-point"),
            std::string::npos);
}

TEST(Toml, BadTableHeadersAreSyntaxErrors) {
  for (const char* text : {"[[.x]]\n", "[&\n", "[[[1]]]\n", "[[=\n"}) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find("t.toml: TOML syntax error: toml++ rejected the input"), std::string::npos)
        << text << " gave: " << e;
  }
}

TEST(Toml, OrdinarySyntaxErrorsAreLocated) {
  EXPECT_NE(error_of("a = = 1\n").find("t.toml:1:5: TOML syntax error:"), std::string::npos);
  EXPECT_NE(error_of("a = 'open\n").find("t.toml:1:"), std::string::npos);
  EXPECT_NE(error_of("a = \"\"\"open\n").find("t.toml:"), std::string::npos);
}
