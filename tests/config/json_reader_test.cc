#include "catenary/json/reader.h"

#include <gtest/gtest.h>

namespace catenary::json {
namespace {

TEST(JsonReader, NamesKeyPathFoundValueAndAllowedRange) {
  Problems problems;
  const auto doc = nlohmann::json::parse(R"({"a": {"x": -2, "y": "text", "n": 2.5}})");
  ObjectReader top(doc, "", problems);
  ObjectReader a = top.object("a");
  EXPECT_FALSE(a.number("x", Range::positive()));
  EXPECT_FALSE(a.number("y", Range::any()));
  EXPECT_FALSE(a.integer("n", 1, 4));
  EXPECT_FALSE(a.number("missing", Range::any()));
  ASSERT_EQ(problems.list().size(), 4u);
  EXPECT_EQ(problems.list()[0], "/a/x: expected a number > 0, found -2");
  EXPECT_EQ(problems.list()[1], "/a/y: expected a number any number, found \"text\"");
  EXPECT_EQ(problems.list()[2], "/a/n: expected an integer in [1, 4], found 2.5");
  EXPECT_EQ(problems.list()[3], "/a/missing: missing (required)");
}

TEST(JsonReader, UnknownKeysAreReportedWithTheAllowedOnes) {
  Problems problems;
  const auto doc = nlohmann::json::parse(R"({"speed": 1, "sped": 2})");
  ObjectReader top(doc, "", problems);
  EXPECT_EQ(top.number("speed", Range::any()), 1.0);
  top.finish();
  ASSERT_EQ(problems.list().size(), 1u);
  EXPECT_EQ(problems.list()[0], "/sped: unknown key (allowed here: \"speed\")");
}

TEST(JsonReader, WrongContainerTypesDoNotThrow) {
  Problems problems;
  for (const char* text : {"7", "[1,2]", "null", "\"s\""}) {
    const auto doc = nlohmann::json::parse(text);
    ObjectReader top(doc, "", problems);
    EXPECT_FALSE(top.valid());
    EXPECT_FALSE(top.number("x", Range::any()));
    ObjectReader child = top.object("c");
    EXPECT_FALSE(child.valid());
    top.finish();
  }
  EXPECT_EQ(problems.list().size(), 4u);  // one "expected an object" each
}

TEST(JsonReader, SyntaxErrorsGiveLineAndColumn) {
  std::string error;
  EXPECT_FALSE(parse_text("{\n  \"a\": 1,\n  oops\n}", &error));
  EXPECT_NE(error.find("line 3"), std::string::npos) << error;
  Problems problems;
  EXPECT_FALSE(parse_file("/nonexistent/file.json", problems));
  EXPECT_NE(problems.text().find("cannot open"), std::string::npos);
}

TEST(JsonReader, RangeDescriptions) {
  EXPECT_EQ(Range::between(0.1, 2).describe(), "in [0.1, 2]");
  EXPECT_EQ(Range::non_negative().describe(), ">= 0");
  EXPECT_FALSE(Range::any().contains(std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace catenary::json
