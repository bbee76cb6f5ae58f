#include "sim/render/frame.hpp"

#include "workloads/io/error.hpp"

#include <algorithm>
#include <cmath>

namespace spikenerf::render {

std::vector<RayIn> window_rays(const dataset::Camera& cam, uint32_t view, const Crop& c) {
  if (cam.width < 1 || cam.height < 1 || !(cam.focal > 0) || !std::isfinite(cam.focal))
    fail("view {}: degenerate camera ({}x{}, focal {})", view, cam.width, cam.height, cam.focal);
  const Crop w = resolve_crop(c, cam.width, cam.height);
  std::vector<RayIn> rays(static_cast<size_t>(w.w) * w.h);
  for (int j = 0; j < w.h; ++j)
    for (int i = 0; i < w.w; ++i) {
      RayIn& r = rays[static_cast<size_t>(j) * w.w + i];
      dataset::get_ray(cam, w.x + i, w.y + j, r.o, r.d);
      r.view = view;
      r.pixel = static_cast<uint32_t>((w.y + j) * cam.width + (w.x + i));
    }
  return rays;
}

Image color_image(const std::vector<Pixel>& px, int w, int h) {
  Image img(w, h, 3);
  for (size_t p = 0; p < px.size() && p < static_cast<size_t>(w) * h; ++p)
    for (int c = 0; c < 3; ++c) img.pixels[3 * p + c] = static_cast<float>(px[p].rgb[c]);
  return img;
}

Image depth_image(const std::vector<Pixel>& px, int w, int h, double near, double far) {
  Image img(w, h, 1);
  for (size_t p = 0; p < px.size() && p < static_cast<size_t>(w) * h; ++p)
    img.pixels[p] = static_cast<float>(std::clamp((px[p].depth - near) / (far - near), 0.0, 1.0));
  return img;
}

Image diff_image(const Image& a, const Image& b, float gain) {
  if (a.width != b.width || a.height != b.height) fail("diff image: sizes {}x{} and {}x{} differ", a.width, a.height, b.width, b.height);
  Image d(a.width, a.height, 3);
  const size_t n = static_cast<size_t>(a.width) * a.height;
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) {
      const float x = a.pixels[p * a.channels + std::min(c, a.channels - 1)];
      const float y = b.pixels[p * b.channels + std::min(c, b.channels - 1)];
      d.pixels[3 * p + c] = std::fabs(x - y) * gain;
    }
  return d;
}

}  // namespace spikenerf::render
