// An adjustment staircase: the method of adjustment as a person does it, one
// step per answer. The value moves against each answer ("too high" steps it
// down, "too low" up) within bounds; each reversal of direction halves the
// step down to a floor; it ends after a number of reversals or steps. The
// estimate is the mean of the last reversal values, and its standard error
// their SD over the root of their number (with the final step as a floor, the
// resolution the adjustment reached).
//
// Values may be in any unit; a caller adjusting a luminance ratio works in log
// units so steps are relative.
#pragma once

#include <vector>

namespace catra::planner {

struct StaircaseOptions {
  double start = 0.0;
  double initial_step = 0.2;
  double min_step = 0.02;
  double lower = -1e300;
  double upper = 1e300;
  int reversals_to_stop = 6;  // end after this many reversals ...
  int max_steps = 40;         // ... or this many answers
  int reversals_averaged = 4; // the estimate averages this many last reversals
};

class Staircase {
 public:
  explicit Staircase(StaircaseOptions options);

  // The value to show next.
  double current() const { return value_; }
  // Tells the answer at the value really shown: `too_high` moves it down.
  void tell(double shown_value, bool too_high);
  bool done() const;

  double estimate() const;
  double standard_error() const;
  int steps() const { return steps_; }
  int reversals() const { return static_cast<int>(reversal_values_.size()); }
  // True when the last answers pushed it against a bound it could not pass.
  bool pinned_at_lower() const { return pinned_lower_; }
  bool pinned_at_upper() const { return pinned_upper_; }

 private:
  StaircaseOptions o_;
  double value_;
  double step_;
  int steps_ = 0;
  int last_direction_ = 0;  // -1 down, +1 up
  bool pinned_lower_ = false;
  bool pinned_upper_ = false;
  std::vector<double> reversal_values_;
  std::vector<double> shown_;
};

}  // namespace catra::planner
