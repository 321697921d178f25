// The ADF update of planner/gaussian_field.h against closed forms and an
// independent brute-force integration.
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "planner/gaussian_field.h"

namespace catra::planner {
namespace {

GaussianField one_d(double mean, double var) {
  return GaussianField(Eigen::VectorXd::Constant(1, mean), Eigen::MatrixXd::Constant(1, 1, var));
}

BinaryObservation linear_probit(double scale, bool yes, double lapse = 0.0) {
  BinaryObservation o;
  o.u.terms = {{0, 1.0}};
  o.F = [scale](double u) { return u / scale; };
  o.yes = yes;
  o.lapse = lapse;
  return o;
}

TEST(GaussianField, ProbitUpdateMatchesTheClosedForm) {
  // P(y = 1 | z) = Phi(z / s), z ~ N(m, v): Z = Phi(k), k = m / sqrt(s^2 + v);
  // m' = m + v phi(k) / (Phi(k) sqrt(s^2 + v)); v' = v - v^2 r (k + r) / (s^2 + v), r = phi(k) / Phi(k)
  // (Rasmussen & Williams 2006, Eq. 3.58 and 3.82).
  const double m = 0.3, v = 2.0, s = 0.5;
  for (const Update method : {Update::kQuadrature, Update::kLinearised}) {
    GaussianField g = one_d(m, v);
    const double log_z = g.update(linear_probit(s, true), method);
    const double k = m / std::sqrt(s * s + v);
    const double r = std_normal_pdf(k) / std_normal_cdf(k);
    EXPECT_NEAR(log_z, std::log(std_normal_cdf(k)), 1e-6);
    EXPECT_NEAR(g.mean()[0], m + v * r / std::sqrt(s * s + v), 1e-6);
    EXPECT_NEAR(g.covariance()(0, 0), v - v * v * r * (k + r) / (s * s + v), 1e-6);
  }
}

// Brute force: the tilted moments of z ~ N(m, v) times the likelihood on a
// fine midpoint grid.
struct Moments {
  double z, mean, var;
};
Moments brute(double m, double v, const BinaryObservation& o) {
  double Z = 0.0, S = 0.0, SS = 0.0;
  const double sd = std::sqrt(v), h = sd * 1e-4;
  for (double x = m - 10 * sd; x <= m + 10 * sd; x += h) {
    const double free = 1 - o.forced_yes - o.forced_no;
    const double p = 0.5 * o.lapse + (1 - o.lapse) * (o.forced_yes + free * std_normal_cdf(o.F(x) + o.zeta.offset));
    const double l = (o.yes ? p : 1 - p) * std_normal_pdf((x - m) / sd) / sd * h;
    Z += l, S += l * x, SS += l * x * x;
  }
  return {Z, S / Z, SS / Z - (S / Z) * (S / Z)};
}

TEST(GaussianField, SharpNonlinearLikelihoodMatchesBruteForce) {
  // A brightness answer through a dark cell: F = ln Phi(-f) / 0.09, lapse
  // 0.04, against a wide prior; the likelihood is sharp against the prior.
  BinaryObservation o;
  o.u.terms = {{0, 1.0}};
  o.F = [](double f) { return log_std_normal_cdf(-f) / 0.09; };
  o.zeta.offset = 0.4 / 0.09;
  o.lapse = 0.04;
  for (bool yes : {true, false}) {
    o.yes = yes;
    GaussianField g = one_d(-1.0, 2.5);
    const double log_z = g.update(o);
    const Moments b = brute(-1.0, 2.5, o);
    EXPECT_NEAR(std::exp(log_z), b.z, 1e-6);
    EXPECT_NEAR(g.mean()[0], b.mean, 1e-4);
    EXPECT_NEAR(g.covariance()(0, 0), b.var, 1e-4);
    // The tangent (linearised) update is visibly off here: why it lost.
    GaussianField lin = one_d(-1.0, 2.5);
    lin.update(o, Update::kLinearised);
    EXPECT_GT(std::abs(lin.mean()[0] - b.mean), 0.05);
  }
}

TEST(GaussianField, ForcedAnswersMixIntoTheLikelihood) {
  // A beam the iris clips with chance q answers "faded" whatever the lens:
  // P(yes) = q + (1 - q) (lapse / 2 + (1 - lapse) Phi(eta)). Against the
  // brute-force integral, for both outcomes and forced answers either way;
  // a forced "yes" leaves a "no" its full weight and weakens a "yes".
  BinaryObservation o;
  o.u.terms = {{0, 1.0}};
  o.F = [](double f) { return (1.0 - 0.9 * std_normal_cdf(-f)) / 0.08 - 0.3 / 0.08; };
  o.lapse = 0.04;
  for (const auto& [q1, q0] : {std::pair{0.3, 0.0}, std::pair{0.0, 0.25}, std::pair{0.1, 0.2}}) {
    o.forced_yes = q1, o.forced_no = q0;
    for (bool yes : {true, false}) {
      o.yes = yes;
      GaussianField g = one_d(-1.2, 1.5);
      const double log_z = g.update(o);
      const Moments b = brute(-1.2, 1.5, o);
      EXPECT_NEAR(std::exp(log_z), b.z, 1e-6);
      EXPECT_NEAR(g.mean()[0], b.mean, 1e-4);
      EXPECT_NEAR(g.covariance()(0, 0), b.var, 1e-4);
      GaussianField free = one_d(-1.2, 1.5);
      BinaryObservation unforced = o;
      unforced.forced_yes = unforced.forced_no = 0.0;
      free.update(unforced);
      // The forced share of the observed answer makes it say less.
      if ((yes ? q1 : q0) > 0.0) {
        EXPECT_LT(std::abs(g.mean()[0] + 1.2), std::abs(free.mean()[0] + 1.2));
      }
    }
    // The planner's coarse predictive carries the same mixture.
    const Prediction p = one_d(-1.2, 1.5).predict(o);
    EXPECT_NEAR(p.p_yes, brute(-1.2, 1.5, BinaryObservation{o.u, o.zeta, o.F, o.lapse, q1, q0, true, 0.0}).z, 2e-3);
  }
}

TEST(GaussianField, ForcedAnswersWithALinearPartMatchBruteForce) {
  // The same mixture with zeta carrying a second, correlated unknown (the
  // moment terms of zeta under the tilt): against a 2-D brute-force integral.
  Eigen::Vector2d m(-1.0, 0.3);
  Eigen::Matrix2d c;
  c << 1.2, 0.4, 0.4, 0.8;
  BinaryObservation o;
  o.u.terms = {{0, 1.0}};
  o.zeta.terms = {{1, 1.0 / 0.5}};
  o.F = [](double f) { return (1.0 - 0.9 * std_normal_cdf(-f)) / 0.08 - 0.3 / 0.08; };
  o.lapse = 0.04;
  o.forced_yes = 0.2, o.forced_no = 0.1;
  const Eigen::Matrix2d L = c.llt().matrixL();
  for (bool yes : {true, false}) {
    o.yes = yes;
    GaussianField g(m, c);
    const double log_z = g.update(o);
    // Brute force on a standard-normal grid mapped through the Cholesky factor.
    double Z = 0, S0 = 0, S1 = 0, S00 = 0, S11 = 0, S01 = 0;
    const double h = 0.01;
    for (double a = -7; a <= 7; a += h) {
      for (double b = -7; b <= 7; b += h) {
        const Eigen::Vector2d z = m + L * Eigen::Vector2d(a, b);
        const double free = 1 - o.forced_yes - o.forced_no;
        const double p = 0.5 * o.lapse + (1 - o.lapse) * (o.forced_yes + free * std_normal_cdf(o.F(z[0]) + z[1] / 0.5));
        const double l = (yes ? p : 1 - p) * std_normal_pdf(a) * std_normal_pdf(b) * h * h;
        Z += l, S0 += l * z[0], S1 += l * z[1], S00 += l * z[0] * z[0], S11 += l * z[1] * z[1], S01 += l * z[0] * z[1];
      }
    }
    const double m0 = S0 / Z, m1 = S1 / Z;
    EXPECT_NEAR(std::exp(log_z), Z, 1e-5);
    EXPECT_NEAR(g.mean()[0], m0, 2e-3);
    EXPECT_NEAR(g.mean()[1], m1, 2e-3);
    EXPECT_NEAR(g.covariance()(0, 0), S00 / Z - m0 * m0, 3e-3);
    EXPECT_NEAR(g.covariance()(1, 1), S11 / Z - m1 * m1, 3e-3);
    EXPECT_NEAR(g.covariance()(0, 1), S01 / Z - m0 * m1, 3e-3);
  }
}

TEST(GaussianField, TwoProjectionsUpdateTheJointBelief) {
  // eta = z0 / s + z1 / s with z0, z1 correlated: the same as one linear
  // probit on z0 + z1, whose closed form gives the answer.
  Eigen::Vector2d m(0.2, -0.4);
  Eigen::Matrix2d c;
  c << 1.0, 0.3, 0.3, 0.5;
  const double s = 0.7;
  GaussianField g(m, c);
  BinaryObservation o;
  o.u.terms = {{0, 1.0}};
  o.zeta.terms = {{1, 1.0 / s}};
  o.F = [s](double u) { return u / s; };
  o.yes = false;
  g.update(o);
  // Closed form on w = z0 + z1 ~ N(mw, vw), P(y = 0) = Phi(-w / s).
  const double mw = m.sum(), vw = c.sum();
  const double k = -mw / std::sqrt(s * s + vw);
  const double r = std_normal_pdf(k) / std_normal_cdf(k);
  const double dm = -vw * r / std::sqrt(s * s + vw);
  const double dv = -vw * vw * r * (k + r) / (s * s + vw);
  EXPECT_NEAR(g.mean().sum(), mw + dm, 1e-6);
  EXPECT_NEAR(g.covariance().sum(), vw + dv, 1e-6);
  // Each coordinate moves by its covariance with w (the projection update).
  const Eigen::Vector2d cw = c * Eigen::Vector2d::Ones();
  EXPECT_NEAR(g.mean()[0], m[0] + cw[0] / vw * dm, 1e-6);
  EXPECT_NEAR(g.covariance()(0, 1), c(0, 1) + cw[0] * cw[1] / (vw * vw) * dv, 1e-6);
}

TEST(GaussianField, PredictionAgreesWithTheUpdates) {
  BinaryObservation o = linear_probit(0.4, true, 0.04);
  const GaussianField g = one_d(0.5, 1.5);
  const Prediction p = g.predict(o);
  GaussianField yes = g, no = g;
  const double zy = std::exp(yes.update(o));
  o.yes = false;
  no.update(o);
  EXPECT_NEAR(p.p_yes, zy, 2e-3);
  // Law of total variance over the two outcomes.
  const double expected = 1.5 - (zy * yes.covariance()(0, 0) + (1 - zy) * no.covariance()(0, 0));
  EXPECT_NEAR(p.expected_var_u_reduction, expected, 0.02 * expected);
  // The evidence of a sequence is the sum of its log normalisers.
  GaussianField h = one_d(0.5, 1.5);
  const double a = h.update(linear_probit(0.4, true));
  const double b = h.update(linear_probit(0.4, false));
  EXPECT_NEAR(h.log_evidence(), a + b, 1e-12);
}

}  // namespace
}  // namespace catra::planner
