// The links of strategy bayes's fields (engine/procedures/bayes_link.h): the
// moments of a under a Gaussian belief against brute-force integration, the
// derivatives against finite differences, and the latent value as the
// inverse of a.
#include <cmath>
#include <utility>

#include <gtest/gtest.h>

#include "engine/procedures/bayes_link.h"

namespace catra {
namespace {

// E[g(f)], f ~ N(m, v), on a fine midpoint grid over +-12 SD.
template <class G>
double brute(double m, double v, G g) {
  const double sd = std::sqrt(v);
  const int n = 200000;
  const double h = 24.0 * sd / n;
  double e = 0.0;
  for (int k = 0; k < n; ++k) {
    const double f = m - 12.0 * sd + (k + 0.5) * h;
    e += g(f) * std::exp(-0.5 * (f - m) * (f - m) / v) / (sd * std::sqrt(2.0 * M_PI)) * h;
  }
  return e;
}

TEST(BayesLink, MomentsMatchBruteForceIntegration) {
  for (const BayesLink::Kind kind : {BayesLink::Kind::kProbit, BayesLink::Kind::kLogDensity}) {
    const BayesLink L{kind};
    // Clear, near the criterion, dense; sharp and wide beliefs.
    for (const auto& [m, v] : {std::pair{-3.0, 0.5}, std::pair{-1.5, 0.04}, std::pair{0.8, 1.0},
                               std::pair{-6.0, 8.0}, std::pair{1.5, 0.01}}) {
      const double ea = brute(m, v, [&](double f) { return L.a(f); });
      const double ea2 = brute(m, v, [&](double f) { return L.a(f) * L.a(f); });
      // Gauss-Hermite with 32 nodes: 1e-6 for beliefs up to SD 1, 3e-5 at the prior's SD 2.8.
      const double tol = v <= 1.0 ? 1e-6 : 3e-5;
      EXPECT_NEAR(L.mean_a(m, v), ea, tol) << static_cast<int>(kind) << " m=" << m << " v=" << v;
      EXPECT_NEAR(L.var_a(m, v), ea2 - ea * ea, tol) << static_cast<int>(kind) << " m=" << m << " v=" << v;
      // Stein: dE[a]/dm = E[a'(f)], against a central difference.
      const double d = 1e-5;
      EXPECT_NEAR(L.d_mean_a(m, v), (L.mean_a(m + d, v) - L.mean_a(m - d, v)) / (2 * d), 1e-5)
          << static_cast<int>(kind) << " m=" << m << " v=" << v;
    }
  }
}

TEST(BayesLink, ShareAndLatentValueAreConsistent) {
  for (const BayesLink::Kind kind :
       {BayesLink::Kind::kProbit, BayesLink::Kind::kLogDensity, BayesLink::Kind::kIdentity}) {
    const BayesLink L{kind};
    for (const double a : {0.01, 0.2, 0.5, 0.9}) {
      const double f = L.latent_of(a);
      EXPECT_NEAR(L.a(f), a, 1e-12) << static_cast<int>(kind);
      EXPECT_NEAR(L.log_share(f), std::log(1.0 - a), 1e-9) << static_cast<int>(kind);
      const double d = 1e-6;
      EXPECT_NEAR(L.d_neg_log_share(f), -(L.log_share(f + d) - L.log_share(f - d)) / (2 * d), 1e-5)
          << static_cast<int>(kind);
    }
  }
  // The log-density link is Beer-Lambert: transmission exp(-density), density exp(f).
  const BayesLink L{BayesLink::Kind::kLogDensity};
  EXPECT_NEAR(1.0 - L.a(std::log(2.0)), std::exp(-2.0), 1e-15);
}

}  // namespace
}  // namespace catra
