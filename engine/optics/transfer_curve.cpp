#include "engine/optics/transfer_curve.h"

#include <algorithm>
#include <cmath>

namespace catra {

namespace {

// Every code's level of a measured curve, linear between its knots. The
// prototype's rules (strictly increasing codes and luminances, code 0 to the
// top code) make the levels strictly increasing.
std::vector<double> table_levels(const std::vector<TransferKnot>& knots, int max_code) {
  std::vector<double> levels(static_cast<std::size_t>(max_code) + 1);
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const TransferKnot& a = knots[k];
    const TransferKnot& b = knots[k + 1];
    for (int code = a.code; code < b.code; ++code) {
      const double w = static_cast<double>(code - a.code) / (b.code - a.code);
      levels[static_cast<std::size_t>(code)] = a.luminance_rel + w * (b.luminance_rel - a.luminance_rel);
    }
  }
  levels.back() = knots.back().luminance_rel;
  return levels;
}

}  // namespace

TransferCurve::TransferCurve(const Prototype& p) : TransferCurve(p.bit_depth, p.contrast_ratio, p.gamma, p.transfer_curve) {}

TransferCurve TransferCurve::near_layer(const Prototype& p) {
  if (!p.near_curve) return TransferCurve(p);
  return TransferCurve(p.bit_depth, p.near_curve->contrast_ratio, p.near_curve->gamma, p.near_curve->transfer_curve);
}

TransferCurve::TransferCurve(int bit_depth, double contrast_ratio, double gamma, const std::vector<TransferKnot>& table)
    : max_code_((1 << bit_depth) - 1), black_(1.0 / contrast_ratio), gamma_(gamma) {
  if (!table.empty()) {
    CATRA_CHECK(table.front().code == 0 && table.back().code == max_code_,
                "a transfer_curve runs from code 0 to the top code");
    table_levels_rel_ = table_levels(table, max_code_);
    black_ = table_levels_rel_.front();
  }
}

double TransferCurve::luminance_rel(int code) const {
  if (!table_levels_rel_.empty()) return table_levels_rel_[static_cast<std::size_t>(code)];
  const double v = static_cast<double>(code) / max_code_;
  return black_ + (1.0 - black_) * std::pow(v, gamma_);
}

int TransferCurve::nearest_code(double target) const {
  if (target <= black_) return 0;
  if (target >= 1.0) return max_code_;
  if (!table_levels_rel_.empty()) {
    // The first level at or above the target, or the one below it if nearer.
    const auto above = std::lower_bound(table_levels_rel_.begin(), table_levels_rel_.end(), target);
    const int hi = static_cast<int>(above - table_levels_rel_.begin());
    const int lo = std::max(hi - 1, 0);
    return (target - luminance_rel(lo) <= luminance_rel(hi) - target) ? lo : hi;
  }
  // Invert the curve, then settle between the two neighbouring codes.
  const double v = std::pow((target - black_) / (1.0 - black_), 1.0 / gamma_);
  const int lo = std::clamp(static_cast<int>(std::floor(v * max_code_)), 0, max_code_);
  const int hi = std::min(lo + 1, max_code_);
  return (target - luminance_rel(lo) <= luminance_rel(hi) - target) ? lo : hi;
}

}  // namespace catra
