#pragma once
// Parsing of the render command's view list and crop window (DESIGN.md "The command line").
// Bad input is one clear error naming the flag and what was expected.
#include <string>
#include <vector>

namespace spikenerf::render {

// "0-19", "0,5,9", "0-3,7" → sorted unique indices, each < n_views. Empty string = all views.
std::vector<int> parse_views(const std::string& list, int n_views);

// A pixel window of a view. w = h = 0 means the whole frame.
struct Crop {
  int x = 0, y = 0, w = 0, h = 0;
  bool full() const { return w == 0 && h == 0; }
};
// "X,Y,W,H" with X,Y ≥ 0 and W,H ≥ 1; empty string = the whole frame.
Crop parse_crop(const std::string& s);
// Resolves a crop against an image of width × height (full() → the whole image); fails if the
// window does not lie inside the image.
Crop resolve_crop(const Crop& c, int width, int height);

}  // namespace spikenerf::render
