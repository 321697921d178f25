#include "planner/psychometric.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <boost/math/special_functions/erf.hpp>

namespace catra::planner {
namespace {

// Two outcomes: p[0] the first response, p[1] its complement.
inline void two_outcomes(double p0, double* p) {
  p0 = std::clamp(p0, 0.0, 1.0);
  p[0] = p0;
  p[1] = 1.0 - p0;
}

// Watson 2017, Eq. 11 (x and t in dB).
inline double weibull_db_p(double t, double b, double g, double d, double x) {
  return 1.0 - d - (1.0 - g - d) * std::exp(-std::pow(10.0, b * (x - t) / 20.0));
}

class TwoOutcomeFunction : public PsychometricFunction {
 public:
  TwoOutcomeFunction(std::vector<std::string> params, std::vector<std::string> stimuli)
      : params_(std::move(params)), stimuli_(std::move(stimuli)) {}
  const std::vector<std::string>& parameter_names() const override { return params_; }
  const std::vector<std::string>& stimulus_names() const override { return stimuli_; }
  int outcome_count() const override { return 2; }

 private:
  std::vector<std::string> params_;
  std::vector<std::string> stimuli_;
};

class WeibullDb final : public TwoOutcomeFunction {
 public:
  WeibullDb() : TwoOutcomeFunction({"threshold", "slope", "lower_asymptote", "lapse_rate"}, {"intensity"}) {}
  void probabilities(const double* th, const double* x, double* p) const override {
    two_outcomes(weibull_db_p(th[0], th[1], th[2], th[3], x[0]), p);
  }
};

class NormalCdf final : public TwoOutcomeFunction {
 public:
  NormalCdf() : TwoOutcomeFunction({"mean", "sd", "lapse_rate"}, {"intensity"}) {}
  void probabilities(const double* th, const double* x, double* p) const override {
    const double z = (x[0] - th[0]) / th[1];
    const double phi = 0.5 * boost::math::erfc(-z / std::sqrt(2.0));
    two_outcomes(th[2] + (1.0 - 2.0 * th[2]) * phi, p);
  }
};

// Watson 2017, Eq. 14: a linear (in dB) CSF floored at min_thresh.
class CsfWeibullDb final : public TwoOutcomeFunction {
 public:
  CsfWeibullDb()
      : TwoOutcomeFunction({"c0", "cf", "cw", "min_thresh", "slope", "lower_asymptote", "lapse_rate"},
                           {"contrast", "spatial_freq", "temporal_freq"}) {}
  void probabilities(const double* th, const double* x, double* p) const override {
    const double t = std::max(th[3], th[0] + th[1] * x[1] + th[2] * x[2]);
    two_outcomes(weibull_db_p(t, th[4], th[5], th[6], x[0]), p);
  }
};

class Logistic final : public TwoOutcomeFunction {
 public:
  Logistic() : TwoOutcomeFunction({"threshold", "slope", "lower_asymptote", "lapse_rate"}, {"intensity"}) {}
  void probabilities(const double* th, const double* x, double* p) const override {
    const double g = th[2], d = th[3];
    two_outcomes(g + (1.0 - g - d) / (1.0 + std::exp(-th[1] * (x[0] - th[0]))), p);
  }
};

class WeibullLinear final : public TwoOutcomeFunction {
 public:
  WeibullLinear() : TwoOutcomeFunction({"threshold", "slope", "lower_asymptote", "lapse_rate"}, {"intensity"}) {}
  void probabilities(const double* th, const double* x, double* p) const override {
    const double g = th[2], d = th[3];
    // Below zero intensity there is nothing to see: the guess rate.
    const double r = x[0] > 0.0 ? std::pow(x[0] / th[0], th[1]) : 0.0;
    two_outcomes(g + (1.0 - g - d) * (1.0 - std::exp(-r)), p);
  }
};

// The questplus package's scale "log10" (x and t in log10 units):
// p0 = 1 - d - (1 - g - d) exp(-10^(b (x - t))), i.e. Eq. 11 with b / 20 for b.
class WeibullLog10 final : public TwoOutcomeFunction {
 public:
  WeibullLog10() : TwoOutcomeFunction({"threshold", "slope", "lower_asymptote", "lapse_rate"}, {"intensity"}) {}
  void probabilities(const double* th, const double* x, double* p) const override {
    const double g = th[2], d = th[3];
    two_outcomes(1.0 - d - (1.0 - g - d) * std::exp(-std::pow(10.0, th[1] * (x[0] - th[0]))), p);
  }
};

struct Entry {
  const char* name;
  std::function<std::unique_ptr<PsychometricFunction>()> make;
};

const std::vector<Entry>& registry() {
  static const std::vector<Entry> r = {
      {"weibull_db", [] { return std::make_unique<WeibullDb>(); }},
      {"normal_cdf", [] { return std::make_unique<NormalCdf>(); }},
      {"csf_weibull_db", [] { return std::make_unique<CsfWeibullDb>(); }},
      {"logistic", [] { return std::make_unique<Logistic>(); }},
      {"weibull", [] { return std::make_unique<WeibullLinear>(); }},
      {"weibull_log10", [] { return std::make_unique<WeibullLog10>(); }},
  };
  return r;
}

}  // namespace

std::vector<std::string> psychometric_names() {
  std::vector<std::string> names;
  for (const Entry& e : registry()) names.emplace_back(e.name);
  return names;
}

Result<std::unique_ptr<PsychometricFunction>> make_psychometric(const std::string& name) {
  for (const Entry& e : registry())
    if (name == e.name) return e.make();
  std::string known;
  for (const Entry& e : registry()) known += (known.empty() ? "" : ", ") + std::string(e.name);
  return Error{"unknown psychometric function '" + name + "' (known: " + known + ")"};
}

}  // namespace catra::planner
