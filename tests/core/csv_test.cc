#include <gtest/gtest.h>

#include <fstream>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

std::filesystem::path Write(const std::string& text) {
  const auto dir = testing::MakeTempDir("csv");
  const auto p = dir / "t.csv";
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string ErrorOf(const std::filesystem::path& p, CsvOptions o) {
  try {
    ReadNumericCsv(p, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CsvTest, ReadsCommentsCrlfAndSpaces) {
  const auto p = Write("# a, b\r\n# c\r\n1.5;-2e3;+4\n 5 ; 6;7\r\n\n");
  CsvOptions o;
  o.delimiter = ';';
  const NumericTable t = ReadNumericCsv(p, o);
  ASSERT_EQ(t.rows(), 2u);
  ASSERT_EQ(t.columns, 3u);
  EXPECT_EQ(t.at(0, 1), -2000.0);
  EXPECT_EQ(t.at(1, 0), 5.0);
  EXPECT_EQ(t.line_numbers[1], 4);
}

TEST(CsvTest, ErrorsNameFileLineAndProblem) {
  CsvOptions o;
  o.expected_columns = 4;
  const auto cols = Write("1, 2, 3, 4\n1, 2, 3\n");
  EXPECT_EQ(ErrorOf(cols, o), cols.string() + ":2: expected 4 columns separated by ',', got 3");
  const auto text = Write("1, 2, x, 4\n");
  EXPECT_EQ(ErrorOf(text, o), text.string() + ":1: field 3 'x' is not a number (expected ','-separated numbers)");
  const auto nan = Write("1, nan, 3, 4\n");
  EXPECT_NE(ErrorOf(nan, o).find(":1: field 2 is not finite"), std::string::npos);
  const auto empty = Write("# only a comment\n");
  EXPECT_EQ(ErrorOf(empty, o), empty.string() + ": no data rows");
  EXPECT_NE(ErrorOf("/nonexistent/x.csv", o).find("file not found"), std::string::npos);
}

TEST(CsvTest, ParsesShortestRoundTripDecimalsExactly) {
  double v = 0;
  ASSERT_TRUE(ParseDouble("0.030475499999999996", &v));
  EXPECT_EQ(v, 0.030475499999999996);
  EXPECT_FALSE(ParseDouble("1.0abc", &v));
  EXPECT_FALSE(ParseDouble("", &v));
}

}  // namespace
}  // namespace gtos
