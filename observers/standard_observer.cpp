#include "observers/standard_observer.h"

#include <algorithm>
#include <cmath>

#include <boost/math/constants/constants.hpp>
#include <boost/math/distributions/normal.hpp>
#include <glm/geometric.hpp>

#include "engine/core/rng.h"
#include "engine/optics/geometry.h"

namespace catra {

namespace {

double Phi(double z) {
  if (std::isnan(z)) return 0.5;
  if (z == INFINITY) return 1.0;
  if (z == -INFINITY) return 0.0;
  static const boost::math::normal_distribution<double> standard;
  return boost::math::cdf(standard, z);
}

// The psychometric function of a two-sided comparison (pupil, brightness) at
// the probit's argument z (observers/eye.h, PsychometricShape).
double comparison(PsychometricShape shape, double z) {
  if (shape == PsychometricShape::kProbit) return Phi(z);
  if (std::isnan(z)) return 0.5;
  // Logistic of the same SD: scale sqrt(3) / pi.
  const double kLogisticScale = boost::math::constants::pi<double>() / std::sqrt(3.0);
  return 1.0 / (1.0 + std::exp(-kLogisticScale * z));
}

// P(faded) of a scan at relative loss delta.
double fading(const ObserverParams& o, double delta) {
  if (o.model != PsychometricShape::kWeibull) return comparison(o.model, (delta - o.fading_threshold) / o.fading_sd);
  // A Weibull detection function with the probit's threshold (P = 1/2 at
  // delta = theta) and its slope there.
  if (!(delta > 0.0)) return 0.0;
  const double ln2 = std::log(2.0);
  const double k = 2.0 * o.fading_threshold / (ln2 * o.fading_sd * std::sqrt(2.0 * boost::math::constants::pi<double>()));
  return 1.0 - std::exp(-ln2 * std::pow(delta / o.fading_threshold, k));
}

}  // namespace

StandardObserver::StandardObserver(Eye eye, Prototype prototype, std::uint64_t seed)
    : eye_(std::move(eye)), prototype_(std::move(prototype)), seed_(seed) {}

double StandardObserver::current_lapse() const {
  const ObserverParams& o = eye_.observer;
  return std::min(0.5, o.lapse_rate + o.fatigue_per_min * time_s_ / 60.0);
}

double StandardObserver::pupil_share(glm::dvec2 real_mm, double radius_mm) const {
  return catra::pupil_share(radius_mm, eye_.pupil_radius_mm, glm::length(real_mm));
}

Footprint StandardObserver::footprint_at(glm::dvec2 nominal_mm, double radius_mm) const {
  const glm::dvec2 real =
      real_from_nominal_mm(nominal_mm, eye_.cornea_to_lens_mm, eye_.axial_length_mm) + offset_mm_;
  const auto key = std::make_tuple(real.x, real.y, radius_mm);
  if (auto it = footprint_cache_.find(key); it != footprint_cache_.end()) return it->second;
  const Footprint f = footprint_means(eye_, real, radius_mm);
  // Drift makes positions continuous; keep the cache from growing without bound.
  if (footprint_cache_.size() > 200000) footprint_cache_.clear();
  footprint_cache_.emplace(key, f);
  return f;
}

double StandardObserver::relative_brightness(glm::dvec2 nominal_mm, double radius_mm) const {
  // B / L = phi eta(r) (T + S kappa(Sigma)) (eye-model.md 6).
  const glm::dvec2 real =
      real_from_nominal_mm(nominal_mm, eye_.cornea_to_lens_mm, eye_.axial_length_mm) + offset_mm_;
  const double r2 = glm::dot(real, real);
  const double eta = std::pow(10.0, -eye_.observer.stiles_crawford_rho * r2);
  return pupil_share(real, radius_mm) * eta * foveal_share(footprint_at(nominal_mm, radius_mm));
}

ResponseModel StandardObserver::model(const Presented& pr) const {
  const ObserverParams& o = eye_.observer;
  const Stimulus& s = pr.stimulus;
  ResponseModel m;
  switch (s.task) {
    case Task::kPupil: {
      // The ring's farthest beam leaves the pupil first when the eye is off centre.
      const double r = pr.stimulus.ring_radius_mm *
                           real_from_nominal_scale(eye_.cornea_to_lens_mm, eye_.axial_length_mm) +
                       glm::length(offset_mm_);
      m.p_yes = comparison(o.model, (eye_.pupil_radius_mm - r) / o.pupil_judgment_sd_mm);
      break;
    }
    case Task::kScan: {
      // delta = 1 - B / (L eta(r)) = 1 - phi (T + S kappa).
      const glm::dvec2 real =
          real_from_nominal_mm(pr.lens_xy_mm, eye_.cornea_to_lens_mm, eye_.axial_length_mm) + offset_mm_;
      const double delta = 1.0 - pupil_share(real, pr.beam_radius_mm) *
                                     foveal_share(footprint_at(pr.lens_xy_mm, pr.beam_radius_mm));
      m.p_yes = fading(o, delta);
      break;
    }
    case Task::kBrightness: {
      const double bi = s.luminance_rel * relative_brightness(pr.lens_xy_mm, pr.beam_radius_mm);
      const double bj = s.reference_luminance_rel *
                        relative_brightness(pr.reference_lens_xy_mm, pr.reference_beam_radius_mm);
      double z;
      if (bi <= 0.0 && bj <= 0.0) z = 0.0;
      else if (bi <= 0.0) z = -INFINITY;
      else if (bj <= 0.0) z = INFINITY;
      else z = (std::log(bi / bj) + o.first_brighter_bias) / o.weber_fraction;
      m.p_yes = comparison(o.model, z);
      break;
    }
    case Task::kContrast: {
      const Footprint f = footprint_at(pr.lens_xy_mm, pr.beam_radius_mm);
      const double beta = psf_beta(f);
      const double cr = std::isfinite(beta) ? s.contrast * (1.0 - beta) : 0.0;
      const double n = s.n_orientations;
      m.p_yes = 1.0 / n + (1.0 - 1.0 / n) * (1.0 - std::exp(-std::pow(cr / o.contrast_threshold, o.contrast_slope)));
      break;
    }
    case Task::kPsf: {
      const Footprint f = footprint_at(pr.lens_xy_mm, pr.beam_radius_mm);
      const double beta = std::isfinite(psf_beta(f)) ? psf_beta(f) : 1.0;
      m.p_yes = Phi((s.model_beta - beta) / o.psf_strength_sd);
      const double F = o.fovea_radius_deg;
      const double a = std::log(std::min(s.model_sigma_deg, F));
      const double b = std::log(std::min(f.Sigma_deg, F));
      m.p_yes2 = Phi((a - b) / o.psf_width_sd);  // log(0) = -inf gives 0 or 1 as it should
      break;
    }
  }
  return m;
}

Response StandardObserver::respond(const Presented& pr, int trial_index) {
  const ObserverParams& o = eye_.observer;
  const auto index = static_cast<std::uint64_t>(trial_index);
  Rng drift(seed_, index, RngComponent::kObserverDrift);
  Rng answer(seed_, index, RngComponent::kObserverResponse);
  Rng timing(seed_, index, RngComponent::kObserverTiming);
  Response r;

  // The eye wanders during the previous answer: a random walk with SD
  // drift * sqrt(minutes) per axis; the reference ring breaks at the
  // threshold and the person re-centres (eye-model.md 6).
  const double dx = drift.normal();
  const double dy = drift.normal();
  if (o.drift_mm_per_sqrt_min > 0.0 && last_response_time_s_ > 0.0) {
    const double step = o.drift_mm_per_sqrt_min * std::sqrt(last_response_time_s_ / 60.0);
    offset_mm_ += step * glm::dvec2(dx, dy);
    if (glm::length(offset_mm_) >= o.realign_threshold_mm) {
      offset_mm_ = glm::dvec2(0.0);
      ++realignments_;
      r.realigned = true;
    }
  }

  const ResponseModel m = model(pr);
  const double u_lapse = answer.uniform();
  const double u1 = answer.uniform();
  const double u2 = answer.uniform();
  const double u_pick = answer.uniform();
  const double u_late = answer.uniform();  // drawn last: the earlier draws keep their values
  const bool lapse = u_lapse < current_lapse();
  const Stimulus& s = pr.stimulus;
  if (s.task == Task::kContrast) {
    const int n = s.n_orientations;
    if (lapse) {
      r.orientation = std::min(static_cast<int>(u_pick * n), n - 1);
    } else if (u1 < m.p_yes) {
      r.orientation = s.orientation;
    } else {
      // A wrong answer is one of the other orientations, uniformly.
      const int k = std::min(static_cast<int>(u_pick * (n - 1)), n - 2);
      r.orientation = (s.orientation + 1 + k) % n;
    }
    r.yes = r.orientation == s.orientation;
  } else if (s.task == Task::kPsf) {
    if (lapse) {
      const int k = std::min(static_cast<int>(u_pick * 4), 3);
      r.yes = (k & 1) != 0;
      r.yes2 = (k & 2) != 0;
    } else {
      r.yes = u1 < m.p_yes;
      r.yes2 = u2 < m.p_yes2;
    }
  } else {
    r.yes = lapse ? (u_pick < 0.5) : (u1 < m.p_yes);
  }
  // Late scan presses (observers/eye.h, late_press_share): a press pending
  // from the previous scan position answers this one "faded"; a press of
  // this position may itself come late and pass it as "clear".
  if (s.task == Task::kScan) {
    const bool pressed_now = r.yes;
    const bool late = pressed_now && u_late < o.late_press_share;
    r.yes = pending_late_press_ || (pressed_now && !late);
    pending_late_press_ = late;
  } else {
    pending_late_press_ = false;  // a press during another task's trial is lost
  }

  // An automatic scan position passed without a press costs the dwell time;
  // every other answer costs a log-normal response time.
  const double rt = timing.lognormal_mean_cv(o.response_time_s, o.response_time_cv);
  r.response_time_s = (s.task == Task::kScan && !r.yes) ? s.dwell_s : rt;
  time_s_ += r.response_time_s;
  last_response_time_s_ = r.response_time_s;
  return r;
}

Status StandardObserver::replay(const Trial& logged) {
  const Response r = respond(logged.presented, logged.index);
  const Response& l = logged.response;
  if (r.yes != l.yes || r.yes2 != l.yes2 || r.orientation != l.orientation ||
      r.response_time_s != l.response_time_s || r.realigned != l.realigned) {
    return Error{"session log: trial " + std::to_string(logged.index) +
                 " was answered differently by this simulated observer (another eye, seed or catra version?)"};
  }
  return {};
}

}  // namespace catra
