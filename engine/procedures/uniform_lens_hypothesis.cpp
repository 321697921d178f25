#include "engine/procedures/uniform_lens_hypothesis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "planner/gaussian_field.h"

namespace catra {

namespace {
const double kLn10 = std::log(10.0);
}

UniformLensHypothesis::UniformLensHypothesis(double a_lo, double a_hi, int a_count, double rho_mean, double rho_sd,
                                             double theta_mean, double theta_sd, UniformLensModel model)
    : model_(model) {
  std::vector<double> log_prior;
  double mx = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < a_count; ++k) {
    const double a = a_lo + (a_hi - a_lo) * (k + 0.5) / a_count;
    for (int r = -5; r <= 5; ++r) {
      for (int t = -4; t <= 4; ++t) {
        const double zr = 0.5 * r, zt = 2.5 * t / 4.0;
        const double lp = -0.5 * (zr * zr + zt * zt);
        points_.push_back(Point{a, std::max(0.0, rho_mean + rho_sd * zr), theta_mean + theta_sd * zt, lp});
        mx = std::max(mx, lp);
      }
    }
  }
  double z = 0.0;
  for (const Point& p : points_) z += std::exp(p.log_w - mx);
  for (Point& p : points_) p.log_w -= mx + std::log(z);
  marginalise();
}

void UniformLensHypothesis::marginalise() {
  std::map<std::pair<double, double>, double> at;
  std::map<double, double> r;
  for (const Point& p : points_) {
    const double w = std::exp(p.log_w);
    at[{1.0 - p.a, p.theta}] += w;
    r[p.rho] += w;
  }
  a_theta_.clear(), a_theta_w_.clear(), rho_.clear(), rho_w_.clear();
  for (const auto& [k, w] : at) a_theta_.push_back(k), a_theta_w_.push_back(w);
  for (const auto& [k, w] : r) rho_.push_back(k), rho_w_.push_back(w);
}

double UniformLensHypothesis::p_yes(const UniformLensQuestion& q, double a, double rho, double theta) const {
  double eta;
  if (q.scan) {
    // delta = 1 - phi (1 - a); P(faded) = Phi((delta - theta) / fading_sd).
    eta = (1.0 - q.phi * (1.0 - a) - theta) / model_.fading_sd;
  } else {
    // ln(B_i / B_j): the uniform attenuation cancels, Stiles-Crawford does not.
    eta = (q.log_known_ratio - rho * kLn10 * q.r2_difference_mm2) / model_.weber;
  }
  const double free = 1.0 - q.forced_yes - q.forced_no;
  return 0.5 * model_.lapse + (1.0 - model_.lapse) * (q.forced_yes + free * planner::std_normal_cdf(eta));
}

double UniformLensHypothesis::predictive_p_yes(const UniformLensQuestion& q) const {
  double p = 0.0;
  if (q.scan) {
    for (std::size_t k = 0; k < a_theta_.size(); ++k) {
      p += a_theta_w_[k] * p_yes(q, 1.0 - a_theta_[k].first, 0.0, a_theta_[k].second);
    }
  } else {
    for (std::size_t k = 0; k < rho_.size(); ++k) p += rho_w_[k] * p_yes(q, 0.0, rho_[k], 0.0);
  }
  return p;
}

void UniformLensHypothesis::update(const UniformLensQuestion& q, bool yes) {
  double mx = -std::numeric_limits<double>::infinity();
  for (Point& pt : points_) {
    const double p = p_yes(q, pt.a, pt.rho, pt.theta);
    pt.log_w += std::log(yes ? p : 1.0 - p);
    mx = std::max(mx, pt.log_w);
  }
  double s = 0.0;
  for (const Point& pt : points_) s += std::exp(pt.log_w - mx);
  const double log_z = mx + std::log(s);
  log_evidence_ += log_z;
  for (Point& pt : points_) pt.log_w -= log_z;
  marginalise();
}

UniformLensHypothesis::Summary UniformLensHypothesis::summary() const {
  Summary s;
  double a2 = 0.0, t2 = 0.0;
  for (const Point& pt : points_) {
    const double w = std::exp(pt.log_w);
    s.a_mean += w * pt.a, a2 += w * pt.a * pt.a;
    s.rho_mean += w * pt.rho;
    s.theta_mean += w * pt.theta, t2 += w * pt.theta * pt.theta;
  }
  s.a_var = std::max(0.0, a2 - s.a_mean * s.a_mean);
  s.theta_sd = std::sqrt(std::max(0.0, t2 - s.theta_mean * s.theta_mean));
  return s;
}

}  // namespace catra
