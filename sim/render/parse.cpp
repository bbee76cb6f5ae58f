#include "sim/render/parse.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>

namespace spikenerf::render {

namespace {
// A non-negative decimal integer that fits an int; `what` names it in the error.
int parse_uint(const std::string& s, const std::string& flag, const std::string& whole) {
  if (s.empty() || !std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); }))
    fail("{} '{}': '{}' is not a non-negative integer", flag, whole, s);
  if (s.size() > 9) fail("{} '{}': '{}' is too large", flag, whole, s);
  return std::atoi(s.c_str());
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t b = 0;
  for (;;) {
    const size_t e = s.find(sep, b);
    out.push_back(s.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}
}  // namespace

std::vector<int> parse_views(const std::string& list, int n_views) {
  std::vector<int> v;
  if (n_views <= 0) fail("--views: the split has no views");
  if (trim(list).empty()) {
    for (int i = 0; i < n_views; ++i) v.push_back(i);
    return v;
  }
  for (const std::string& raw : split(list, ',')) {
    const std::string item = trim(raw);
    if (item.empty()) fail("--views '{}': empty item (expected e.g. 0-19 or 0,5,9)", list);
    const size_t dash = item.find('-');
    int a, b;
    if (dash == std::string::npos) {
      a = b = parse_uint(item, "--views", list);
    } else {
      a = parse_uint(trim(item.substr(0, dash)), "--views", list);
      b = parse_uint(trim(item.substr(dash + 1)), "--views", list);
      if (b < a) fail("--views '{}': range {} is decreasing", list, item);
    }
    if (b >= n_views)
      fail("--views '{}': view {} is out of range (the split has {} views, 0-{})", list, b, n_views,
           n_views - 1);
    for (int i = a; i <= b; ++i) v.push_back(i);
  }
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

Crop parse_crop(const std::string& s) {
  Crop c;
  if (trim(s).empty()) return c;
  const auto parts = split(s, ',');
  if (parts.size() != 4) fail("--crop '{}': expected X,Y,W,H (4 integers), got {} fields", s, parts.size());
  c.x = parse_uint(trim(parts[0]), "--crop", s);
  c.y = parse_uint(trim(parts[1]), "--crop", s);
  c.w = parse_uint(trim(parts[2]), "--crop", s);
  c.h = parse_uint(trim(parts[3]), "--crop", s);
  if (c.w < 1 || c.h < 1) fail("--crop '{}': width and height must be at least 1", s);
  return c;
}

Crop resolve_crop(const Crop& c, int width, int height) {
  if (c.full()) return Crop{0, 0, width, height};
  if (c.x + c.w > width || c.y + c.h > height)
    fail("--crop {},{},{},{}: the window reaches ({}, {}) but the image is {}x{}", c.x, c.y, c.w, c.h,
         c.x + c.w, c.y + c.h, width, height);
  return c;
}

}  // namespace spikenerf::render
