#include "core/util/csv.h"

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace skeltrack {
namespace {

TEST(CsvTable, ParsesHeaderRowsAndLineNumbers) {
  const CsvTable t = CsvTable::Parse(
      "frame,camera,x,y\n# comment\n0,cam_0,1.5,2\r\n\n3, cam_1 ,-4e1,5\n", "c.csv");
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.RequireColumn("camera"), 1);
  EXPECT_EQ(t.rows()[0].line, 3);
  EXPECT_EQ(t.rows()[1].line, 5);
  EXPECT_EQ(t.Text(t.rows()[1], 1), "cam_1");
  EXPECT_DOUBLE_EQ(t.Double(t.rows()[1], 2), -40.0);
  EXPECT_EQ(t.Integer(t.rows()[1], 0), 3);
}

TEST(CsvTable, ErrorsNameFileLineAndField) {
  const CsvTable t = CsvTable::Parse("frame,x\n0,1\n1,nan\n2,abc\n-1,\n", "f.csv");
  try {
    t.Double(t.rows()[1], 1);
    FAIL() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "f.csv");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "x");
  }
  EXPECT_THROW(t.Double(t.rows()[2], 1), InputError);
  EXPECT_THROW(t.Double(t.rows()[3], 1), InputError);
  EXPECT_FALSE(t.OptionalDouble(t.rows()[3], 1).has_value());
  EXPECT_THROW(t.RequireColumn("y"), InputError);
  EXPECT_THROW(t.Text(t.rows()[0], 5), InputError);
  EXPECT_THROW(CsvTable::Parse("", "empty.csv"), InputError);
  EXPECT_THROW(CsvTable::Parse("a,a\n", "dup.csv"), InputError);
}

TEST(CsvEscape, QuotesOnlyWhenNeeded) {
  EXPECT_EQ(CsvEscape("cam_0"), "cam_0");
  EXPECT_EQ(CsvEscape("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvEscape("q\""), "\"q\"\"\"");
}

}  // namespace
}  // namespace skeltrack
