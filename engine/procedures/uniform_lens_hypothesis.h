// A lens of one uniform attenuation, as a hypothesis of strategy `bayes`
// (bayes_strategy.h): H0, a clear lens up to a haze a < the opacity
// criterion, and H2, a uniform cataract a >= the criterion. Exact over a grid
// of (a, Stiles-Crawford rho, fading threshold theta), each with its
// population prior (eye-model.md 6, studies/cohort.cpp): with the person's
// fading threshold a free parameter, scan answers alone cannot tell a haze
// seen by a sensitive person from a clear lens seen by an average one, and
// the posterior says so instead of trusting the population's 0.3.
#pragma once

#include <vector>

namespace catra {

// The likelihood's view of one scan or brightness answer on a uniform lens:
// what the geometry of the stimulus fixes (bayes_model.cpp fills it).
struct UniformLensQuestion {
  bool scan = true;
  // Scan: the footprint's share inside the pupil.
  double phi = 1.0;
  // Brightness: ln(L_i / L_j) + ln(phi_i / phi_j), and r_i^2 - r_j^2 (mm^2).
  double log_known_ratio = 0.0;
  double r2_difference_mm2 = 0.0;
  // Chances the answer is forced yes / no whatever the lens (a beam the
  // iris clipped as the eye moved: BinaryObservation's forced answers).
  double forced_yes = 0.0, forced_no = 0.0;
};

struct UniformLensModel {
  double lapse = 0.04;
  double fading_sd = 0.085;
  double weber = 0.089;
};

class UniformLensHypothesis {
 public:
  // a on `a_count` midpoints of [a_lo, a_hi); rho and theta on +-2.5 SD in
  // 11 and 9 steps (normal priors).
  UniformLensHypothesis(double a_lo, double a_hi, int a_count, double rho_mean, double rho_sd, double theta_mean,
                        double theta_sd, UniformLensModel model);

  // P(yes) at one grid point: "faded" for a scan, "test brighter" for a
  // brightness match (eye-model.md 6, with the lapse).
  double p_yes(const UniformLensQuestion& q, double a, double rho, double theta) const;
  // Predictive P(yes) under the posterior.
  double predictive_p_yes(const UniformLensQuestion& q) const;
  // Takes one answer; its log normaliser goes into the evidence.
  void update(const UniformLensQuestion& q, bool yes);

  double log_evidence() const { return log_evidence_; }
  struct Summary {
    double a_mean = 0.0, a_var = 0.0, rho_mean = 0.0, theta_mean = 0.0, theta_sd = 0.0;
  };
  Summary summary() const;

 private:
  struct Point {
    double a, rho, theta, log_w;
  };
  void marginalise();
  std::vector<Point> points_;
  // Marginals the predictive reads: a scan depends on (a, theta) only, a
  // brightness match on rho only (exact, and 100 times fewer terms).
  std::vector<std::pair<double, double>> a_theta_;  // (1 - a, theta) per point of that marginal
  std::vector<double> a_theta_w_, rho_, rho_w_;
  UniformLensModel model_;
  double log_evidence_ = 0.0;
};

}  // namespace catra
