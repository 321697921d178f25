#include "engine/procedures/information_bound.h"

#include <algorithm>
#include <cmath>

#include <boost/math/constants/constants.hpp>
#include <boost/math/distributions/normal.hpp>

namespace catra {

namespace {

// Kullback-Leibler divergence of Bernoulli(p) from Bernoulli(q).
double bernoulli_kl(double p, double q) { return p * std::log(p / q) + (1.0 - p) * std::log((1.0 - p) / (1.0 - q)); }

}  // namespace

double brightness_match_evidence(double share, const InformationBoundModel& m) {
  const boost::math::normal_distribution<> unit;
  // The opacity lowers the test beam's log brightness by d.
  const double d = -std::log(1.0 - m.criterion * share);
  double best = 0.0;
  for (int i = -2000; i <= 2000; ++i) {
    const double x = i * 0.002 * m.weber;  // the match's log luminance ratio
    const double p0 = m.lapse / 2 + (1 - m.lapse) * boost::math::cdf(unit, x / m.weber);
    const double p1 = m.lapse / 2 + (1 - m.lapse) * boost::math::cdf(unit, (x - d) / m.weber);
    best = std::max(best, bernoulli_kl(p0, p1));
  }
  return best;
}

double healthy_clear_bound_answers(double pupil_radius_mm, const InformationBoundModel& m) {
  const double r = pupil_radius_mm - 0.2;
  if (r <= 0.0) return 0.0;
  const double discs = 0.9069 * boost::math::constants::pi<double>() * r * r / m.min_opacity_mm2;
  const double need_nats = std::log(1.0 / (0.05 / 0.95 * (1.0 - m.prior) / m.prior));
  return discs * need_nats / (2.0 * brightness_match_evidence(1.0, m));
}

}  // namespace catra
