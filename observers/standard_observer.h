// The standard simulated observer (eye-model.md section 6): an Eye plus the
// decision model of a person answering the five tasks, with lapses, fatigue,
// eye drift and realignment, the Stiles-Crawford effect, pupil clipping and
// log-normal response times; and the variants unlike it that an eye file may
// ask for (ObserverParams: psychometric shape, late scan presses, a bias
// towards "first is brighter").
//
// Every draw of trial n comes from streams keyed by (seed, n), and the state
// carried between trials (session time, eye offset, the last response time,
// a pending late press)
// follows from the trials alone, so re-answering a logged session's trials
// rebuilds the observer exactly (how `--resume` works).
#pragma once

#include <cstdint>
#include <map>
#include <tuple>

#include <glm/vec2.hpp>

#include "engine/core/session_parts.h"
#include "engine/optics/prototype.h"
#include "observers/eye.h"
#include "observers/lens_field.h"

namespace catra {

// The probabilities of section 6 for one presented stimulus, given the eye's
// current offset; a pure function, so tests can check simulated rates against it.
struct ResponseModel {
  // pupil: seen; scan: faded; brightness: test brighter; psf: stronger;
  // contrast: correct orientation. Before lapses.
  double p_yes = 0.0;
  double p_yes2 = 0.0;  // psf: wider
};

class StandardObserver final : public Observer {
 public:
  StandardObserver(Eye eye, Prototype prototype, std::uint64_t seed);

  Response respond(const Presented& presented, int trial_index) override;
  double session_time_s() const override { return time_s_; }
  int realignments() const override { return realignments_; }
  Status replay(const Trial& logged) override;

  // Probabilities of section 6 at the current eye offset.
  ResponseModel model(const Presented& presented) const;
  // The lapse rate at the current session time: lapse + fatigue * minutes, capped at 0.5.
  double current_lapse() const;

  // Perceived brightness B / L = phi eta(r) (T + S kappa) of a beam at nominal
  // lens position `nominal_mm` with footprint radius `radius_mm`.
  double relative_brightness(glm::dvec2 nominal_mm, double radius_mm) const;
  // Footprint means at a nominal position, shifted by the current eye offset.
  Footprint footprint_at(glm::dvec2 nominal_mm, double radius_mm) const;
  // phi: share of a footprint disk at real position `real_mm` inside the pupil.
  double pupil_share(glm::dvec2 real_mm, double radius_mm) const;

  const Eye& eye() const { return eye_; }
  glm::dvec2 offset_mm() const { return offset_mm_; }

 private:
  Eye eye_;
  Prototype prototype_;
  std::uint64_t seed_;
  double time_s_ = 0.0;
  double last_response_time_s_ = 0.0;
  glm::dvec2 offset_mm_{0.0, 0.0};
  int realignments_ = 0;
  bool pending_late_press_ = false;  // a scan press that will land on the next scan position
  mutable std::map<std::tuple<double, double, double>, Footprint> footprint_cache_;
};

}  // namespace catra
