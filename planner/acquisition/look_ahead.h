// Acquisition functions of strategy bayes's planner: what one more answer is
// expected to teach, as pure functions of the current belief (nothing here
// changes it). The planner's score of a question is the sum of the two gains
// below divided by the answer's expected time (bayes_strategy.h); these are
// the parts with conformance tests (tests/planner/acquisition_test.cpp): zero
// for an answer whose outcome is certain, independent of the order of the
// latent dimensions, and equal to a brute-force average over both outcomes
// on small fields.
#pragma once

#include <Eigen/Dense>

#include "planner/gaussian_field.h"

namespace catra::planner::acquisition {

// Global look-ahead (in the spirit of GlobalMI / EAVC, Letham et al. 2022):
// the expected reduction of sum_n w_n Var(z_n) over the whole latent vector
// from one binary answer whose likelihood reads z through u = a.z. Through
// the projection update (gaussian_field.h) every linear form v.z loses in
// expectation gain_factor (v . Sigma a)^2, so the sum is
//     gain_factor * sum_n w_n (Sigma a)_n^2,
// with `prediction` the field's prediction for that answer. `weights` has
// one entry per latent dimension (zero for those that do not count).
double weighted_variance_reduction(const GaussianField& field, const Prediction& prediction, const LinearForm& u,
                                   const Eigen::VectorXd& weights);

// Model choice: the expected squared change of P(H) from one binary answer,
// E_y[(P(H | y) - P(H))^2] (= the expected reduction of the posterior
// variance of H's indicator, by the law of total variance), given the prior
// probabilities of H and of its alternative and P(yes) under each.
double hypothesis_variance_reduction(double p_h, double p_not_h, double p_yes_if_h, double p_yes_if_not_h);

// The expected time an answer costs the person: a trial that passes by itself
// when not answered (the automatic scan, eye-model.md 6) takes the response
// time when answered "yes" (P = p_yes) and its dwell otherwise; any other
// trial the response time.
double expected_answer_time_s(bool passes_by_itself, double p_yes, double dwell_s, double response_time_s);

}  // namespace catra::planner::acquisition
