#include "core/util/json.h"

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace skeltrack {
namespace {

TEST(JsonText, ParsesAndNamesTheLineOfASyntaxError) {
  EXPECT_EQ(ParseJsonText("{\"a\": [1, 2]}", "x.json")["a"][1].get<int>(), 2);
  try {
    ParseJsonText("{\n  \"a\": 1,\n  \"b\": ]\n}\n", "bad.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.json"), std::string::npos) << what;
    EXPECT_EQ(e.line(), 3) << what;
    EXPECT_NE(what.find("invalid JSON"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseJsonText("", "empty.json"), InputError);
}

}  // namespace
}  // namespace skeltrack
