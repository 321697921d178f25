// A convolution kernel on the render's pixel grid: a square of odd side
// centred on pixel (radius, radius), rows going down the visual field.
#pragma once

#include <vector>

namespace catra::render {

struct Kernel {
  int radius = 0;           // side = 2 radius + 1
  std::vector<float> w;     // row-major

  int side() const { return 2 * radius + 1; }
  float& at(int dx, int dy) { return w[static_cast<std::size_t>((dy + radius) * side() + (dx + radius))]; }
  float at(int dx, int dy) const { return w[static_cast<std::size_t>((dy + radius) * side() + (dx + radius))]; }
  double sum() const;
  static Kernel zeros(int radius);
  static Kernel identity();
};

}  // namespace catra::render
