#pragma once
// Images and the image metrics every report uses.
//
// An Image is `width x height x channels` floats, row-major, channels interleaved:
// pixel (x, y) channel c is `pixels[(y * width + x) * channels + c]`. Values are nominally in
// [0, 1]; nothing clamps them except the 8-bit writer.
//
// 8-bit quantisation is one rule everywhere: q = round(clamp(v, 0, 1) * 255), read back as
// q / 255. Files are written atomically (a temporary file in the same folder, renamed).
#include <string>
#include <vector>

namespace spikenerf {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;

  Image() = default;
  Image(int w, int h, int c, float fill = 0.f);
  float& at(int x, int y, int c) { return pixels[(static_cast<size_t>(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(static_cast<size_t>(y) * width + x) * channels + c]; }
  bool empty() const { return pixels.empty(); }
};

// The 8-bit rule above, for one value.
unsigned char quantize_u8(float v);

// PNG, 8 or 16 bit, 1..4 channels; values come back as q / (2^bits - 1). Fails with the path
// and OIIO's reason when the file is missing or not a readable image.
Image read_image(const std::string& path);
// PNG, 8-bit, 1, 3 or 4 channels (4 = straight, not premultiplied, alpha as nerf_synthetic).
// The same image gives byte-identical files.
void write_png(const std::string& path, const Image& img);
// OpenEXR, 32-bit float, any channel count <= 4 (R, G, B, A).
void write_exr(const std::string& path, const Image& img);

// RGBA (straight alpha) over a constant background: rgb * a + bg * (1 - a). Returns RGB.
// An RGB image is returned unchanged.
Image composite_over(const Image& rgba, float background = 1.f);
// Box (area) filter by an integer factor k; width and height must be multiples of k.
Image downscale_area(const Image& img, int k);
// Window [x, x+w) x [y, y+h); fails when it is not inside the image.
Image crop(const Image& img, int x, int y, int w, int h);

// PSNR in dB over the first min(3, channels) channels with peak 1: -10 log10(MSE).
// Returns +infinity for identical images. Sizes and channel counts must match.
double psnr(const Image& a, const Image& b);
// SSIM (Wang et al. 2004) with an 11x11 Gaussian window, sigma 1.5, C1 = 0.01^2,
// C2 = 0.03^2 on [0, 1] values, over the valid region (no padding), averaged over the first
// min(3, channels) channels. Images smaller than 11 pixels use the largest odd window that
// fits (the same truncated Gaussian, renormalised).
double ssim(const Image& a, const Image& b);

}  // namespace spikenerf
