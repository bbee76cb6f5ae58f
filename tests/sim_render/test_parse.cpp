#include "sim/render/parse.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

using namespace spikenerf;
using namespace spikenerf::render;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Views, RangesListsAndAll) {
  EXPECT_EQ(parse_views("0-3", 20), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(parse_views("0,5,9", 20), (std::vector<int>{0, 5, 9}));
  EXPECT_EQ(parse_views("9, 0-2,2", 20), (std::vector<int>{0, 1, 2, 9}));
  EXPECT_EQ(parse_views("", 3), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(parse_views("19", 20), (std::vector<int>{19}));
}

TEST(Views, BadListsSayWhy) {
  EXPECT_NE(error_of([] { parse_views("0-20", 20); }).find("out of range"), std::string::npos);
  EXPECT_NE(error_of([] { parse_views("5-2", 20); }).find("decreasing"), std::string::npos);
  EXPECT_NE(error_of([] { parse_views("a", 20); }).find("not a non-negative integer"), std::string::npos);
  EXPECT_NE(error_of([] { parse_views("1,,2", 20); }).find("empty item"), std::string::npos);
  EXPECT_NE(error_of([] { parse_views("-3", 20); }).find("not a non-negative integer"), std::string::npos);
  EXPECT_NE(error_of([] { parse_views("0", 0); }).find("no views"), std::string::npos);
}

TEST(Crop, ParseAndResolve) {
  const Crop c = parse_crop("10,20,32,16");
  EXPECT_EQ(c.x, 10);
  EXPECT_EQ(c.y, 20);
  EXPECT_EQ(c.w, 32);
  EXPECT_EQ(c.h, 16);
  const Crop r = resolve_crop(c, 100, 100);
  EXPECT_EQ(r.w, 32);
  const Crop f = resolve_crop(parse_crop(""), 64, 48);
  EXPECT_EQ(f.x, 0);
  EXPECT_EQ(f.w, 64);
  EXPECT_EQ(f.h, 48);
  EXPECT_NO_THROW(resolve_crop(parse_crop("68,68,32,32"), 100, 100));
}

TEST(Crop, BadCropsSayWhy) {
  EXPECT_NE(error_of([] { parse_crop("1,2,3"); }).find("expected X,Y,W,H"), std::string::npos);
  EXPECT_NE(error_of([] { parse_crop("1,2,0,4"); }).find("at least 1"), std::string::npos);
  EXPECT_NE(error_of([] { parse_crop("1,2,-3,4"); }).find("not a non-negative integer"), std::string::npos);
  EXPECT_NE(error_of([] { resolve_crop(parse_crop("90,0,20,20"), 100, 100); }).find("image is 100x100"),
            std::string::npos);
}
