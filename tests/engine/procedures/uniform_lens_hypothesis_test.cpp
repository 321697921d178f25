// The uniform-lens hypotheses of strategy bayes (H0 haze, H2 uniform
// cataract): the marginalised predictive equals the brute-force sum over the
// whole grid, the evidence is the product of the predictives, and the
// person's fading threshold is learned from scans where the lens is known.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/procedures/uniform_lens_hypothesis.h"

namespace catra {
namespace {

UniformLensHypothesis make(double a_lo, double a_hi) {
  return UniformLensHypothesis(a_lo, a_hi, 10, 0.05, 0.01, 0.3, 0.05, UniformLensModel{0.04, 0.085, 0.089});
}

UniformLensQuestion scan(double phi) {
  UniformLensQuestion q;
  q.scan = true;
  q.phi = phi;
  return q;
}

UniformLensQuestion match(double log_ratio, double r2) {
  UniformLensQuestion q;
  q.scan = false;
  q.log_known_ratio = log_ratio;
  q.r2_difference_mm2 = r2;
  return q;
}

TEST(UniformLensHypothesis, EvidenceIsTheProductOfThePredictives) {
  UniformLensHypothesis h = make(0.2, 0.95);
  double log_product = 0.0;
  const UniformLensQuestion qs[] = {scan(1.0), match(0.1, 1.5), scan(0.8), match(-0.2, -2.0), scan(1.0)};
  const bool answers[] = {true, false, true, true, false};
  for (int k = 0; k < 5; ++k) {
    const double p = h.predictive_p_yes(qs[k]);
    log_product += std::log(answers[k] ? p : 1.0 - p);
    h.update(qs[k], answers[k]);
  }
  EXPECT_NEAR(h.log_evidence(), log_product, 1e-12);
}

TEST(UniformLensHypothesis, PredictiveIsTheBruteForceSumOverTheGrid) {
  // The grid as the header states it: a on the 10 midpoints of [lo, hi), rho
  // on 11 points and theta on 9 over +-2.5 SD with normal prior weights. The
  // predictive reads marginals; summing p_yes over every point must agree.
  const double lo = 0.0, hi = 0.2;
  const UniformLensHypothesis h = make(lo, hi);
  for (const UniformLensQuestion& q : {scan(1.0), scan(0.6), match(0.05, 1.2), match(-0.3, -0.5)}) {
    double sum = 0.0, total = 0.0;
    for (int k = 0; k < 10; ++k) {
      const double a = lo + (hi - lo) * (k + 0.5) / 10;
      for (int r = -5; r <= 5; ++r) {
        for (int t = -4; t <= 4; ++t) {
          const double zr = 0.5 * r, zt = 2.5 * t / 4.0;
          const double w = std::exp(-0.5 * (zr * zr + zt * zt));
          sum += w * h.p_yes(q, a, 0.05 + 0.01 * zr, 0.3 + 0.05 * zt);
          total += w;
        }
      }
    }
    EXPECT_NEAR(h.predictive_p_yes(q), sum / total, 1e-12);
  }
  // A haze below 0.2 rarely fades against a threshold near 0.3.
  EXPECT_LT(h.predictive_p_yes(scan(1.0)), 0.25);
}

TEST(UniformLensHypothesis, BrightnessMatchesDependOnRhoOnly) {
  // The attenuation cancels in a comparison of two cells of one lens.
  const UniformLensHypothesis h = make(0.2, 0.95);
  for (double a : {0.25, 0.5, 0.9}) EXPECT_DOUBLE_EQ(h.p_yes(match(0.1, 2.0), a, 0.05, 0.3), h.p_yes(match(0.1, 2.0), 0.3, 0.05, 0.2));
  // Equal luminance and equal radius: a coin flip.
  EXPECT_NEAR(h.predictive_p_yes(match(0.0, 0.0)), 0.5, 1e-12);
}

TEST(UniformLensHypothesis, LearnsTheFadingThresholdFromScans) {
  // A lens known clear (a in [0, 0.02)) and scans with phi = 0.8, so the
  // loss is delta ~ 0.2: a person who calls a quarter of them faded has
  // theta ~ 0.2 + 0.67 fading SD ~ 0.26, below the prior's 0.3, and the
  // posterior moves there with its SD shrinking.
  UniformLensHypothesis h(0.0, 0.02, 2, 0.05, 0.01, 0.3, 0.05, UniformLensModel{0.04, 0.085, 0.089});
  const double prior_sd = h.summary().theta_sd;
  for (int k = 0; k < 60; ++k) h.update(scan(0.8), k % 4 == 0);  // delta = 0.2: a quarter faded
  EXPECT_LT(h.summary().theta_mean, 0.28);
  EXPECT_LT(h.summary().theta_sd, prior_sd);
}

}  // namespace
}  // namespace catra
