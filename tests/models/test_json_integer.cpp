// json_integer: the one way integers are read from JSON (nlohmann's get<int> casts floats
// unchecked; fuzz_recorded found 5.5e82 read as an int).
#include <cstdint>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/json_integer.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using nlohmann::json;

TEST(JsonInteger, IntegersAndIntegralFloatsWithinRangeAreRead) {
  EXPECT_EQ(json_integer<int>(json::parse("42"), "x"), 42);
  EXPECT_EQ(json_integer<int>(json::parse("-7"), "x"), -7);
  EXPECT_EQ(json_integer<int>(json::parse("3.0"), "x"), 3);
  EXPECT_EQ(json_integer<long>(json::parse("-9223372036854775808"), "x"), INT64_MIN);
  EXPECT_EQ(json_integer<uint64_t>(json::parse("18446744073709551615"), "x"), UINT64_MAX);
  EXPECT_EQ(json_integer<size_t>(json::parse("0"), "x"), 0u);
  EXPECT_EQ(json_integer<uint8_t>(json::parse("255"), "x"), 255);
}

TEST(JsonInteger, EverythingElseIsBadInputNamingWhere) {
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<int>(json::parse("5.55556e82"), "f.json: steps"),
                                  InputError, "f.json: steps: expected an integer in [");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<int>(json::parse("2.5"), "w"), InputError,
                                  "got 2.5");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<int>(json::parse("2147483648"), "w"), InputError,
                                  "[-2147483648, 2147483647], got 2147483648");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<int>(json::parse("2147483648.0"), "w"), InputError,
                                  "expected an integer");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<size_t>(json::parse("-1"), "w"), InputError,
                                  "got -1");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<long>(json::parse("18446744073709551615"), "w"),
                                  InputError, "expected an integer");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<uint8_t>(json::parse("256"), "w"), InputError,
                                  "got 256");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<int>(json::parse("\"3\""), "w"), InputError,
                                  "got \"3\"");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<int>(json::parse("true"), "w"), InputError,
                                  "got true");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(json_integer<int>(json::parse("null"), "w"), InputError,
                                  "got null");
}

}  // namespace
}  // namespace fibertwin
