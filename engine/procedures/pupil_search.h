// The paper's pupil measurement (section 3, Figure 3b and 4a): the person
// widens a ring of beams until it disappears. Simulated as the adjustment a
// person makes: widen in coarse steps until the ring is gone, come back in fine
// steps until it is seen again, then widen in fine steps until it goes; the
// radius is the midpoint of the last seen and first unseen rings.
#pragma once

#include "engine/core/map_set.h"

namespace catra {

class PupilSearch {
 public:
  static constexpr double kStartMm = 0.4;
  static constexpr double kCoarseStepMm = 0.2;
  static constexpr double kFineStepMm = 0.05;
  static constexpr double kMaxMm = 5.0;
  // Population SD of a person's pupil-edge judgement (eye-model.md 6 default):
  // the error of one crossing point of that psychometric function.
  static constexpr double kJudgementSdMm = 0.1;

  double ring_radius_mm() const { return r_mm_; }
  // `shown_mm`: the ring's radius as the display could show it (the nearest
  // achievable lattice radius, display/layout/stimulus_layout.h); the crossing points
  // are taken there, the search itself steps the asked radius on.
  void tell(bool seen, double shown_mm);
  bool done() const { return stage_ == Stage::kDone; }
  Estimate estimate() const;

 private:
  enum class Stage { kCoarseUp, kFineDown, kFineUp, kDone };
  Stage stage_ = Stage::kCoarseUp;
  double r_mm_ = kStartMm;
  double last_seen_mm_ = 0.0;
  double first_unseen_mm_ = kMaxMm;
};

}  // namespace catra
