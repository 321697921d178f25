#include "planner/staircase.h"

#include <algorithm>
#include <cmath>

namespace catra::planner {

Staircase::Staircase(StaircaseOptions options)
    : o_(options), value_(std::clamp(options.start, options.lower, options.upper)), step_(options.initial_step) {}

void Staircase::tell(double shown, bool too_high) {
  ++steps_;
  shown_.push_back(shown);
  const int direction = too_high ? -1 : +1;
  if (last_direction_ != 0 && direction != last_direction_) {
    reversal_values_.push_back(shown);
    step_ = std::max(o_.min_step, 0.5 * step_);
  }
  last_direction_ = direction;
  const double next = shown + direction * step_;
  pinned_lower_ = next < o_.lower && too_high;
  pinned_upper_ = next > o_.upper && !too_high;
  value_ = std::clamp(next, o_.lower, o_.upper);
}

bool Staircase::done() const {
  if (reversals() >= o_.reversals_to_stop || steps_ >= o_.max_steps) return true;
  // Pinned at a bound for several answers running: the match lies beyond it.
  if (steps_ >= 4 && (pinned_lower_ || pinned_upper_)) {
    const std::size_t n = shown_.size();
    return shown_[n - 1] == shown_[n - 2] && shown_[n - 2] == shown_[n - 3];
  }
  return false;
}

double Staircase::estimate() const {
  if (reversal_values_.empty()) return shown_.empty() ? value_ : shown_.back();
  const int k = std::min<int>(o_.reversals_averaged, reversals());
  double sum = 0.0;
  for (int i = reversals() - k; i < reversals(); ++i) sum += reversal_values_[i];
  return sum / k;
}

double Staircase::standard_error() const {
  const int k = std::min<int>(o_.reversals_averaged, reversals());
  double se = step_;  // the resolution reached
  if (k >= 2) {
    const double m = estimate();
    double ss = 0.0;
    for (int i = reversals() - k; i < reversals(); ++i) ss += (reversal_values_[i] - m) * (reversal_values_[i] - m);
    se = std::max(se / 2.0, std::sqrt(ss / (k - 1)) / std::sqrt(static_cast<double>(k)));
  } else if (k < 2) {
    se = std::max(step_, o_.initial_step);
  }
  return se;
}

}  // namespace catra::planner
