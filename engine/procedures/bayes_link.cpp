#include "engine/procedures/bayes_link.h"

#include <array>

#include <Eigen/Eigenvalues>
#include <boost/math/distributions/normal.hpp>

namespace catra {

namespace {

using planner::std_normal_cdf;
using planner::std_normal_pdf;

// Gauss-Hermite rule for E[g(Z)], Z ~ N(0, 1) (probabilists' weight
// exp(-z^2 / 2)), by Golub-Welsch: the nodes are the eigenvalues of the
// Jacobi matrix of the Hermite recurrence, the weights the squared first
// components of its eigenvectors. 32 nodes integrate the log-density link's
// moments to about 2e-5 at the prior's width (SD 2.8) and to better than
// 1e-6 once a belief is narrower than SD 1 (tests/engine/procedures/
// bayes_link_test.cpp); 64 would double the planner's time for digits no map
// shows.
struct HermiteRule {
  static constexpr int kNodes = 32;
  std::array<double, kNodes> z{}, w{};
  HermiteRule() {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(kNodes, kNodes);
    for (int k = 1; k < kNodes; ++k) J(k, k - 1) = J(k - 1, k) = std::sqrt(static_cast<double>(k));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(J);
    for (int k = 0; k < kNodes; ++k) {
      z[k] = eig.eigenvalues()[k];
      w[k] = eig.eigenvectors()(0, k) * eig.eigenvectors()(0, k);
    }
  }
};

const HermiteRule& hermite() {
  static const HermiteRule rule;
  return rule;
}

// The transmission exp(-exp(f)) of the log-density link.
double share_of(double f) { return std::exp(-std::exp(std::min(f, 700.0))); }

}  // namespace

double BayesLink::a(double f) const {
  switch (kind) {
    case Kind::kProbit: return std_normal_cdf(f);
    case Kind::kIdentity: return std::clamp(f, 0.0, 0.995);
    case Kind::kLogDensity: return 1.0 - share_of(f);
  }
  return 0.0;
}

double BayesLink::log_share(double f) const {
  switch (kind) {
    case Kind::kProbit: return planner::log_std_normal_cdf(-f);
    case Kind::kIdentity: return std::log(1.0 - std::clamp(f, 0.0, 0.995));
    case Kind::kLogDensity: return -std::exp(std::min(f, 700.0));
  }
  return 0.0;
}

double BayesLink::d_neg_log_share(double f) const {
  switch (kind) {
    case Kind::kProbit: return std_normal_pdf(f) / std::max(std_normal_cdf(-f), 1e-300);
    case Kind::kIdentity: return (f > 0.0 && f < 0.995) ? 1.0 / (1.0 - f) : 0.0;
    case Kind::kLogDensity: return std::exp(std::min(f, 700.0));
  }
  return 0.0;
}

double BayesLink::mean_a(double m, double v) const {
  switch (kind) {
    case Kind::kProbit: return std_normal_cdf(m / std::sqrt(1.0 + v));
    case Kind::kIdentity: return std::clamp(m, 0.0, 1.0);
    case Kind::kLogDensity: {
      const HermiteRule& h = hermite();
      const double s = std::sqrt(v);
      double e = 0.0;
      for (int k = 0; k < HermiteRule::kNodes; ++k) e += h.w[k] * share_of(m + s * h.z[k]);
      return 1.0 - e;
    }
  }
  return 0.0;
}

double BayesLink::d_mean_a(double m, double v) const {
  switch (kind) {
    case Kind::kProbit: {
      const double s = std::sqrt(1.0 + v);
      return std_normal_pdf(m / s) / s;
    }
    case Kind::kIdentity: return 1.0;
    case Kind::kLogDensity: {
      // E[a'(f)], a'(f) = exp(f) exp(-exp(f)).
      const HermiteRule& h = hermite();
      const double s = std::sqrt(v);
      double e = 0.0;
      for (int k = 0; k < HermiteRule::kNodes; ++k) {
        const double f = std::min(m + s * h.z[k], 700.0);
        e += h.w[k] * std::exp(f) * share_of(f);
      }
      return e;
    }
  }
  return 0.0;
}

double BayesLink::var_a(double m, double v) const {
  switch (kind) {
    case Kind::kProbit: {
      // E[Phi(f)^2] = Phi2(h, h; r), h = m / sqrt(1 + v), r = v / (1 + v)
      // = Phi(h) - 2 T(h, sqrt((1 - r) / (1 + r))) (Owen 1956).
      const double h = m / std::sqrt(1.0 + v);
      const double r = v / (1.0 + v);
      const double e2 = std_normal_cdf(h) - 2.0 * boost::math::owens_t(h, std::sqrt((1.0 - r) / (1.0 + r)));
      const double e = std_normal_cdf(h);
      return std::max(0.0, e2 - e * e);
    }
    case Kind::kIdentity: return v;
    case Kind::kLogDensity: {
      const HermiteRule& h = hermite();
      const double s = std::sqrt(v);
      double e = 0.0, e2 = 0.0;
      for (int k = 0; k < HermiteRule::kNodes; ++k) {
        const double t = share_of(m + s * h.z[k]);
        e += h.w[k] * t;
        e2 += h.w[k] * t * t;
      }
      return std::max(0.0, e2 - e * e);
    }
  }
  return 0.0;
}

double BayesLink::latent_of(double a) const {
  switch (kind) {
    case Kind::kProbit: return boost::math::quantile(boost::math::normal(), a);
    case Kind::kIdentity: return a;
    case Kind::kLogDensity: return std::log(-std::log(1.0 - a));
  }
  return 0.0;
}

}  // namespace catra
