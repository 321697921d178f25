// A psychometric function: the probability of each of K outcomes of one trial
// given the observer's parameters theta and the stimulus x. QUEST+ (Watson
// 2017, J. Vision 17(3):10) tabulates it over a parameter grid and a stimulus
// grid (grid_posterior.h).
//
// Built-in functions, by registry name (outcome 0 is the "first" response,
// e.g. correct / seen; outcome 1 its complement; g = lower_asymptote,
// d = lapse_rate):
//   weibull_db      threshold t, slope b, g, d; intensity x in dB:
//                   p0 = 1 - d - (1 - g - d) exp(-10^(b (x - t) / 20))   (Watson 2017, Eq. 11)
//   normal_cdf      mean, sd, d; intensity x:  p0 = d + (1 - 2d) Phi((x - mean) / sd)
//   csf_weibull_db  c0, cf, cw, min_thresh, slope, g, d; stimuli contrast,
//                   spatial_freq, temporal_freq: weibull_db at x = contrast with
//                   t = max(min_thresh, c0 + cf spatial_freq + cw temporal_freq)  (Watson 2017, Eq. 14)
//   logistic        threshold, slope, g, d; intensity:
//                   p0 = g + (1 - g - d) / (1 + exp(-slope (x - threshold)))
//   weibull         threshold, slope, g, d; intensity x >= 0 (linear units):
//                   p0 = g + (1 - g - d) (1 - exp(-(x / threshold)^slope))
//   weibull_log10   threshold, slope, g, d; intensity x in log10 units (the
//                   questplus package's scale "log10"):
//                   p0 = 1 - d - (1 - g - d) exp(-10^(slope (x - threshold)))
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/base/error.h"

namespace catra::planner {

class PsychometricFunction {
 public:
  virtual ~PsychometricFunction() = default;
  // Names of theta's entries, in the order `probabilities` reads them.
  virtual const std::vector<std::string>& parameter_names() const = 0;
  // Names of x's entries, in the order `probabilities` reads them.
  virtual const std::vector<std::string>& stimulus_names() const = 0;
  // K, the number of outcomes; `p` receives K probabilities summing to 1.
  virtual int outcome_count() const = 0;
  virtual void probabilities(const double* theta, const double* x, double* p) const = 0;
};

// The registry's names, in a stable order.
std::vector<std::string> psychometric_names();
// The built-in function of that name, or an Error listing the known names.
Result<std::unique_ptr<PsychometricFunction>> make_psychometric(const std::string& name);

}  // namespace catra::planner
