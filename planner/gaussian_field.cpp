#include "planner/gaussian_field.h"

#include <algorithm>
#include <cmath>
#include <limits>


namespace catra::planner {

double std_normal_cdf(double x) { return 0.5 * std::erfc(-x * M_SQRT1_2); }
double std_normal_pdf(double x) { return std::exp(-0.5 * x * x) * (0.5 * M_2_SQRTPI * M_SQRT1_2); }
double log_std_normal_cdf(double x) {
  if (x > -30.0) return std::log(std_normal_cdf(x));
  // Mills-ratio asymptote: Phi(x) ~ phi(x) / -x.
  return -0.5 * x * x - std::log(-x) - 0.5 * std::log(2.0 * M_PI);
}

namespace {

// Moments of (u, zeta) under the tilted distribution, centred on their prior
// means, and the normaliser.
struct Tilted {
  double z = 0.0;
  double du = 0.0, dz = 0.0;         // mean shifts
  double vuu = 0.0, vuz = 0.0, vzz = 0.0;  // tilted covariance
};

struct Projected {
  double mu_u = 0.0, mu_z = 0.0;
  double vuu = 0.0, vuz = 0.0, vzz = 0.0;
};

double dot_form(const LinearForm& f, const Eigen::VectorXd& m) {
  double s = f.offset;
  for (const auto& [i, c] : f.terms) s += c * m[i];
  return s;
}

double quad_form(const LinearForm& f, const LinearForm& g, const Eigen::MatrixXd& cov) {
  double s = 0.0;
  for (const auto& [i, a] : f.terms) {
    for (const auto& [j, b] : g.terms) s += a * b * cov(i, j);
  }
  return s;
}

Projected project(const BinaryObservation& obs, const Eigen::VectorXd& m, const Eigen::MatrixXd& cov) {
  Projected p;
  p.mu_u = dot_form(obs.u, m);
  p.mu_z = dot_form(obs.zeta, m);
  p.vuu = std::max(0.0, quad_form(obs.u, obs.u, cov));
  p.vuz = quad_form(obs.u, obs.zeta, cov);
  p.vzz = std::max(0.0, quad_form(obs.zeta, obs.zeta, cov));
  return p;
}

// The tilted moments for outcome `yes`, by a trapezoid rule over u on
// +-8 SDs (fine, step 0.02) or +-6 (coarse, 0.25) with `step` (spectrally accurate for a
// Gaussian weight times a smooth function), zeta integrated in closed form.
// exp(-t^2 / 2) at the nodes k * step, k = 0..n (the rule is symmetric).
const std::vector<double>& weight_table(double step) {
  static const std::vector<double> fine = [] {
    std::vector<double> w;
    for (int k = 0; k <= 400; ++k) w.push_back(std::exp(-0.5 * (k * 0.02) * (k * 0.02)));
    return w;
  }();
  static const std::vector<double> coarse = [] {
    std::vector<double> w;
    for (int k = 0; k <= 24; ++k) w.push_back(std::exp(-0.5 * (k * 0.25) * (k * 0.25)));
    return w;
  }();
  return step < 0.1 ? fine : coarse;
}

// P(observed y | eta) = base + scale Phi(sign eta): the lapse and the forced
// answers of BinaryObservation folded into two constants.
struct AnswerMix {
  double base = 0.0, scale = 1.0;
};
AnswerMix answer_mix(const BinaryObservation& obs, bool yes) {
  const double free = 1.0 - obs.forced_yes - obs.forced_no;
  AnswerMix m;
  m.base = 0.5 * obs.lapse + (1.0 - obs.lapse) * (yes ? obs.forced_yes : obs.forced_no);
  m.scale = (1.0 - obs.lapse) * free;
  return m;
}

template <class Fn>
Tilted tilt(const Projected& p, Fn&& F, AnswerMix mix, bool yes, double step, double extra_var) {
  const double sd_u = std::sqrt(p.vuu);
  const bool point_u = sd_u < 1e-12;
  const double slope = point_u ? 0.0 : p.vuz / p.vuu;              // E[zeta | u] slope
  const double d = std::max(0.0, p.vzz - (point_u ? 0.0 : slope * p.vuz));  // Var(zeta | u)
  const double s = std::sqrt(1.0 + d + extra_var);
  const double sign = yes ? 1.0 : -1.0;
  double W = 0.0, Z = 0.0, Su = 0.0, Suu = 0.0, Sz = 0.0, Suz = 0.0, Szz = 0.0;
  const std::vector<double>& table = weight_table(step);
  const int n = point_u ? 0 : static_cast<int>(table.size()) - 1;
  for (int k = -n; k <= n; ++k) {
    const double t = k * step;
    const double w = point_u ? 1.0 : table[std::abs(k)];
    const double du = sd_u * t;
    const double c = slope * du;  // centred E[zeta | u]
    const double z = sign * (F(p.mu_u + du) + p.mu_z + c) / s;
    const double Phi = std_normal_cdf(z);
    const double phi = std_normal_pdf(z);
    const double m0 = mix.base + mix.scale * Phi;
    const double m1 = mix.scale * d * sign * phi / s;
    const double m2 = d * m0 - mix.scale * d * d * z * phi / (s * s);
    W += w;
    Z += w * m0;
    Su += w * du * m0;
    Suu += w * du * du * m0;
    Sz += w * (m1 + c * m0);
    Suz += w * du * (m1 + c * m0);
    Szz += w * (m2 + 2.0 * c * m1 + c * c * m0);
  }
  Tilted out;
  out.z = Z / W;
  const double zz = std::max(Z, std::numeric_limits<double>::min());
  out.du = Su / zz;
  out.dz = Sz / zz;
  out.vuu = std::max(0.0, Suu / zz - out.du * out.du);
  out.vuz = Suz / zz - out.du * out.dz;
  out.vzz = std::max(0.0, Szz / zz - out.dz * out.dz);
  return out;
}

Eigen::VectorXd sigma_times(const LinearForm& f, const Eigen::MatrixXd& cov) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(cov.rows());
  for (const auto& [i, c] : f.terms) v.noalias() += c * cov.col(i);
  return v;
}

constexpr double kFineStep = 0.02;
constexpr double kCoarseStep = 0.25;

}  // namespace

GaussianField::GaussianField(Eigen::VectorXd mean, Eigen::MatrixXd covariance)
    : mean_(std::move(mean)), cov_(std::move(covariance)) {}

std::pair<double, double> GaussianField::moments(const LinearForm& form) const {
  return {dot_form(form, mean_), std::max(0.0, quad_form(form, form, cov_))};
}

double GaussianField::update(const BinaryObservation& obs, Update method) {
  const Projected p = project(obs, mean_, cov_);
  Tilted t;
  if (method == Update::kLinearised) {
    const double h = 1e-5 * std::max(1.0, std::sqrt(p.vuu));
    const double f0 = obs.F(p.mu_u);
    const double slope = (obs.F(p.mu_u + h) - obs.F(p.mu_u - h)) / (2.0 * h);
    t = tilt(p, [&](double u) { return f0 + slope * (u - p.mu_u); }, answer_mix(obs, obs.yes), obs.yes, kFineStep,
             obs.extra_eta_var);
  } else {
    t = tilt(p, obs.F, answer_mix(obs, obs.yes), obs.yes, kFineStep, obs.extra_eta_var);
  }
  const double log_z = std::log(std::max(t.z, 1e-300));
  log_evidence_ += log_z;

  const bool two_d = !obs.zeta.empty() && p.vzz > 1e-14 && p.vuu > 1e-14 &&
                     p.vuu * p.vzz - p.vuz * p.vuz > 1e-10 * p.vuu * p.vzz;
  if (two_d) {
    // m' = m + K V^-1 dmu,  Sigma' = Sigma + K V^-1 (V' - V) V^-1 K^T,  K = Sigma P^T.
    Eigen::MatrixXd K(cov_.rows(), 2);
    K.col(0) = sigma_times(obs.u, cov_);
    K.col(1) = sigma_times(obs.zeta, cov_);
    Eigen::Matrix2d V, Vt;
    V << p.vuu, p.vuz, p.vuz, p.vzz;
    Vt << t.vuu, t.vuz, t.vuz, t.vzz;
    const Eigen::Matrix2d Vi = V.inverse();
    const Eigen::Vector2d dmu(t.du, t.dz);
    mean_.noalias() += K * (Vi * dmu);
    const Eigen::Matrix2d A = Vi * (Vt - V) * Vi;
    const Eigen::MatrixXd KA = K * A;
    cov_.noalias() += KA * K.transpose();
  } else if (p.vuu > 1e-14) {
    const Eigen::VectorXd k = sigma_times(obs.u, cov_);
    mean_.noalias() += k * (t.du / p.vuu);
    cov_.noalias() += k * k.transpose() * ((t.vuu - p.vuu) / (p.vuu * p.vuu));
  } else if (p.vzz > 1e-14) {
    const Eigen::VectorXd k = sigma_times(obs.zeta, cov_);
    mean_.noalias() += k * (t.dz / p.vzz);
    cov_.noalias() += k * k.transpose() * ((t.vzz - p.vzz) / (p.vzz * p.vzz));
  }
  // Keep the covariance symmetric against rounding (now and then: it drifts slowly).
  if (++updates_ % 64 == 0) cov_ = 0.5 * (cov_ + cov_.transpose()).eval();
  return log_z;
}

Prediction GaussianField::predict(const BinaryObservation& obs) const {
  // Both outcomes in one pass of the coarse rule: z(no) = -z(yes), so one
  // Phi per node serves both; only the moments of u are needed.
  const Projected p = project(obs, mean_, cov_);
  const std::vector<double>& table = weight_table(kCoarseStep);
  const double sd_u = std::sqrt(p.vuu);
  const bool point_u = sd_u < 1e-12;
  const double slope = point_u ? 0.0 : p.vuz / p.vuu;
  const double d = std::max(0.0, p.vzz - (point_u ? 0.0 : slope * p.vuz));
  const double inv_s = 1.0 / std::sqrt(1.0 + d + obs.extra_eta_var);
  const AnswerMix mix = answer_mix(obs, true);
  const int n = point_u ? 0 : static_cast<int>(table.size()) - 1;
  double W = 0.0, Z1 = 0.0, S1 = 0.0, S = 0.0;
  for (int k = -n; k <= n; ++k) {
    const double w = point_u ? 1.0 : table[std::abs(k)];
    const double du = sd_u * k * kCoarseStep;
    const double z = (obs.F(p.mu_u + du) + p.mu_z + slope * du) * inv_s;
    const double m1 = mix.base + mix.scale * std_normal_cdf(z);
    W += w;
    Z1 += w * m1;
    S1 += w * du * m1;
    S += w * du;
  }
  Prediction out;
  out.var_u = p.vuu;
  const double z1 = Z1 / W, z0 = 1.0 - z1;
  out.p_yes = z1;
  if (point_u || z1 <= 1e-12 || z0 <= 1e-12) return out;
  // Var(E[u | y]) = sum_y P(y) (E[u | y] - E[u])^2, E[u] = S / W (0 up to rule error).
  const double mean_all = S / W;
  const double e1 = S1 / Z1, e0 = (S - S1) / (W - Z1);
  out.expected_var_u_reduction =
      std::max(0.0, z1 * (e1 - mean_all) * (e1 - mean_all) + z0 * (e0 - mean_all) * (e0 - mean_all));
  return out;
}

}  // namespace catra::planner
