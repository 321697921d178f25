#include "engine/procedures/ascending_contrast.h"

#include <algorithm>

namespace catra {

void AscendingContrast::tell(double shown, bool correct) {
  if (done_) return;
  if (correct && previous_correct_ >= 0.0) {
    threshold_ = previous_correct_;
    done_ = true;
    return;
  }
  previous_correct_ = correct ? shown : -1.0;
  if (shown >= 1.0 && !correct) {
    threshold_ = 1.0;
    done_ = true;
    return;
  }
  contrast_ = std::min(1.0, std::max(shown, contrast_) * kStepFactor);
}

Estimate AscendingContrast::threshold() const {
  // One step of the ladder is the resolution of the method.
  return {threshold_, threshold_ * (kStepFactor - 1.0)};
}

}  // namespace catra
