// The paper's contrast test (section 3, Figure 4e): the contrast of a Landolt C
// rises step by step until the person sees which way it opens. Each step shows
// the C at a new random orientation and takes one answer; the test ends at the
// first two correct answers in a row (chance 1/n^2), and the threshold is the
// lower of those two contrasts.
#pragma once

#include <cstdint>

#include "engine/core/map_set.h"

namespace catra {

class AscendingContrast {
 public:
  static constexpr double kStartContrast = 0.005;
  static constexpr double kStepFactor = 1.2;

  double contrast() const { return contrast_; }
  // Tells the answer at the contrast really shown.
  void tell(double shown_contrast, bool correct);
  bool done() const { return done_; }
  Estimate threshold() const;

 private:
  double contrast_ = kStartContrast;
  double previous_correct_ = -1.0;  // contrast of a correct answer just before, or -1
  double threshold_ = 1.0;
  bool done_ = false;
};

}  // namespace catra
