#pragma once
// Frames: the rays of a view window (dataset cameras, nerf-pytorch get_rays) and the images a
// render writes (colour, depth, difference).
#include "sim/render/parse.hpp"
#include "sim/render/renderer.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/image.hpp"

#include <vector>

namespace spikenerf::render {

// Rays of the window `c` (already resolved) of view `view`, row-major; pixel ids refer to the
// full frame so a crop renders exactly the pixels of the full render.
std::vector<RayIn> window_rays(const dataset::Camera& cam, uint32_t view, const Crop& c);

Image color_image(const std::vector<Pixel>& px, int w, int h);
// (depth − near)/(far − near), grey.
Image depth_image(const std::vector<Pixel>& px, int w, int h, double near, double far);
// |a − b| × gain per channel, RGB; the gain makes small errors visible.
Image diff_image(const Image& a, const Image& b, float gain);

}  // namespace spikenerf::render
