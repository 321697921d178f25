// The built-in psychometric functions against hand-computed values of their
// formulas (psychometric.h), and the registry.
#include <gtest/gtest.h>

#include "planner/psychometric.h"

namespace catra::planner {
namespace {

std::unique_ptr<PsychometricFunction> make(const std::string& name) {
  auto f = make_psychometric(name);
  EXPECT_TRUE(f.ok()) << name;
  return std::move(f).value();
}

double first(const PsychometricFunction& f, std::vector<double> theta, std::vector<double> x) {
  double p[2];
  f.probabilities(theta.data(), x.data(), p);
  EXPECT_NEAR(p[0] + p[1], 1.0, 1e-15);
  return p[0];
}

TEST(Psychometric, RegistryKnowsTheBuiltInsAndRejectsOthers) {
  const std::vector<std::string> names = psychometric_names();
  EXPECT_EQ(names, (std::vector<std::string>{"weibull_db", "normal_cdf", "csf_weibull_db", "logistic", "weibull", "weibull_log10"}));
  for (const std::string& n : names) {
    auto f = make_psychometric(n);
    ASSERT_TRUE(f.ok());
    EXPECT_EQ((*f)->outcome_count(), 2);
  }
  auto bad = make_psychometric("gumbel");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("gumbel"), std::string::npos);
  EXPECT_NE(bad.error().message.find("weibull_db"), std::string::npos);
}

TEST(Psychometric, WeibullDbMatchesWatsonEq11) {
  auto f = make("weibull_db");
  EXPECT_EQ(f->parameter_names(), (std::vector<std::string>{"threshold", "slope", "lower_asymptote", "lapse_rate"}));
  EXPECT_EQ(f->stimulus_names(), (std::vector<std::string>{"intensity"}));
  // At threshold: 1 - d - (1 - g - d) / e.
  EXPECT_NEAR(first(*f, {-20, 3.5, 0.5, 0.02}, {-20}), 0.803417868237708, 1e-14);
  EXPECT_NEAR(first(*f, {-20, 3.5, 0.5, 0.02}, {-30}), 0.508460294384495, 1e-14);
  EXPECT_NEAR(first(*f, {-20, 3.5, 0.5, 0.02}, {20}), 0.98, 1e-14);   // ceiling 1 - d
  EXPECT_NEAR(first(*f, {-20, 3.5, 0.5, 0.02}, {-200}), 0.5, 1e-14);  // floor g
}

TEST(Psychometric, NormalCdf) {
  auto f = make("normal_cdf");
  EXPECT_EQ(f->parameter_names(), (std::vector<std::string>{"mean", "sd", "lapse_rate"}));
  EXPECT_NEAR(first(*f, {0, 2, 0.01}, {1}), 0.687633212048533, 1e-14);
  EXPECT_NEAR(first(*f, {3, 2, 0.01}, {3}), 0.5, 1e-14);
}

TEST(Psychometric, CsfWeibullDbFloorsTheThresholdAtMinThresh) {
  auto f = make("csf_weibull_db");
  EXPECT_EQ(f->parameter_names(),
            (std::vector<std::string>{"c0", "cf", "cw", "min_thresh", "slope", "lower_asymptote", "lapse_rate"}));
  EXPECT_EQ(f->stimulus_names(), (std::vector<std::string>{"contrast", "spatial_freq", "temporal_freq"}));
  // t = max(-32, -56 + 1.4 * 18) = -30.8
  EXPECT_NEAR(first(*f, {-56, 1.4, 0, -32, 3, 0.5, 0.01}, {-26, 18, 0}), 0.987423760471445, 1e-14);
  // t = max(-32, -56) = -32
  EXPECT_NEAR(first(*f, {-56, 1.4, 0, -32, 3, 0.5, 0.01}, {-26, 0, 0}), 0.989826030791164, 1e-14);
  // The temporal term: cw * temporal_freq moves the threshold like cf * spatial_freq.
  EXPECT_NEAR(first(*f, {-56, 0, 1.4, -32, 3, 0.5, 0.01}, {-26, 0, 18}), 0.987423760471445, 1e-14);
}

TEST(Psychometric, Logistic) {
  auto f = make("logistic");
  EXPECT_NEAR(first(*f, {1, 2, 0.5, 0.02}, {1.5}), 0.850908117742402, 1e-14);
  EXPECT_NEAR(first(*f, {1, 2, 0.5, 0.02}, {1}), 0.5 + 0.24, 1e-14);
}

TEST(Psychometric, WeibullLinear) {
  auto f = make("weibull");
  EXPECT_NEAR(first(*f, {2, 3, 0.5, 0.02}, {1}), 0.556401486759394, 1e-14);
  EXPECT_NEAR(first(*f, {2, 3, 0.5, 0.02}, {0}), 0.5, 1e-15);
}

// The questplus package's Weibull on scale "log10": its exponent
// 10^(b (x - t)) equals weibull_db's 10^(b (x' - t') / 20) when x' - t' =
// 20 (x - t), so each value is checked against weibull_db at that point.
TEST(Psychometric, WeibullLog10IsWeibullDbOnTwentyTimesTheDistance) {
  auto f = make("weibull_log10");
  auto db = make("weibull_db");
  EXPECT_EQ(f->parameter_names(), (std::vector<std::string>{"threshold", "slope", "lower_asymptote", "lapse_rate"}));
  // At threshold: 1 - d - (1 - g - d) / e, as weibull_db.
  EXPECT_NEAR(first(*f, {-1.0, 3.5, 0.5, 0.02}, {-1.0}), 0.803417868237708, 1e-14);
  // x - t = 0.15 log10 units: 10^(3.5 x 0.15), as weibull_db at x' - t' = 3 dB.
  EXPECT_NEAR(first(*f, {-1.0, 3.5, 0.5, 0.02}, {-0.85}), first(*db, {-20, 3.5, 0.5, 0.02}, {-17}), 1e-14);
  EXPECT_NEAR(first(*f, {-1.0, 3.5, 0.5, 0.02}, {-9.0}), 0.5, 1e-14);  // floor g
}

}  // namespace
}  // namespace catra::planner
