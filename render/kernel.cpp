#include "render/kernel.h"

namespace catra::render {

double Kernel::sum() const {
  double s = 0.0;
  for (float v : w) s += v;
  return s;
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

}  // namespace catra::render
