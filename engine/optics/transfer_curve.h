// A display layer's transfer curve: code value to relative linear luminance
// (prototypes.md, "Luminance"), with 2^bit_depth codes. By default gamma
// between the black level 1/contrast_ratio and 1; a prototype with a measured
// `transfer_curve` (Prototype::transfer_curve, from `catra calibrate`) uses
// that table instead, linear between its knots. The shown luminance is always
// one of these levels; `nearest_level` says which.
#pragma once

#include <vector>

#include "engine/optics/prototype.h"

namespace catra {

class TransferCurve {
 public:
  // The far layer's curve (the prototype's `gamma` / `transfer_curve`).
  explicit TransferCurve(const Prototype& p);
  // The near layer's: its own curve when the prototype has one, else the far's.
  static TransferCurve near_layer(const Prototype& p);
  int max_code() const { return max_code_; }
  double black_level() const { return black_; }
  // Luminance of a code value, relative to full white.
  double luminance_rel(int code) const;
  // The code whose luminance is nearest to `luminance_rel` (ties to the lower).
  int nearest_code(double target_rel) const;
  double nearest_level(double target_rel) const { return luminance_rel(nearest_code(target_rel)); }

 private:
  TransferCurve(int bit_depth, double contrast_ratio, double gamma, const std::vector<TransferKnot>& table);
  int max_code_;
  double black_;
  double gamma_;
  // A measured curve's level for every code (empty for the gamma curve): at
  // most 65536 doubles, so that nearest_code is a binary search over the very
  // values luminance_rel returns and stays exact.
  std::vector<double> table_levels_rel_;
};

}  // namespace catra
