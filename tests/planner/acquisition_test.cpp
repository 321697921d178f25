// Conformance of the acquisition functions (planner/acquisition/look_ahead.h):
// zero gain for an answer whose outcome is certain, independence of the order
// of the latent dimensions, and agreement with a brute-force average over both
// outcomes of the real update on small fields.
#include <cmath>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "planner/acquisition/look_ahead.h"
#include "planner/gaussian_field.h"

namespace catra::planner::acquisition {
namespace {

// A 4-dimensional field with correlated dimensions (a Matern-3/2 covariance
// on a line, spacing 0.5 length scales).
GaussianField small_field() {
  const int n = 4;
  Eigen::VectorXd mean(n);
  mean << -0.5, 0.2, 0.9, -1.1;
  Eigen::MatrixXd cov(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const double d = std::abs(a - b) * 0.5 * std::sqrt(3.0);
      cov(a, b) = 1.5 * (1.0 + d) * std::exp(-d);
    }
  }
  return GaussianField(mean, cov);
}

// A probit answer about dimension 1 (plus a little of dimension 2), sharp
// against the prior: P(yes) = lapse/2 + (1 - lapse) Phi(u / 0.4).
BinaryObservation answer_about(double lapse, double offset = 0.0) {
  BinaryObservation o;
  o.u.terms = {{1, 0.8}, {2, 0.2}};
  o.F = [offset](double u) { return (u + offset) / 0.4; };
  o.lapse = lapse;
  return o;
}

Eigen::VectorXd weights() {
  Eigen::VectorXd w(4);
  w << 1.0, 2.0, 0.5, 0.0;
  return w;
}

TEST(Acquisition, AnAnswerWhoseOutcomeIsCertainTeachesNothing) {
  const GaussianField g = small_field();
  // Far past the threshold with no lapse: "yes" for certain.
  const BinaryObservation certain = answer_about(0.0, 60.0);
  const Prediction p = g.predict(certain);
  EXPECT_GT(p.p_yes, 1.0 - 1e-9);
  EXPECT_NEAR(weighted_variance_reduction(g, p, certain.u, weights()), 0.0, 1e-9);
  // Model choice: the same P(yes) under both hypotheses, or a certain answer.
  EXPECT_EQ(hypothesis_variance_reduction(0.3, 0.7, 0.6, 0.6), 0.0);
  EXPECT_EQ(hypothesis_variance_reduction(0.3, 0.7, 1.0, 1.0), 0.0);
  EXPECT_EQ(hypothesis_variance_reduction(0.3, 0.7, 0.0, 0.0), 0.0);
  // A hypothesis already certain cannot change.
  EXPECT_EQ(hypothesis_variance_reduction(1.0, 0.0, 0.9, 0.1), 0.0);
  // And an informative answer does teach something.
  const BinaryObservation informative = answer_about(0.04);
  EXPECT_GT(weighted_variance_reduction(g, g.predict(informative), informative.u, weights()), 0.01);
  EXPECT_GT(hypothesis_variance_reduction(0.3, 0.7, 0.9, 0.1), 0.05);
}

TEST(Acquisition, TheOrderOfTheLatentDimensionsDoesNotMatter) {
  // Permute the dimensions of the field, the answer's form and the weights
  // alike: the same expected reduction.
  const GaussianField g = small_field();
  const BinaryObservation o = answer_about(0.04);
  const double reference = weighted_variance_reduction(g, g.predict(o), o.u, weights());
  const std::vector<int> perm = {3, 0, 2, 1};  // new index of old dimension k is perm[k]
  Eigen::VectorXd mean(4), w(4);
  Eigen::MatrixXd cov(4, 4);
  for (int a = 0; a < 4; ++a) {
    mean[perm[a]] = g.mean()[a];
    w[perm[a]] = weights()[a];
    for (int b = 0; b < 4; ++b) cov(perm[a], perm[b]) = g.covariance()(a, b);
  }
  const GaussianField gp(mean, cov);
  BinaryObservation op = o;
  op.u.terms = {{perm[2], 0.2}, {perm[1], 0.8}};  // the terms in another order too
  EXPECT_NEAR(weighted_variance_reduction(gp, gp.predict(op), op.u, w), reference, 1e-12 * std::abs(reference));
}

TEST(Acquisition, ExpectedReductionMatchesBruteForceOverBothOutcomes) {
  // Brute force: update a copy of the field with each outcome, weigh the
  // reductions of sum_n w_n Var(z_n) by the outcome's predictive
  // probability (from the update's own normaliser).
  for (const double offset : {0.0, -0.6, 0.9}) {
    const GaussianField g = small_field();
    const BinaryObservation o = answer_about(0.04, offset);
    const Eigen::VectorXd w = weights();
    const double before = g.covariance().diagonal().dot(w);
    double expected = 0.0, p_total = 0.0;
    for (const bool yes : {true, false}) {
      GaussianField after = g;
      BinaryObservation oy = o;
      oy.yes = yes;
      const double p = std::exp(after.update(oy));
      p_total += p;
      expected += p * (before - after.covariance().diagonal().dot(w));
    }
    EXPECT_NEAR(p_total, 1.0, 1e-6);
    const double predicted = weighted_variance_reduction(g, g.predict(o), o.u, w);
    // The prediction uses a coarser quadrature than the update (gaussian_field.h).
    EXPECT_NEAR(predicted, expected, 0.02 * expected) << "offset " << offset;
  }
}

TEST(Acquisition, ModelChoiceGainIsTheExpectedFallOfTheIndicatorsVariance) {
  // Law of total variance: pi (1 - pi) = E_y[post_y (1 - post_y)] + Var_y(post_y).
  for (const auto& [pi, p1, p0] : std::vector<std::tuple<double, double, double>>{
           {0.5, 0.9, 0.2}, {0.1, 0.55, 0.5}, {0.97, 0.3, 0.8}, {0.4, 0.02, 0.98}}) {
    const double py = pi * p1 + (1.0 - pi) * p0;
    const double post_yes = pi * p1 / py, post_no = pi * (1.0 - p1) / (1.0 - py);
    const double remaining = py * post_yes * (1.0 - post_yes) + (1.0 - py) * post_no * (1.0 - post_no);
    EXPECT_NEAR(hypothesis_variance_reduction(pi, 1.0 - pi, p1, p0), pi * (1.0 - pi) - remaining, 1e-12);
  }
}

TEST(Acquisition, AnUnansweredScanCostsItsDwell) {
  EXPECT_DOUBLE_EQ(expected_answer_time_s(true, 0.25, 0.5, 1.2), 0.25 * 1.2 + 0.75 * 0.5);
  EXPECT_DOUBLE_EQ(expected_answer_time_s(false, 0.25, 0.5, 1.2), 1.2);
}

}  // namespace
}  // namespace catra::planner::acquisition
