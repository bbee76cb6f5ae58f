#include "workloads/io/image.hpp"

#include "workloads/io/error.hpp"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace spikenerf {
namespace {

// OIIO messages can span lines; errors here are one line.
std::string one_line(std::string s) {
  for (auto& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? "unknown OpenImageIO error" : s;
}

// Unique per process and call, so threads writing into one folder never share a temp name.
std::string temp_name(const std::string& path) {
  static std::atomic<uint64_t> counter{0};
  return fmt::format("{}.tmp.{}.{}", path, ::getpid(), counter.fetch_add(1));
}

void check_same(const Image& a, const Image& b, const char* what) {
  if (a.width != b.width || a.height != b.height || a.channels != b.channels)
    fail("{}: images differ in shape ({}x{}x{} vs {}x{}x{})", what, a.width, a.height, a.channels, b.width,
         b.height, b.channels);
  if (a.empty()) fail("{}: empty images", what);
}

// `format` is an OIIO format name; the temp file has no image extension, so OIIO is told.
template <typename T>
void write_atomic(const std::string& path, const char* format, const Image& img, OIIO::TypeDesc file_type,
                  OIIO::TypeDesc mem_type, const T* data) {
  const std::string tmp = temp_name(path);
  auto out = OIIO::ImageOutput::create(format);
  if (!out) fail("{}: cannot create a {} writer: {}", path, format, one_line(OIIO::geterror()));
  OIIO::ImageSpec spec(img.width, img.height, img.channels, file_type);
  if (img.channels == 4) {
    spec.alpha_channel = 3;
    // Straight alpha in and out, as nerf_synthetic stores it: OIIO must not premultiply.
    spec.attribute("oiio:UnassociatedAlpha", 1);
  }
  if (!out->open(tmp, spec)) fail("{}: cannot open for writing: {}", tmp, one_line(out->geterror()));
  const bool ok = out->write_image(mem_type, data);
  const bool closed = out->close();
  if (!ok || !closed) {
    const std::string why = one_line(out->geterror());
    std::remove(tmp.c_str());
    fail("{}: write failed: {}", tmp, why);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    fail("{}: cannot rename into place", path);
  }
}

// Normalised 1-D Gaussian of odd size n, sigma 1.5 (the separable SSIM window).
std::vector<double> gaussian_window(int n) {
  std::vector<double> g(static_cast<size_t>(n));
  const double c = (n - 1) / 2.0, s = 1.5;
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += g[static_cast<size_t>(i)] = std::exp(-(i - c) * (i - c) / (2 * s * s));
  for (auto& v : g) v /= sum;
  return g;
}

// Valid-region separable filter of one channel.
std::vector<double> filter_valid(const std::vector<double>& x, int w, int h, const std::vector<double>& g) {
  const int n = static_cast<int>(g.size()), ow = w - n + 1, oh = h - n + 1;
  std::vector<double> tmp(static_cast<size_t>(ow) * h), out(static_cast<size_t>(ow) * oh);
  for (int y = 0; y < h; ++y)
    for (int x0 = 0; x0 < ow; ++x0) {
      double s = 0;
      for (int k = 0; k < n; ++k) s += g[static_cast<size_t>(k)] * x[static_cast<size_t>(y) * w + x0 + k];
      tmp[static_cast<size_t>(y) * ow + x0] = s;
    }
  for (int y0 = 0; y0 < oh; ++y0)
    for (int x0 = 0; x0 < ow; ++x0) {
      double s = 0;
      for (int k = 0; k < n; ++k) s += g[static_cast<size_t>(k)] * tmp[static_cast<size_t>(y0 + k) * ow + x0];
      out[static_cast<size_t>(y0) * ow + x0] = s;
    }
  return out;
}

uint32_t crc32(const unsigned char* p, size_t n, uint32_t c = 0xffffffffu) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t v = i;
      for (int k = 0; k < 8; ++k) v = (v & 1) ? 0xedb88320u ^ (v >> 1) : v >> 1;
      t[i] = v;
    }
    return t;
  }();
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c;
}

uint32_t be32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

// libpng reports a damaged file on stderr by itself (a second line besides ours), so the
// chunk structure of a PNG is checked first: every chunk inside the file, its CRC right, and
// an IEND at the end. A truncated or bit-flipped file is rejected here with the offset.
void check_png_chunks(const std::string& path, const std::string& bytes) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 8 || std::memcmp(b, sig, 8) != 0) return;  // not a PNG: OIIO decides
  size_t off = 8;
  while (true) {
    if (bytes.size() - off < 12) fail("{}: offset {}: PNG truncated (no IEND chunk)", path, off);
    const uint32_t len = be32(b + off);
    const std::string type(bytes, off + 4, 4);
    if (len > bytes.size() - off - 12)
      fail("{}: offset {}: PNG chunk '{}' of {} bytes runs past the end of the file (truncated)", path, off, type, len);
    if (crc32(b + off + 4, len + 4) ^ 0xffffffffu ^ be32(b + off + 8 + len))
      fail("{}: offset {}: PNG chunk '{}' has a bad CRC (corrupt file)", path, off, type);
    off += 12 + len;
    if (type == "IEND") return;
  }
}

}  // namespace

Image::Image(int w, int h, int c, float fill) : width(w), height(h), channels(c) {
  if (w < 0 || h < 0 || c < 0) fail("image: negative size {}x{}x{}", w, h, c);
  pixels.assign(static_cast<size_t>(w) * h * c, fill);
}

unsigned char quantize_u8(float v) {
  if (!(v > 0.f)) return 0;  // also NaN
  if (v >= 1.f) return 255;
  return static_cast<unsigned char>(std::lround(v * 255.f));
}

Image read_image(const std::string& path) {
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail("{}: cannot open image for reading", path);
    std::ostringstream ss;
    ss << f.rdbuf();
    check_png_chunks(path, ss.str());
  }
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) fail("{}: cannot read image: {}", path, one_line(OIIO::geterror()));
  const OIIO::ImageSpec& s = in->spec();
  if (s.width <= 0 || s.height <= 0 || s.nchannels < 1 || s.nchannels > 4 || s.depth != 1)
    fail("{}: unsupported image {}x{}x{} (expected a 2-D image with 1..4 channels)", path, s.width, s.height,
         s.nchannels);
  if (static_cast<uint64_t>(s.width) * s.height > (1ull << 28)) fail("{}: image {}x{} too large", path, s.width, s.height);
  Image img(s.width, s.height, s.nchannels);
  if (!in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    fail("{}: cannot decode image: {}", path, one_line(in->geterror()));
  in->close();
  for (float v : img.pixels)
    if (!std::isfinite(v)) fail("{}: image has a non-finite pixel value", path);
  return img;
}

void write_png(const std::string& path, const Image& img) {
  if (img.empty() || (img.channels != 1 && img.channels != 3 && img.channels != 4))
    fail("{}: PNG needs 1, 3 or 4 channels and pixels (got {}x{}x{})", path, img.width, img.height, img.channels);
  std::vector<unsigned char> q(img.pixels.size());
  std::transform(img.pixels.begin(), img.pixels.end(), q.begin(), quantize_u8);
  write_atomic(path, "png", img, OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT8, q.data());
}

void write_exr(const std::string& path, const Image& img) {
  if (img.empty() || img.channels < 1 || img.channels > 4)
    fail("{}: EXR needs 1..4 channels and pixels (got {}x{}x{})", path, img.width, img.height, img.channels);
  write_atomic(path, "openexr", img, OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::FLOAT, img.pixels.data());
}

Image composite_over(const Image& rgba, float background) {
  if (rgba.channels == 3) return rgba;
  if (rgba.channels != 4) fail("composite_over: expected RGB or RGBA, got {} channels", rgba.channels);
  Image out(rgba.width, rgba.height, 3);
  const size_t n = static_cast<size_t>(rgba.width) * rgba.height;
  for (size_t p = 0; p < n; ++p) {
    const float a = rgba.pixels[4 * p + 3];
    for (int c = 0; c < 3; ++c) out.pixels[3 * p + c] = rgba.pixels[4 * p + c] * a + background * (1.f - a);
  }
  return out;
}

Image downscale_area(const Image& img, int k) {
  if (k < 1) fail("downscale: factor {} must be >= 1", k);
  if (img.width % k != 0 || img.height % k != 0)
    fail("downscale: factor {} does not divide the image size {}x{}", k, img.width, img.height);
  if (k == 1) return img;
  Image out(img.width / k, img.height / k, img.channels);
  const double inv = 1.0 / (static_cast<double>(k) * k);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < img.channels; ++c) {
        double s = 0;
        for (int dy = 0; dy < k; ++dy)
          for (int dx = 0; dx < k; ++dx) s += img.at(x * k + dx, y * k + dy, c);
        out.at(x, y, c) = static_cast<float>(s * inv);
      }
  return out;
}

Image crop(const Image& img, int x, int y, int w, int h) {
  if (x < 0 || y < 0 || w <= 0 || h <= 0 || x > img.width - w || y > img.height - h)
    fail("crop: window {},{},{},{} is not inside the {}x{} image", x, y, w, h, img.width, img.height);
  Image out(w, h, img.channels);
  for (int r = 0; r < h; ++r)
    std::copy_n(&img.pixels[(static_cast<size_t>(y + r) * img.width + x) * img.channels],
                static_cast<size_t>(w) * img.channels, &out.pixels[static_cast<size_t>(r) * w * img.channels]);
  return out;
}

double psnr(const Image& a, const Image& b) {
  check_same(a, b, "psnr");
  const int nc = std::min(3, a.channels);
  double se = 0;
  const size_t n = static_cast<size_t>(a.width) * a.height;
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < nc; ++c) {
      const double d = static_cast<double>(a.pixels[p * a.channels + c]) - b.pixels[p * b.channels + c];
      se += d * d;
    }
  const double mse = se / (static_cast<double>(n) * nc);
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return -10.0 * std::log10(mse);
}

double ssim(const Image& a, const Image& b) {
  check_same(a, b, "ssim");
  int n = std::min({11, a.width, a.height});
  if (n % 2 == 0) --n;
  const auto g = gaussian_window(n);
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  const int nc = std::min(3, a.channels), w = a.width, h = a.height;
  const size_t np = static_cast<size_t>(w) * h;
  double total = 0;
  for (int c = 0; c < nc; ++c) {
    std::vector<double> x(np), y(np), xx(np), yy(np), xy(np);
    for (size_t p = 0; p < np; ++p) {
      x[p] = a.pixels[p * a.channels + c];
      y[p] = b.pixels[p * b.channels + c];
      xx[p] = x[p] * x[p];
      yy[p] = y[p] * y[p];
      xy[p] = x[p] * y[p];
    }
    const auto mx = filter_valid(x, w, h, g), my = filter_valid(y, w, h, g);
    const auto sxx = filter_valid(xx, w, h, g), syy = filter_valid(yy, w, h, g), sxy = filter_valid(xy, w, h, g);
    double sum = 0;
    for (size_t i = 0; i < mx.size(); ++i) {
      const double vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i], cxy = sxy[i] - mx[i] * my[i];
      sum += ((2 * mx[i] * my[i] + c1) * (2 * cxy + c2)) / ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
    }
    total += sum / static_cast<double>(mx.size());
  }
  return total / nc;
}

}  // namespace spikenerf
