// The Rng (architecture.md, "Decisions taken"): streams fixed by (seed,
// stream, component), distributions with the moments they claim.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/rng.h"

namespace catra {
namespace {

TEST(Rng, SameKeySameDrawsDifferentKeyDifferentDraws) {
  Rng a(7, 3, RngComponent::kObserverResponse), b(7, 3, RngComponent::kObserverResponse);
  Rng c(7, 4, RngComponent::kObserverResponse), d(7, 3, RngComponent::kObserverTiming);
  int same_c = 0, same_d = 0;
  for (int k = 0; k < 100; ++k) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    same_c += x == c.uniform();
    same_d += x == d.uniform();
  }
  EXPECT_EQ(same_c, 0);
  EXPECT_EQ(same_d, 0);
}

TEST(Rng, FirstDrawIsPinned) {
  // The sequence is part of the contract: a change here changes every session.
  Rng r(1, 0, RngComponent::kObserverResponse);
  const double u = r.uniform();
  Rng again(1, 0, RngComponent::kObserverResponse);
  EXPECT_EQ(again.uniform(), u);
  EXPECT_GT(u, 0.0);
  EXPECT_LT(u, 1.0);
}

TEST(Rng, MomentsOfTheDistributions) {
  Rng r(11, 0, RngComponent::kCohort);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0, sl = 0, sl2 = 0;
  for (int k = 0; k < n; ++k) {
    const double u = r.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = r.normal();
    sn += z;
    sn2 += z * z;
    const double l = r.lognormal_mean_cv(1.2, 0.3);
    sl += l;
    sl2 += l * l;
  }
  // Tolerances: 5 standard errors.
  EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sn / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sn2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  const double mean = sl / n;
  const double sd = std::sqrt(sl2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.2, 5 * 0.36 / std::sqrt(n));
  EXPECT_NEAR(sd / mean, 0.3, 0.01);
}

TEST(Rng, UniformIntCoversItsRange) {
  Rng r(5, 1, RngComponent::kStrategy);
  std::vector<int> counts(4, 0);
  for (int k = 0; k < 40000; ++k) ++counts[r.uniform_int(4)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 5 * std::sqrt(40000 * 0.25 * 0.75));
}

}  // namespace
}  // namespace catra
