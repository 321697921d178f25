#include "planner/acquisition/look_ahead.h"

#include <cmath>

namespace catra::planner::acquisition {

double weighted_variance_reduction(const GaussianField& field, const Prediction& prediction, const LinearForm& u,
                                   const Eigen::VectorXd& weights) {
  // Sigma a, one column of the covariance per term of u.
  Eigen::VectorXd sa = Eigen::VectorXd::Zero(field.size());
  for (const auto& [i, c] : u.terms) sa.noalias() += c * field.covariance().col(i);
  return prediction.gain_factor() * sa.cwiseProduct(sa).dot(weights);
}

double hypothesis_variance_reduction(double p_h, double p_not_h, double p_yes_if_h, double p_yes_if_not_h) {
  const double py = p_h * p_yes_if_h + p_not_h * p_yes_if_not_h;
  if (!(py > 1e-12 && py < 1.0 - 1e-12)) return 0.0;
  const double post1 = p_h * p_yes_if_h / py, post0 = p_h * (1.0 - p_yes_if_h) / (1.0 - py);
  return py * std::pow(post1 - p_h, 2) + (1.0 - py) * std::pow(post0 - p_h, 2);
}

double expected_answer_time_s(bool passes_by_itself, double p_yes, double dwell_s, double response_time_s) {
  return passes_by_itself ? p_yes * response_time_s + (1.0 - p_yes) * dwell_s : response_time_s;
}

}  // namespace catra::planner::acquisition
