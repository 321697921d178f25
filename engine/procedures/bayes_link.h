// The link of strategy bayes's H1 fields (bayes_strategy.h): how a cell's
// latent value f becomes its attenuation a, and the moments of a under a
// Gaussian belief about f that the maps, the likelihoods and the planner read.
//  - probit ("sparse" prior): a = Phi(f);
//  - identity ("stationary" prior): a = f, clamped to the physical [0, 0.995];
//  - log density ("density" prior): f is the log of the optical density,
//    a = 1 - exp(-exp(f)) (Beer-Lambert: the transmission is exp(-density)).
//    The brightness answers read ln(1 - a) = -exp(f), so a dense opacity's
//    belief is not squeezed against a = 1 the way Phi squeezes it (measured
//    on tune-coverage: with the probit, a dense plateau's centre came out
//    at 0.97 +- 0.02 for a truth of 0.88).
#pragma once

#include <algorithm>
#include <cmath>

#include <boost/math/special_functions/owens_t.hpp>

#include "planner/gaussian_field.h"

namespace catra {

struct BayesLink {
  enum class Kind { kProbit, kIdentity, kLogDensity };
  Kind kind = Kind::kProbit;

  double a(double f) const;
  // ln A = ln(1 - a).
  double log_share(double f) const;
  // d(-ln A)/df at f.
  double d_neg_log_share(double f) const;
  // E[a] for f ~ N(m, v).
  double mean_a(double m, double v) const;
  // dE[a]/dm, which by Stein's lemma is also E[a'(f)] (statistical linearisation).
  double d_mean_a(double m, double v) const;
  // Var(a) for f ~ N(m, v).
  double var_a(double m, double v) const;
  // The latent value of attenuation a.
  double latent_of(double a) const;
};

}  // namespace catra
