// The information bound on clearing a healthy eye (engine/procedures/
// information_bound.h) against the independent Python implementation of the
// same argument, scripts/healthy_clear_bound.py, whose printed table (default
// arguments) is copied here, and against properties the argument needs.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/procedures/information_bound.h"

namespace catra {
namespace {

TEST(InformationBound, AgreesWithTheScriptsTable) {
  // `python3 scripts/healthy_clear_bound.py`: pupil radius, answers at least
  // (printed to the unit).
  const std::pair<double, double> table[] = {{1.30, 24}, {1.50, 33}, {1.80, 50},  {1.95, 60}, {2.00, 63},
                                             {2.28, 84}, {2.50, 103}, {3.00, 153}, {4.00, 281}};
  for (const auto& [radius_mm, answers] : table) {
    EXPECT_NEAR(healthy_clear_bound_answers(radius_mm), answers, 0.5) << radius_mm;
  }
  // Its evidence per answer, KL*(s), to the printed three decimals.
  const InformationBoundModel m;
  const std::pair<double, double> kl[] = {{0.1, 0.019}, {0.25, 0.125}, {0.5, 0.524}, {0.75, 1.216}, {1.0, 2.156}};
  for (const auto& [share, nats] : kl) EXPECT_NEAR(brightness_match_evidence(share, m), nats, 5e-4) << share;
}

TEST(InformationBound, HoldsTheArgumentsSteps) {
  const InformationBoundModel m;
  // KL*(s) / s rises with s: a footprint gives the most evidence meeting one
  // disc whole (the step the argument checks numerically).
  double last = 0.0;
  for (int k = 1; k <= 40; ++k) {
    const double ratio = brightness_match_evidence(k / 40.0, m) / (k / 40.0);
    EXPECT_GE(ratio, last) << k;
    last = ratio;
  }
  // N discs of A pack the probed disc: the bound scales as (R - 0.2)^2 / A,
  // and is 0 where no disc fits.
  const double b2 = healthy_clear_bound_answers(2.2, m);
  EXPECT_NEAR(healthy_clear_bound_answers(4.2, m) / b2, 4.0, 1e-9);
  InformationBoundModel half = m;
  half.min_opacity_mm2 = 0.05;
  EXPECT_NEAR(healthy_clear_bound_answers(2.2, half) / b2, 2.0, 1e-9);
  EXPECT_EQ(healthy_clear_bound_answers(0.2, m), 0.0);
  // A noisier person carries less evidence per answer: more answers.
  InformationBoundModel noisy = m;
  noisy.weber = 0.12;
  EXPECT_GT(healthy_clear_bound_answers(2.0, noisy), healthy_clear_bound_answers(2.0, m));
}

}  // namespace
}  // namespace catra
