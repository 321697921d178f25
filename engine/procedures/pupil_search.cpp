#include "engine/procedures/pupil_search.h"

#include <cmath>

namespace catra {

void PupilSearch::tell(bool seen, double shown_mm) {
  switch (stage_) {
    case Stage::kCoarseUp:
      if (seen) {
        last_seen_mm_ = shown_mm;
        r_mm_ += kCoarseStepMm;
        if (r_mm_ > kMaxMm) {
          first_unseen_mm_ = kMaxMm;
          stage_ = Stage::kDone;
        }
      } else {
        first_unseen_mm_ = shown_mm;
        r_mm_ -= kFineStepMm;
        stage_ = Stage::kFineDown;
      }
      break;
    case Stage::kFineDown:
      if (seen) {
        last_seen_mm_ = shown_mm;
        r_mm_ += kFineStepMm;
        stage_ = Stage::kFineUp;
      } else {
        first_unseen_mm_ = shown_mm;
        r_mm_ -= kFineStepMm;
        if (r_mm_ < kFineStepMm) {
          last_seen_mm_ = 0.0;
          stage_ = Stage::kDone;
        }
      }
      break;
    case Stage::kFineUp:
      if (seen) {
        last_seen_mm_ = shown_mm;
        r_mm_ += kFineStepMm;
        if (r_mm_ > kMaxMm) stage_ = Stage::kDone;
      } else {
        first_unseen_mm_ = shown_mm;
        stage_ = Stage::kDone;
      }
      break;
    case Stage::kDone:
      break;
  }
}

Estimate PupilSearch::estimate() const {
  const double step = first_unseen_mm_ - last_seen_mm_;
  return {0.5 * (last_seen_mm_ + first_unseen_mm_),
          std::sqrt(step * step / 12.0 + kJudgementSdMm * kJudgementSdMm)};
}

}  // namespace catra
