#include "render/kernel.h"

namespace catra::render {

double Kernel::sum() const {
  double s = 0.0;
  for (float v : w) s += v;
  return s;
}

bool Kernel::is_identity() const {
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      if (at(dx, dy) != ((dx == 0 && dy == 0) ? 1.0f : 0.0f)) return false;
    }
  }
  return true;
}

Kernel Kernel::zeros(int radius) {
  Kernel k;
  k.radius = radius;
  k.w.assign(static_cast<std::size_t>(k.side()) * static_cast<std::size_t>(k.side()), 0.0f);
  return k;
}

Kernel Kernel::identity() {
  Kernel k = zeros(0);
  k.w[0] = 1.0f;
  return k;
}

Kernel convolve_kernels(const Kernel& a, const Kernel& b) {
  Kernel out = Kernel::zeros(a.radius + b.radius);
  for (int ay = -a.radius; ay <= a.radius; ++ay) {
    for (int ax = -a.radius; ax <= a.radius; ++ax) {
      const float va = a.at(ax, ay);
      if (va == 0.0f) continue;
      for (int by = -b.radius; by <= b.radius; ++by) {
        for (int bx = -b.radius; bx <= b.radius; ++bx) out.at(ax + bx, ay + by) += va * b.at(bx, by);
      }
    }
  }
  return out;
}

}  // namespace catra::render
