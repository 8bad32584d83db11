#include "cellbench/cli/csv_table.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace cellbench::cli {
namespace {

CsvTable parse(const std::string& text) {
  std::istringstream in(text);
  return CsvTable::parse(in, "pairs.csv");
}

std::string error_of(const std::string& text) {
  try {
    const CsvTable t = parse(text);
    for (std::size_t r = 0; r < t.row_count(); ++r) {
      for (std::size_t c = 0; c < t.header().size(); ++c) (void)t.number(r, c);
    }
  } catch (const CsvError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CsvTable, HeaderInAnyOrderCaseInsensitiveWithCommentsAndBlankLines) {
  const CsvTable t = parse(
      "# exported from the cell log\n"
      "\n"
      " Tracker_X , robot_x,weight\r\n"
      "1.5, -2e3 ,0.5 # a trailing comment\n"
      "   \n"
      "# another comment\n"
      "+3,4,1\n");
  ASSERT_EQ(t.row_count(), 2U);
  EXPECT_EQ(t.require_column("tracker_x"), 0U);
  EXPECT_EQ(t.require_column("ROBOT_X"), 1U);
  EXPECT_EQ(t.line_of(0), 4U);
  EXPECT_EQ(t.line_of(1), 7U);
  EXPECT_DOUBLE_EQ(t.number(0, 0), 1.5);
  EXPECT_DOUBLE_EQ(t.number(0, 1), -2000.0);
  EXPECT_DOUBLE_EQ(t.number(1, 0), 3.0);
  EXPECT_FALSE(t.find_column("robot_y").has_value());
}

TEST(CsvTable, ErrorsNameLineAndColumn) {
  EXPECT_EQ(error_of("a,b\n1,2\n1,x2\n"), "pairs.csv:3: column 'b': 'x2' is not a finite number");
  EXPECT_EQ(error_of("a,b\n1,2\n1\n"), "pairs.csv:3: expected 2 fields as in the header, found 1");
  EXPECT_EQ(error_of("a,b\n1,\n"), "pairs.csv:2: column 'b': '' is not a finite number");
  EXPECT_EQ(error_of("a,b\n1,nan\n"), "pairs.csv:2: column 'b': 'nan' is not a finite number");
  EXPECT_EQ(error_of("a,b\n1,1.5.2\n"), "pairs.csv:2: column 'b': '1.5.2' is not a finite number");
  EXPECT_EQ(error_of("# only a comment\n"),
            "pairs.csv: no header row (the file is empty or only comments)");
  EXPECT_EQ(error_of("a,,b\n"), "pairs.csv:1: empty column name in the header");
  EXPECT_EQ(error_of("a,A\n"), "pairs.csv:1: column 'a' appears twice in the header");
  const CsvTable t = parse("a\n1\n");
  try {
    (void)t.require_column("robot_x");
    ADD_FAILURE();
  } catch (const CsvError& e) {
    EXPECT_STREQ(e.what(), "pairs.csv: missing column 'robot_x' in the header");
  }
}

}  // namespace
}  // namespace cellbench::cli
