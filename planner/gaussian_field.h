// A Gaussian belief over a latent vector z (a field over a lattice plus a few
// global unknowns), updated one binary answer at a time by assumed density
// filtering (ADF): after each answer the exact posterior "Gaussian prior x
// this answer's likelihood" is replaced by the Gaussian with the same mean and
// covariance (Minka 2001, section 3; Opper & Winther 1998). The log of each
// answer's normaliser is summed into the model evidence, which is what the
// hyperparameters and the model comparison of strategy `bayes` are chosen by.
//
// Every answer's likelihood depends on z through two linear projections,
//
//   eta = F(u) + zeta,   u = a.z + a0,   zeta = b.z + b0,
//   P(y = 1 | z) = lapse / 2 + (1 - lapse) (q1 + (1 - q1 - q0) Phi(eta))
//
// (y = 0: 1 - that), q1 and q0 the chances that something outside z forces
// the answer yes or no (a beam the iris clipped because the eye moved:
// strategy bayes's eye drift; a forced answer lapses like any other); both 0
// for most answers.
//
// with F a smooth scalar function (the task's psychometric argument as a
// function of the primary unknown, e.g. a cell's latent opacity) and zeta the
// part that enters linearly (a reference cell, the Stiles-Crawford rho).
// Under the Gaussian belief (u, zeta) is bivariate normal; given u, zeta is
// integrated out in closed form (a probit under a Gaussian is a probit), and
// u by a dense quadrature over +-8 SD, so the moments of (u, zeta) under the
// tilted distribution are exact to quadrature error even when the likelihood
// is sharp against the prior. The full belief follows from them by the
// rank-2 projection update (Minka 2001, Eq. 3.18 for a low-dimensional
// projection).
//
// `Update::kLinearised` is the cheaper alternative the issue asks us to
// compare: F replaced by its tangent at the current mean of u (the extended
// Kalman filter / statistical linearisation), after which everything is a
// probit of a Gaussian.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace catra::planner {

// Sparse linear form c.z + offset.
struct LinearForm {
  std::vector<std::pair<int, double>> terms;
  double offset = 0.0;
  bool empty() const { return terms.empty(); }
};

struct BinaryObservation {
  LinearForm u;
  LinearForm zeta;  // may be empty: eta = F(u) + zeta.offset
  std::function<double(double)> F;
  double lapse = 0.0;
  // Chances that the answer is forced yes (q1) or no (q0) whatever z is.
  double forced_yes = 0.0, forced_no = 0.0;
  bool yes = false;
  // Independent Gaussian noise added to eta (variance, in eta's units): what
  // a statistical linearisation leaves unexplained (strategy bayes's wide dots).
  double extra_eta_var = 0.0;
};

enum class Update { kQuadrature, kLinearised };

// Predictive summary of one candidate question, by a coarse version of the
// same quadrature (what the planner scores; `update` uses the fine one).
struct Prediction {
  double p_yes = 0.5;  // predictive P(y = 1)
  double var_u = 0.0;  // Var(u) now
  // Expected reduction of Var(u) over both outcomes. Through the projection
  // update, any linear form v.z loses in expectation
  // gain_factor * (v . Sigma a)^2, gain_factor = expected_var_u_reduction / var_u^2.
  double expected_var_u_reduction = 0.0;
  double gain_factor() const { return var_u > 0.0 ? expected_var_u_reduction / (var_u * var_u) : 0.0; }
};

class GaussianField {
 public:
  GaussianField(Eigen::VectorXd mean, Eigen::MatrixXd covariance);

  // Takes one answer; returns its log normaliser log P(y | answers so far).
  double update(const BinaryObservation& obs, Update method = Update::kQuadrature);

  // The predictive of a question by the coarse quadrature over u (not a
  // linearisation; the outcome in `obs` is ignored).
  Prediction predict(const BinaryObservation& obs) const;

  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& covariance() const { return cov_; }
  double log_evidence() const { return log_evidence_; }
  int size() const { return static_cast<int>(mean_.size()); }

  // Mean and variance of a linear form under the belief.
  std::pair<double, double> moments(const LinearForm& form) const;

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd cov_;
  double log_evidence_ = 0.0;
  int updates_ = 0;
};

// Phi and phi, and log Phi stable far into the lower tail.
double std_normal_cdf(double x);
double std_normal_pdf(double x);
double log_std_normal_cdf(double x);

}  // namespace catra::planner
