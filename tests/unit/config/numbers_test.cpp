// The schema's list-of-numbers kind (Kind::numbers: "a,b,..." as a vector3's text, ';' between
// a grid's values) and nullable keys ("none"), through parse_text, check, value_text, a grid
// axis and a table's load round trip.

#include <gtest/gtest.h>

#include "stoft/config/axis.h"

namespace stoft::config {
namespace {

struct Ladder {
  std::vector<double> tolerances = {1e-10, 1e-9};
  std::vector<double> pair = {0.0, 1.0};
};

const Table<Ladder>& ladder_table() {
  static const Table<Ladder> t = [] {
    Table<Ladder> t;
    t.numbers("tolerances", &Ladder::tolerances, "", 0.0, 1.0, "a ladder", 0, true);
    t.numbers("pair", &Ladder::pair, "m", -5.0, 5.0, "min, max", 2);
    return t;
  }();
  return t;
}

const KeyInfo& info(const std::string& name) { return ladder_table().find(name)->info; }

TEST(NumbersKind, TextChecksAndFieldText) {
  Json v;
  std::string why;
  ASSERT_TRUE(parse_text(info("tolerances"), "1e-8,0.5,1e-3", &v, &why)) << why;
  EXPECT_EQ(v, Json::array({1e-8, 0.5, 1e-3}));
  EXPECT_TRUE(info("tolerances").check(v, &why)) << why;
  EXPECT_EQ(value_text(v), "1e-08 0.5 0.001");
  EXPECT_FALSE(parse_text(info("tolerances"), "", &v, &why));
  EXPECT_FALSE(parse_text(info("tolerances"), "1e-8;1e-7", &v, &why));
  EXPECT_FALSE(parse_text(info("tolerances"), "1e-8,nan", &v, &why));
  EXPECT_FALSE(info("tolerances").check(Json::array({0.5, 0.0}), &why));  // (0, 1]: 0 is out
  EXPECT_EQ(why, "must be in (0, 1], got [0.5,0.0]");
  EXPECT_FALSE(info("tolerances").check(Json::array({0.5, "x"}), &why));
  EXPECT_FALSE(info("pair").check(Json::array({1.0, 2.0, 3.0}), &why));
  EXPECT_EQ(why, "expected a list of 2 finite numbers, got [1.0,2.0,3.0]");
  EXPECT_TRUE(info("pair").check(Json::array({-5, 5}), &why)) << why;
  EXPECT_FALSE(info("pair").check(Json(), &why));  // not nullable
}

TEST(NumbersKind, LoadRoundTripAndGrid) {
  Ladder ladder;
  std::string why;
  ASSERT_TRUE(load_tree(ladder_table(), Json{{"tolerances", {1e-6, 1e-7}}}, {"pair=-1,2"}, &ladder, &why)) << why;
  EXPECT_EQ(ladder.tolerances, (std::vector<double>{1e-6, 1e-7}));
  EXPECT_EQ(ladder.pair, (std::vector<double>{-1.0, 2.0}));
  Ladder back;
  ASSERT_TRUE(load_tree(ladder_table(), ladder_table().to_tree(ladder), {}, &back, &why)) << why;
  EXPECT_EQ(ladder_table().to_tree(back), ladder_table().to_tree(ladder));
  EXPECT_FALSE(load_tree(ladder_table(), Json(), {"pair=1,2,3"}, &back, &why));
  EXPECT_EQ(why, "pair: expected a list of 2 finite numbers, got [1.0,2.0,3.0]");
  GridAxis axis;
  axis.key = "pair";
  ASSERT_TRUE(parse_axis_values(info("pair"), "0,1;-1,1", &axis, &why)) << why;
  ASSERT_EQ(axis.values.size(), 2u);
  EXPECT_EQ(axis.values[1], Json::array({-1.0, 1.0}));
  EXPECT_FALSE(parse_axis_values(info("pair"), "0,1;0,1", &axis, &why));
  EXPECT_EQ(why, "--grid pair: value 0 1 listed twice");
}

TEST(NullableKey, NoneIsNull) {
  KeyInfo k{"floor", Kind::number, "m", -1.0, 1.0, false, false, {}, "a floor"};
  Json v;
  std::string why;
  EXPECT_FALSE(parse_text(k, "none", &v, &why));
  EXPECT_FALSE(k.check(Json(), &why));
  k.nullable = true;
  ASSERT_TRUE(parse_text(k, "none", &v, &why)) << why;
  EXPECT_TRUE(v.is_null());
  EXPECT_TRUE(k.check(v, &why)) << why;
  EXPECT_EQ(k.range_text(), "[-1, 1] or none");
  EXPECT_FALSE(k.check(Json(2.0), &why));
}

}  // namespace
}  // namespace stoft::config
