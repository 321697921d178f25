#include "engine/procedures/bayes_eye_offset.h"

#include <algorithm>
#include <cmath>

namespace catra {

void EyeOffsetModel::tell(const Trial& trial) {
  if (!trial.response.realigned) return;
  // The person re-centred before answering: at the moment it was shown.
  ++realignments_;
  last_realign_s_ = std::max(last_realign_s_, trial.session_time_s - trial.response.response_time_s);
}

double EyeOffsetModel::drift_mm_per_sqrt_min() const {
  if (realignments_ == 0 || last_realign_s_ <= 0.0) return 0.0;
  const double r = kRealignThresholdMm;
  // Mean exit time of the disc r^2 / (2 D^2) (header).
  return std::sqrt(realignments_ * r * r / (2.0 * last_realign_s_ / 60.0));
}

double EyeOffsetModel::offset_sd_mm(double t_s) const {
  const double d = drift_mm_per_sqrt_min();
  if (d <= 0.0) return 0.0;
  const double minutes = std::max(0.0, t_s - last_realign_s_) / 60.0;
  const double r = kRealignThresholdMm;
  return std::sqrt(std::min(d * d * minutes, r * r / 4.0));
}

}  // namespace catra
