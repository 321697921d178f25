// What strategy bayes knows of where the eye is (issue 11, "Drift"): the
// spread of the eye's offset from the display's axis at each answer, from
// the realignments the session records.
//
// The person's eye wanders as a 2-D random walk, SD D * sqrt(minutes) per
// axis, until the offset reaches the realignment threshold r and the
// reference ring breaks; the person re-centres (offset 0) and the session
// records a realignment on the next answer (eye-model.md 6). The planner
// never sees the offset, only those events. So:
//
//  - D is estimated from how often they come. A 2-D walk with per-axis
//    variance D^2 t leaves a disc of radius r after a mean time r^2 / (2 D^2)
//    (the exit time of Brownian motion from a disc: E|X_t|^2 = 2 D^2 t is a
//    martingale's compensator, so E[tau] = r^2 / (2 D^2)), hence
//    D^2 = k r^2 / (2 T) after k realignments in T minutes (the moment
//    estimate; T runs to the latest one, so that a long calm stretch since
//    does not count as evidence of a slow walk before it has ended).
//  - Until the first realignment there is no evidence of drift: the answers
//    are taken at their cells (sd 0). A person who never loses the ring
//    (drift 0, the cohorts', a human at a chin rest) is modelled as before.
//  - At an answer, the offset since the last re-centring has per-axis
//    variance D^2 (t - t_realigned), at most r^2 / 4 (that of a uniform
//    distribution over the disc the walk has not yet left).
//
// r is the population's 0.3 mm (the person's own is not observed). The
// model uses the spread as a blur of each answer's footprint
// (bayes_lens_model.h): the answer is about the lens near the cell, not at
// it.
#pragma once

#include "engine/core/stimulus.h"

namespace catra {

class EyeOffsetModel {
 public:
  static constexpr double kRealignThresholdMm = 0.3;  // eye-model.md 6, default

  // Every trial of the session, in order (the pupil's too).
  void tell(const Trial& trial);

  // Per-axis SD (mm) of the eye's offset at an answer given at session time
  // `t_s` (seconds), from the realignments told so far.
  double offset_sd_mm(double t_s) const;
  // The drift estimate D (mm per sqrt(minute)); 0 before any realignment.
  double drift_mm_per_sqrt_min() const;
  int realignments() const { return realignments_; }

 private:
  int realignments_ = 0;
  double last_realign_s_ = 0.0;  // when the person last re-centred (session start: 0)
};

}  // namespace catra
