#include "render/image_compare.h"

#include <cmath>
#include <limits>
#include <vector>

namespace catra::render {
namespace {

double srgb_code(float linear, float scale) {
  const double v = std::clamp(static_cast<double>(linear) * scale, 0.0, 1.0);
  const double e = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return std::round(e * 255.0);
}

}  // namespace

Result<Similarity> compare_views(const Image& a, const Image& b, double exposure_stops) {
  if (a.width != b.width || a.height != b.height) {
    return Error{"the images differ in size: " + std::to_string(a.width) + " x " + std::to_string(a.height) + " and " +
                 std::to_string(b.width) + " x " + std::to_string(b.height)};
  }
  const int w = a.width, h = a.height;
  if (w < 11 || h < 11) return Error{"the images are smaller than SSIM's 11 x 11 window"};
  const float scale = static_cast<float>(std::exp2(exposure_stops));
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<double> ya(n), yb(n);
  double se = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    double ca[3], cb[3];
    for (int c = 0; c < 3; ++c) {
      ca[c] = srgb_code(a.rgb[k * 3 + c], scale);
      cb[c] = srgb_code(b.rgb[k * 3 + c], scale);
      se += (ca[c] - cb[c]) * (ca[c] - cb[c]);
    }
    ya[k] = 0.299 * ca[0] + 0.587 * ca[1] + 0.114 * ca[2];
    yb[k] = 0.299 * cb[0] + 0.587 * cb[1] + 0.114 * cb[2];
  }
  Similarity s;
  const double mse = se / (3.0 * static_cast<double>(n));
  s.psnr_db = mse == 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(255.0 * 255.0 / mse);
  // Separable Gaussian window, normalised.
  double g[11], gs = 0.0;
  for (int i = 0; i < 11; ++i) gs += (g[i] = std::exp(-0.5 * (i - 5) * (i - 5) / (1.5 * 1.5)));
  for (double& v : g) v /= gs;
  auto blur = [&](const std::vector<double>& in) {
    // Valid region only: output (w - 10) x (h - 10).
    std::vector<double> tmp(static_cast<std::size_t>(w - 10) * h), out(static_cast<std::size_t>(w - 10) * (h - 10));
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w - 10; ++x) {
        double acc = 0.0;
        for (int i = 0; i < 11; ++i) acc += g[i] * in[static_cast<std::size_t>(y) * w + x + i];
        tmp[static_cast<std::size_t>(y) * (w - 10) + x] = acc;
      }
    }
    for (int y = 0; y < h - 10; ++y) {
      for (int x = 0; x < w - 10; ++x) {
        double acc = 0.0;
        for (int i = 0; i < 11; ++i) acc += g[i] * tmp[static_cast<std::size_t>(y + i) * (w - 10) + x];
        out[static_cast<std::size_t>(y) * (w - 10) + x] = acc;
      }
    }
    return out;
  };
  std::vector<double> aa(n), bb(n), ab(n);
  for (std::size_t k = 0; k < n; ++k) {
    aa[k] = ya[k] * ya[k];
    bb[k] = yb[k] * yb[k];
    ab[k] = ya[k] * yb[k];
  }
  const auto ma = blur(ya), mb = blur(yb), saa = blur(aa), sbb = blur(bb), sab = blur(ab);
  const double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  double sum = 0.0;
  for (std::size_t k = 0; k < ma.size(); ++k) {
    const double va = saa[k] - ma[k] * ma[k], vb = sbb[k] - mb[k] * mb[k], cov = sab[k] - ma[k] * mb[k];
    sum += ((2 * ma[k] * mb[k] + c1) * (2 * cov + c2)) / ((ma[k] * ma[k] + mb[k] * mb[k] + c1) * (va + vb + c2));
  }
  s.ssim = sum / static_cast<double>(ma.size());
  return s;
}

}  // namespace catra::render
