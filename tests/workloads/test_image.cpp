// Image I/O and metrics.
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/io/image.hpp"

#include <gtest/gtest.h>

#include "tests/workloads/temp_dirs.hpp"
#include <unistd.h>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
using namespace spikenerf;

namespace {

std::string temp_dir(const std::string& tag) { return spikenerf::testing::temp_dir("spikenerf_img", tag, true); }

Image pattern(int w, int h, int c, unsigned seed) {
  Image img(w, h, c);
  uint32_t s = seed;
  for (auto& v : img.pixels) {
    s = s * 1664525u + 1013904223u;
    v = static_cast<float>((s >> 8) & 0xffff) / 65535.f;
  }
  return img;
}

// SSIM straight from the definition: a 2-D Gaussian window summed directly at every valid
// position (the library uses a separable filter).
double ssim_reference(const Image& a, const Image& b) {
  const int n = 11;
  double g[n][n], sum = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) sum += g[y][x] = std::exp(-((x - 5) * (x - 5) + (y - 5) * (y - 5)) / (2 * 1.5 * 1.5));
  double total = 0;
  for (int c = 0; c < 3; ++c) {
    double s = 0;
    int count = 0;
    for (int y0 = 0; y0 + n <= a.height; ++y0)
      for (int x0 = 0; x0 + n <= a.width; ++x0) {
        double mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
        for (int y = 0; y < n; ++y)
          for (int x = 0; x < n; ++x) {
            const double w = g[y][x] / sum, p = a.at(x0 + x, y0 + y, c), q = b.at(x0 + x, y0 + y, c);
            mx += w * p;
            my += w * q;
            xx += w * p * p;
            yy += w * q * q;
            xy += w * p * q;
          }
        const double c1 = 1e-4, c2 = 9e-4;
        s += (2 * mx * my + c1) * (2 * (xy - mx * my) + c2) /
             ((mx * mx + my * my + c1) * (xx - mx * mx + yy - my * my + c2));
        ++count;
      }
    total += s / count;
  }
  return total / 3;
}

}  // namespace

TEST(Image, PsnrOfAConstantOffsetIsExact) {
  const Image a(8, 8, 3, 0.5f), b(8, 8, 3, 0.6f);
  EXPECT_NEAR(psnr(a, b), 20.0, 1e-5);  // MSE 0.01
  EXPECT_TRUE(std::isinf(psnr(a, a)));
  // Alpha is ignored: only the first three channels count.
  Image c(8, 8, 4, 0.5f), d(8, 8, 4, 0.5f);
  for (int p = 0; p < 64; ++p) d.pixels[4 * static_cast<size_t>(p) + 3] = 0.f;
  EXPECT_TRUE(std::isinf(psnr(c, d)));
  EXPECT_THROW(psnr(a, Image(8, 7, 3)), Error);
}

TEST(Image, SsimMatchesItsDefinition) {
  // Constant images: variances vanish, SSIM = (2 mu_x mu_y + C1) / (mu_x^2 + mu_y^2 + C1).
  EXPECT_NEAR(ssim(Image(16, 16, 3, 0.5f), Image(16, 16, 3, 0.6f)), (0.6 + 1e-4) / (0.61 + 1e-4), 1e-6);
  const Image a = pattern(23, 19, 3, 1);
  EXPECT_NEAR(ssim(a, a), 1.0, 1e-12);
  Image b = a;
  for (size_t i = 0; i < b.pixels.size(); ++i) b.pixels[i] = 0.7f * a.pixels[i] + 0.3f * pattern(23, 19, 3, 2).pixels[i];
  const double s = ssim(a, b);
  EXPECT_NEAR(s, ssim_reference(a, b), 1e-9);
  EXPECT_GT(s, 0.3);
  EXPECT_LT(s, 0.99);
  // Smaller than the window: still defined, and 1 for equal images.
  EXPECT_NEAR(ssim(crop(a, 0, 0, 6, 6), crop(a, 0, 0, 6, 6)), 1.0, 1e-12);
}

TEST(Image, PngRoundTripKeepsStraightAlphaAnd8BitValues) {
  const std::string d = temp_dir("png");
  Image img(5, 3, 4);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      img.at(x, y, 0) = 0.8f;
      img.at(x, y, 1) = x / 4.f;
      img.at(x, y, 2) = 1.5f;  // clamps to 255
      img.at(x, y, 3) = y / 2.f;
    }
  write_png(d + "/a.png", img);
  const Image r = read_image(d + "/a.png");
  ASSERT_EQ(r.width, 5);
  ASSERT_EQ(r.height, 3);
  ASSERT_EQ(r.channels, 4);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      // Not premultiplied: rgb is kept even where alpha is 0 or 0.5.
      EXPECT_FLOAT_EQ(r.at(x, y, 0), 204 / 255.f);
      EXPECT_FLOAT_EQ(r.at(x, y, 1), quantize_u8(x / 4.f) / 255.f);
      EXPECT_FLOAT_EQ(r.at(x, y, 2), 1.f);
      EXPECT_FLOAT_EQ(r.at(x, y, 3), quantize_u8(y / 2.f) / 255.f);
    }
  // Same image, same bytes; nothing temporary left.
  write_png(d + "/b.png", img);
  EXPECT_EQ(read_file(d + "/a.png"), read_file(d + "/b.png"));
  write_exr(d + "/c.exr", img);
  const Image e = read_image(d + "/c.exr");
  EXPECT_FLOAT_EQ(e.at(3, 1, 1), 0.75f);
  EXPECT_FLOAT_EQ(e.at(3, 1, 2), 1.5f);  // float keeps the unclamped value
  for (const auto& f : fs::directory_iterator(d)) EXPECT_EQ(f.path().filename().string().find(".tmp."), std::string::npos);
}

TEST(Image, QuantizeRule) {
  EXPECT_EQ(quantize_u8(-1.f), 0);
  EXPECT_EQ(quantize_u8(std::nanf("")), 0);
  EXPECT_EQ(quantize_u8(0.5f), 128);  // round half away from zero: 127.5 -> 128
  EXPECT_EQ(quantize_u8(1.f / 255), 1);
  EXPECT_EQ(quantize_u8(2.f), 255);
}

TEST(Image, ReadRejectsMissingAndGarbage) {
  const std::string d = temp_dir("bad");
  try {
    read_image(d + "/none.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none.png"), std::string::npos);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  auto message = [](const std::string& path) {
    try {
      read_image(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  write_file_atomic(d + "/junk.png", std::string("\x89PNG\r\n\x1a\n garbage", 17));
  EXPECT_NE(message(d + "/junk.png").find("junk.png: offset 8: PNG"), std::string::npos) << message(d + "/junk.png");
  // Truncated and bit-flipped copies of a real PNG: caught before libpng (which would print
  // its own line on stderr), with the offset.
  write_png(d + "/ok.png", Image(16, 16, 4, 0.3f));
  const std::string good = read_file(d + "/ok.png");
  write_file_atomic(d + "/cut.png", good.substr(0, good.size() / 2));
  EXPECT_NE(message(d + "/cut.png").find("truncated"), std::string::npos) << message(d + "/cut.png");
  std::string flipped = good;
  flipped[flipped.size() - 20] ^= 0x10;  // inside the last IDAT
  write_file_atomic(d + "/flip.png", flipped);
  EXPECT_NE(message(d + "/flip.png").find("bad CRC"), std::string::npos) << message(d + "/flip.png");
  EXPECT_EQ(message(d + "/ok.png"), "accepted");
  // A write into a missing folder fails cleanly.
  EXPECT_THROW(write_png(d + "/no/such/dir/x.png", Image(2, 2, 3)), Error);
}

TEST(Image, CompositeDownscaleCrop) {
  Image rgba(4, 2, 4);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y) {
      rgba.at(x, y, 0) = 0.2f;
      rgba.at(x, y, 1) = 0.4f;
      rgba.at(x, y, 2) = 0.6f;
      rgba.at(x, y, 3) = x / 3.f;
    }
  const Image c = composite_over(rgba, 1.f);
  ASSERT_EQ(c.channels, 3);
  EXPECT_FLOAT_EQ(c.at(0, 0, 0), 1.f);   // alpha 0: background
  EXPECT_FLOAT_EQ(c.at(3, 1, 2), 0.6f);  // alpha 1: the colour
  EXPECT_NEAR(c.at(1, 0, 0), 0.2f / 3 + 2.f / 3, 1e-6);
  const Image s = downscale_area(c, 2);
  ASSERT_EQ(s.width, 2);
  ASSERT_EQ(s.height, 1);
  EXPECT_NEAR(s.at(0, 0, 0), (c.at(0, 0, 0) + c.at(1, 0, 0) + c.at(0, 1, 0) + c.at(1, 1, 0)) / 4, 1e-6);
  EXPECT_THROW(downscale_area(c, 3), Error);
  EXPECT_THROW(downscale_area(c, 0), Error);
  const Image k = crop(c, 1, 1, 2, 1);
  EXPECT_EQ(k.width, 2);
  EXPECT_FLOAT_EQ(k.at(1, 0, 1), c.at(2, 1, 1));
  EXPECT_THROW(crop(c, 3, 0, 2, 1), Error);
  EXPECT_THROW(crop(c, 0, 0, 0, 1), Error);
}
