// The link of strategy bayes's H1 fields (bayes_strategy.h): how a cell's
// latent value f becomes its attenuation a, and the moments of a under a
// Gaussian belief about f that the maps, the likelihoods and the planner read.
//  - probit ("sparse" prior): a = Phi(f);
//  - identity ("stationary" prior): a = f, clamped to the physical [0, 0.995].
#pragma once

#include <algorithm>
#include <cmath>

#include <boost/math/special_functions/owens_t.hpp>

#include "planner/gaussian_field.h"

namespace catra {

struct BayesLink {
  bool probit = true;
  double a(double f) const { return probit ? planner::std_normal_cdf(f) : std::clamp(f, 0.0, 0.995); }
  // ln A = ln(1 - a).
  double log_share(double f) const {
    return probit ? planner::log_std_normal_cdf(-f) : std::log(1.0 - std::clamp(f, 0.0, 0.995));
  }
  // d(-ln A)/df at f.
  double d_neg_log_share(double f) const {
    if (probit) return planner::std_normal_pdf(f) / std::max(planner::std_normal_cdf(-f), 1e-300);
    return (f > 0.0 && f < 0.995) ? 1.0 / (1.0 - f) : 0.0;
  }
  // E[a] for f ~ N(m, v).
  double mean_a(double m, double v) const {
    return probit ? planner::std_normal_cdf(m / std::sqrt(1.0 + v)) : std::clamp(m, 0.0, 1.0);
  }
  // dE[a]/dm, which by Stein's lemma is also E[a'(f)] (statistical linearisation).
  double d_mean_a(double m, double v) const {
    if (!probit) return 1.0;
    const double s = std::sqrt(1.0 + v);
    return planner::std_normal_pdf(m / s) / s;
  }
  // Var(a) for f ~ N(m, v).
  double var_a(double m, double v) const {
    if (!probit) return v;
    // E[Phi(f)^2] = Phi2(h, h; r), h = m / sqrt(1 + v), r = v / (1 + v)
    // = Phi(h) - 2 T(h, sqrt((1 - r) / (1 + r))) (Owen 1956).
    const double h = m / std::sqrt(1.0 + v);
    const double r = v / (1.0 + v);
    const double e2 = planner::std_normal_cdf(h) - 2.0 * boost::math::owens_t(h, std::sqrt((1.0 - r) / (1.0 + r)));
    const double e = planner::std_normal_cdf(h);
    return std::max(0.0, e2 - e * e);
  }
};

}  // namespace catra
