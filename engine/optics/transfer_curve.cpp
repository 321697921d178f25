#include "engine/optics/transfer_curve.h"

#include <algorithm>
#include <cmath>

namespace catra {

TransferCurve::TransferCurve(const Prototype& p)
    : max_code_((1 << p.bit_depth) - 1), black_(1.0 / p.contrast_ratio), gamma_(p.gamma) {}

double TransferCurve::luminance_rel(int code) const {
  const double v = static_cast<double>(code) / max_code_;
  return black_ + (1.0 - black_) * std::pow(v, gamma_);
}

int TransferCurve::nearest_code(double target) const {
  if (target <= black_) return 0;
  if (target >= 1.0) return max_code_;
  // Invert the curve, then settle between the two neighbouring codes.
  const double v = std::pow((target - black_) / (1.0 - black_), 1.0 / gamma_);
  const int lo = std::clamp(static_cast<int>(std::floor(v * max_code_)), 0, max_code_);
  const int hi = std::min(lo + 1, max_code_);
  return (target - luminance_rel(lo) <= luminance_rel(hi) - target) ? lo : hi;
}

}  // namespace catra
