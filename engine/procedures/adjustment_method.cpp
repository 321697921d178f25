// The method of adjustment behind the measurement interfaces: the paper's
// own procedures (PupilSearch, adjustment staircases, AscendingContrast).
#include <cmath>

#include "engine/procedures/ascending_contrast.h"
#include "engine/procedures/adjustment_method.h"
#include "engine/procedures/pupil_search.h"
#include "planner/staircase.h"

namespace catra {

namespace {

class AdjustedPupil final : public PupilMeasure {
 public:
  double ring_radius_mm() const override { return search_.ring_radius_mm(); }
  void tell(double shown_mm, bool seen) override { search_.tell(seen, shown_mm); }
  bool done() const override { return search_.done(); }
  Estimate radius_mm() const override { return search_.done() ? search_.estimate() : Estimate{search_.ring_radius_mm(), 1.0}; }

 private:
  PupilSearch search_;
};

// The subject lowers (or raises) the reference until the flicker stops.
class AdjustedMatch final : public MatchMeasure {
 public:
  AdjustedMatch(double lo, double hi) : staircase_(options(lo, hi)) {}
  double log_ratio() const override { return staircase_.current(); }
  void tell(double shown, bool test_brighter) override { staircase_.tell(shown, /*too_high=*/!test_brighter); }
  bool done() const override { return staircase_.done(); }
  Estimate match_log_ratio() const override { return {staircase_.estimate(), staircase_.standard_error()}; }

 private:
  static planner::StaircaseOptions options(double lo, double hi) {
    planner::StaircaseOptions o;
    o.start = 0.0;
    o.initial_step = 0.3;
    o.min_step = 0.03;
    o.lower = lo;
    o.upper = hi;
    o.reversals_to_stop = 6;
    o.max_steps = 30;
    o.reversals_averaged = 4;
    return o;
  }
  planner::Staircase staircase_;
};

// Beta and sigma adjusted side by side, one step of each per trial.
class AdjustedPsf final : public PsfMeasure {
 public:
  explicit AdjustedPsf(double start_beta) : beta_(beta_options(start_beta)), log_sigma_(sigma_options()) {}
  double model_beta() const override { return beta_.current(); }
  double model_sigma_deg() const override { return std::exp(log_sigma_.current()); }
  void tell(double shown_beta, double shown_sigma, bool stronger, bool wider) override {
    beta_.tell(shown_beta, /*too_high=*/stronger);
    log_sigma_.tell(std::log(shown_sigma), /*too_high=*/wider);
  }
  bool done() const override { return beta_.done() && log_sigma_.done(); }
  Estimate beta() const override { return {beta_.estimate(), beta_.standard_error()}; }
  Estimate sigma_deg() const override {
    const double s = std::exp(log_sigma_.estimate());
    return {s, s * log_sigma_.standard_error()};
  }

 private:
  static planner::StaircaseOptions beta_options(double start) {
    planner::StaircaseOptions b;
    b.start = start;
    b.initial_step = 0.15;
    b.min_step = 0.02;
    b.lower = 0.0;
    b.upper = 1.0;
    b.reversals_to_stop = 6;
    b.max_steps = 30;
    return b;
  }
  static planner::StaircaseOptions sigma_options() {
    planner::StaircaseOptions s;
    s.start = 0.0;  // ln 1 degree
    s.initial_step = 0.4;
    s.min_step = 0.04;
    s.lower = std::log(0.05);
    s.upper = std::log(10.0);
    s.reversals_to_stop = 6;
    s.max_steps = 30;
    return s;
  }
  planner::Staircase beta_;
  planner::Staircase log_sigma_;
};

class AscendingContrastMeasure final : public ContrastMeasure {
 public:
  double contrast() const override { return test_.contrast(); }
  void tell(double shown, bool correct) override { test_.tell(shown, correct); }
  bool done() const override { return test_.done(); }
  Estimate threshold() const override { return test_.threshold(); }

 private:
  AscendingContrast test_;
};

class Adjustment final : public MeasurementMethod {
 public:
  std::unique_ptr<PupilMeasure> pupil() const override { return std::make_unique<AdjustedPupil>(); }
  std::unique_ptr<MatchMeasure> brightness(double lo, double hi) const override {
    return std::make_unique<AdjustedMatch>(lo, hi);
  }
  std::unique_ptr<PsfMeasure> psf(double start_beta) const override { return std::make_unique<AdjustedPsf>(start_beta); }
  std::unique_ptr<ContrastMeasure> contrast(int) const override { return std::make_unique<AscendingContrastMeasure>(); }
};

}  // namespace

std::unique_ptr<MeasurementMethod> adjustment_method() { return std::make_unique<Adjustment>(); }

}  // namespace catra
