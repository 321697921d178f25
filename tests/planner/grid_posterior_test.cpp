// QUEST+ on a grid: the replay of Watson 2017's examples (as the questplus
// package's tests replay them), posterior mass, the expected-entropy
// criterion against a brute-force reference, the conformance checks every
// acquisition passes (order independence, zero gain for a certain outcome),
// the psi-marginal choice, estimates, and input errors.
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include <gtest/gtest.h>

#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

namespace catra::planner {
namespace {

std::vector<double> range(double lo, double hi, double step = 1.0) {
  std::vector<double> v;
  for (int i = 0; lo + i * step <= hi + 1e-9; ++i) v.push_back(lo + i * step);
  return v;
}

std::unique_ptr<PsychometricFunction> fn(const std::string& name) { return std::move(make_psychometric(name)).value(); }

GridSpec threshold_spec(std::vector<double> slopes = {3.5}, std::vector<double> lapses = {0.02}) {
  GridSpec s;
  s.parameters = {{"threshold", range(-40, 0)}, {"slope", slopes}, {"lower_asymptote", {0.5}}, {"lapse_rate", lapses}};
  s.stimuli = {{"intensity", range(-40, 0)}};
  s.outcomes = {"correct", "incorrect"};
  return s;
}

GridPosterior make_posterior(const PsychometricFunction& f, GridSpec spec) {
  auto g = GridPosterior::create(f, std::move(spec));
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
  return std::move(g).value();
}

std::string error_of(const PsychometricFunction& f, GridSpec spec) {
  auto g = GridPosterior::create(f, std::move(spec));
  EXPECT_FALSE(g.ok());
  return g.ok() ? "" : g.error().message;
}

// Replays a published sequence, telling the stimulus the reference showed.
// Each next stimulus must match, except where the reference's stimulus ties
// ours (expected entropy within relative 1e-9): there our rule takes the
// first in grid order where questplus takes numpy's exact argmin. Returns the
// number of such ties.
int replay(GridPosterior& q, const std::vector<double>& expected, const std::vector<int>& correct) {
  EXPECT_EQ(expected.size(), correct.size());
  int ties = 0;
  for (std::size_t t = 0; t < expected.size(); ++t) {
    const StimulusChoice c = q.next();
    if (c.stimulus[0] != expected[t]) {
      const auto at = static_cast<std::size_t>(expected[t] + 40);  // stimuli are -40..0 dB
      EXPECT_LE(q.expected_entropies()[at] - c.expected_entropy, 1e-9 * c.expected_entropy)
          << "trial " << t << ": chose " << c.stimulus[0] << ", reference " << expected[t];
      ++ties;
    }
    EXPECT_TRUE(q.update({expected[t]}, correct[t] ? "correct" : "incorrect").ok());
  }
  return ties;
}

// 1 = Correct, 0 = Incorrect.
std::vector<int> answers(const std::string& s) {
  std::vector<int> v;
  for (char c : s) v.push_back(c == 'C' ? 1 : 0);
  return v;
}

TEST(GridPosterior, WatsonExample1FirstStimulusIsMinus18Db) {
  auto f = fn("weibull_db");
  GridPosterior q = make_posterior(*f, threshold_spec());
  const StimulusChoice c = q.next();
  EXPECT_EQ(c.stimulus, std::vector<double>{-18});
  EXPECT_EQ(c.index, 22u);
  EXPECT_NEAR(q.entropy(), std::log(41.0), 1e-12);
  EXPECT_LT(c.expected_entropy, q.entropy());
}

TEST(GridPosterior, WatsonExample1ReplayMatchesQuestplus) {
  // Watson 2017 example 1 {1, 1, 2}, as replayed by questplus's test_threshold.
  auto f = fn("weibull_db");
  GridPosterior q = make_posterior(*f, threshold_spec());
  const int ties = replay(q,
         {-18, -22, -25, -28, -30, -22, -13, -15, -16, -18, -19, -20, -21, -22, -23, -19,
          -20, -20, -18, -18, -19, -17, -17, -18, -18, -18, -19, -19, -19, -19, -19, -19},
         answers("CCCCIICCCCCCCCICCICCICCCCCCCCCCC"));
  EXPECT_EQ(ties, 0);
  EXPECT_EQ(q.mode()[0], -20);
  EXPECT_EQ(q.responses(), 32);
  EXPECT_EQ(q.outcome_counts(), (std::vector<int>{27, 5}));
}

TEST(GridPosterior, WatsonThresholdSlopeReplayMatchesQuestplus) {
  auto f = fn("weibull_db");
  GridPosterior q = make_posterior(*f, threshold_spec({2, 3, 4, 5}));
  const int ties = replay(q,
         {-18, -22, -12, -13, -15, -16, -17, -18, -19, -21, -24, -25, -26, -27, -21, -22,
          -23, -20, -20, -20, -21, -19, -19, -20, -20, -20, -19, -19, -19, -19, -19, -20,
          -20, -20, -20, -20, -21, -21, -20, -20, -20, -19, -18, -18, -19, -19, -19, -18,
          -18, -17, -18, -18, -18, -17, -17, -17, -17, -17, -17, -17, -18, -18, -18, -18},
         answers("CICCCCCCCCCCCICCICCCICCCCICCCCCCCCCCCICCIICCCCICICCCICCCCCCCCCCC"));
  EXPECT_EQ(ties, 0);
  EXPECT_EQ(q.mode(), (std::vector<double>{-20, 3, 0.5, 0.02}));
}

TEST(GridPosterior, WatsonExample2ThresholdSlopeLapseReplayMatchesQuestplus) {
  auto f = fn("weibull_db");
  GridPosterior q = make_posterior(*f, threshold_spec({2, 3, 4, 5}, {0, 0.01, 0.02, 0.03, 0.04}));
  const int ties = replay(q,
         {-18, -22, -25, -28, -30, -21, -12, -14, -15, -16, -18, -19, -20, -22, -23, -18, -19, -16, -17,
          -17, -18, -18, -18, -19, -19, -17, -17, -18, -18, -18, -18, -19, -19, -20, -18, -18, -18, -18,
          -18, -19, -19, -19, -19, -20, -18, -18, -18, -18, -18, -18, -18, -18, -18, -19, -19, -19, -20,
          -18, -18, -18, -18, -19, -19, -19, -18, -18, -18, -18, -19, -19, -19, -19, -19, -19, -19, -19,
          -20, -21, -19, -19, -19, -19, -19, -19, -19, -18, -19, -19, -16, -16, -16, -16, -16, -16, 0,
          0,   -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -21, -21, -19, -19,
          -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19, -19},
         answers("CCCCIICCCCCCCCICICCCCCCCICCCCCCCCICCCCCCCCCICCCICCCCCCCCICCCCCCICCCCCCCCCCCCCICICCCCICCICCCCCCC"
                 "ICCCCCCCCCCCCCCCICCCICIICCCCICCCC"));
  EXPECT_LE(ties, 2);  // trials 94 and 95: -5 and 0 dB tie at a lapse-only answer
  EXPECT_EQ(q.mode(), (std::vector<double>{-20, 5, 0.5, 0.04}));
}

TEST(GridPosterior, WatsonExample4CsfReplayMatchesQuestplus) {
  // Watson 2017 example 4 {2, 3, 2}, as replayed by questplus's
  // test_spatial_contrast_sensitivity.
  auto f = fn("csf_weibull_db");
  GridSpec s;
  s.parameters = {{"min_thresh", range(-50, -30, 2)}, {"c0", range(-60, -40, 2)}, {"cf", range(0.8, 1.6, 0.2)},
                  {"cw", {0}}, {"slope", {3}}, {"lower_asymptote", {0.5}}, {"lapse_rate", {0.01}}};
  s.stimuli = {{"contrast", range(-50, 0, 2)}, {"spatial_freq", range(0, 40, 2)}, {"temporal_freq", {0}}};
  s.outcomes = {"correct", "incorrect"};
  GridPosterior q = make_posterior(*f, s);
  const std::vector<double> contrasts = {0,   -4, 0,   0,   -38, 0,   -40, 0,   -26, -26, 0,   -36, -36, 0,   -26, -26,
                                         -2,  -26, -6, -26, 0,   -26, 0,   -26, -32, -32, -34, -34, 0,   -26, 0,   -26};
  const std::vector<double> freqs = {40, 40, 34, 36, 0,  38, 0, 38, 18, 18, 40, 0,  0,  40, 20, 20,
                                     40, 22, 40, 20, 40, 18, 40, 18, 0,  0,  0, 0,  40, 18, 38, 18};
  const std::vector<int> correct = answers("CICCCCICCCCCICCCCCIICCCCCCCIICCC");
  int ties = 0;
  for (std::size_t t = 0; t < contrasts.size(); ++t) {
    const StimulusChoice c = q.next();
    const std::vector<double> reference = {contrasts[t], freqs[t], 0};
    if (c.stimulus != reference) {
      const std::size_t at = static_cast<std::size_t>((contrasts[t] + 50) / 2) * 21 + static_cast<std::size_t>(freqs[t] / 2);
      EXPECT_LE(q.expected_entropies()[at] - c.expected_entropy, 1e-9 * c.expected_entropy) << "trial " << t;
      ++ties;
    }
    ASSERT_TRUE(q.update(reference, correct[t] ? "correct" : "incorrect").ok());
  }
  EXPECT_EQ(ties, 0);
  const std::vector<double> m = q.mode();
  EXPECT_EQ(m[0], -32);
  EXPECT_EQ(m[1], -56);
  EXPECT_NEAR(m[2], 1.4, 1e-9);
}

TEST(GridPosterior, PosteriorMassSumsToOne) {
  auto f = fn("weibull_db");
  GridPosterior q = make_posterior(*f, threshold_spec({2, 3, 4, 5}, {0, 0.02, 0.04}));
  for (int t = 0; t < 20; ++t) {
    const StimulusChoice c = q.next();
    ASSERT_TRUE(q.update(c.stimulus, t % 3 == 0 ? 1 : 0).ok());
    const double sum = std::accumulate(q.posterior().begin(), q.posterior().end(), 0.0);
    EXPECT_NEAR(sum, 1.0, 1e-12);
    for (double p : q.posterior()) EXPECT_GE(p, 0.0);
  }
}

// A function whose outcome is certain at one stimulus: at intensity 99 the
// first outcome has probability 1 whatever the parameters.
class CertainAt99 final : public PsychometricFunction {
 public:
  const std::vector<std::string>& parameter_names() const override { return params_; }
  const std::vector<std::string>& stimulus_names() const override { return stimuli_; }
  int outcome_count() const override { return 2; }
  void probabilities(const double* th, const double* x, double* p) const override {
    if (x[0] == 99) {
      p[0] = 1.0;
    } else {
      p[0] = 1.0 - th[1] - (1.0 - 0.5 - th[1]) * std::exp(-std::pow(10.0, 3.0 * (x[0] - th[0]) / 20.0));
    }
    p[1] = 1.0 - p[0];
  }

 private:
  std::vector<std::string> params_{"threshold", "lapse_rate"};
  std::vector<std::string> stimuli_{"intensity"};
};

GridSpec certain_spec() {
  GridSpec s;
  s.parameters = {{"threshold", range(-10, 0)}, {"lapse_rate", {0.0, 0.05}}};
  std::vector<double> x = range(-12, 2);
  x.push_back(99);
  s.stimuli = {{"intensity", x}};
  s.outcomes = {"yes", "no"};
  return s;
}

TEST(GridPosterior, CertainOutcomeLeavesPosteriorUnchangedAndGivesNoInformation) {
  CertainAt99 f;
  GridPosterior q = make_posterior(f, certain_spec());
  ASSERT_TRUE(q.update({-5}, "yes").ok());
  ASSERT_TRUE(q.update({-3}, "no").ok());
  const std::vector<double> before = q.posterior();
  const std::size_t s99 = q.stimulus_points() - 1;
  EXPECT_NEAR(q.expected_entropies()[s99], q.entropy(), 1e-12);
  ASSERT_TRUE(q.update({99}, "yes").ok());
  for (std::size_t n = 0; n < before.size(); ++n) EXPECT_NEAR(q.posterior()[n], before[n], 1e-15);
  EXPECT_NE(q.next().index, s99);
  // The impossible answer there is refused and changes nothing.
  const Status st = q.update({99}, "no");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("no"), std::string::npos);
  EXPECT_EQ(q.responses(), 3);
}

TEST(GridPosterior, CertainOutcomeGivesNoInformationUnderPsiMarginalToo) {
  CertainAt99 f;
  GridSpec s = certain_spec();
  s.marginalise = {"lapse_rate"};
  GridPosterior q = make_posterior(f, s);
  ASSERT_TRUE(q.update({-5}, "yes").ok());
  EXPECT_NEAR(q.expected_entropies()[q.stimulus_points() - 1], q.criterion_entropy(), 1e-12);
}

TEST(GridPosterior, ExpectedEntropyIndependentOfCandidateOrder) {
  auto f = fn("weibull_db");
  GridSpec a = threshold_spec({2, 3, 4, 5}, {0, 0.02});
  GridSpec b = a;
  std::vector<double> permuted = a.stimuli[0].values;
  std::reverse(permuted.begin(), permuted.end());
  std::rotate(permuted.begin(), permuted.begin() + 7, permuted.end());
  b.stimuli[0].values = permuted;
  GridPosterior qa = make_posterior(*f, a);
  GridPosterior qb = make_posterior(*f, b);
  const std::vector<std::pair<double, int>> trials = {{-18, 1}, {-22, 0}, {-12, 1}, {-30, 0}, {-20, 1}};
  for (const auto& [x, k] : trials) {
    ASSERT_TRUE(qa.update({x}, k).ok());
    ASSERT_TRUE(qb.update({x}, k).ok());
  }
  for (std::size_t s = 0; s < qb.stimulus_points(); ++s) {
    const double x = permuted[s];
    const std::size_t in_a = static_cast<std::size_t>(x + 40);
    EXPECT_NEAR(qb.expected_entropies()[s], qa.expected_entropies()[in_a], 1e-12) << x;
  }
  EXPECT_EQ(qa.next().stimulus, qb.next().stimulus);
}

// sum_k p_k H(posterior after k), written out with logarithms of the
// normalised posteriors, over a marginal given by `group` (point -> cell).
double brute_expected_entropy(const GridPosterior& q, const PsychometricFunction& f, std::size_t s,
                              const std::vector<std::size_t>& group, std::size_t cells) {
  const GridSpec& spec = q.spec();
  const std::vector<double> x = q.stimulus_at(s);
  double e = 0.0;
  for (int k = 0; k < 2; ++k) {
    std::vector<double> u(q.parameter_points());
    // Declared order here equals the function's order.
    std::size_t n = 0;
    for (double t : spec.parameters[0].values)
      for (double sl : spec.parameters[1].values)
        for (double g : spec.parameters[2].values)
          for (double d : spec.parameters[3].values) {
            double theta[4] = {t, sl, g, d}, p[2];
            f.probabilities(theta, x.data(), p);
            u[n] = q.posterior()[n] * p[k];
            ++n;
          }
    const double pk = std::accumulate(u.begin(), u.end(), 0.0);
    std::vector<double> m(cells, 0.0);
    for (std::size_t i = 0; i < u.size(); ++i) m[group[i]] += u[i] / pk;
    double h = 0.0;
    for (double v : m)
      if (v > 0) h -= v * std::log(v);
    e += pk * h;
  }
  return e;
}

TEST(GridPosterior, ExpectedEntropyMatchesBruteForceOnATinyGrid) {
  auto f = fn("weibull_db");
  GridSpec s;
  s.parameters = {{"threshold", {-20, -15, -10}}, {"slope", {2, 4}}, {"lower_asymptote", {0.5}}, {"lapse_rate", {0, 0.05}}};
  s.stimuli = {{"intensity", {-25, -18, -14, -9, -2}}};
  s.outcomes = {"correct", "incorrect"};
  s.prior = {{1, 2, 3}, {1, 1}, {1}, {3, 1}};
  GridPosterior q = make_posterior(*f, s);
  ASSERT_TRUE(q.update({-14}, 0).ok());
  std::vector<std::size_t> joint(q.parameter_points());
  std::iota(joint.begin(), joint.end(), std::size_t{0});
  for (std::size_t st = 0; st < q.stimulus_points(); ++st)
    EXPECT_NEAR(q.expected_entropies()[st], brute_expected_entropy(q, *f, st, joint, joint.size()), 1e-12);

  // Psi-marginal over the lapse rate (the last dimension): cells = n / 2.
  s.marginalise = {"lapse_rate"};
  GridPosterior m = make_posterior(*f, s);
  ASSERT_TRUE(m.update({-14}, 0).ok());
  std::vector<std::size_t> by_threshold_slope(m.parameter_points());
  for (std::size_t n = 0; n < by_threshold_slope.size(); ++n) by_threshold_slope[n] = n / 2;
  for (std::size_t st = 0; st < m.stimulus_points(); ++st)
    EXPECT_NEAR(m.expected_entropies()[st], brute_expected_entropy(m, *f, st, by_threshold_slope, 6), 1e-12);

  // Marginalising a leading dimension (threshold): cells = n % 4.
  s.marginalise = {"threshold"};
  GridPosterior t = make_posterior(*f, s);
  ASSERT_TRUE(t.update({-14}, 0).ok());
  std::vector<std::size_t> by_slope_lapse(t.parameter_points());
  for (std::size_t n = 0; n < by_slope_lapse.size(); ++n) by_slope_lapse[n] = n % 4;
  for (std::size_t st = 0; st < t.stimulus_points(); ++st)
    EXPECT_NEAR(t.expected_entropies()[st], brute_expected_entropy(t, *f, st, by_slope_lapse, 4), 1e-12);
}

// A lapse probe: at intensity 100 the answer reveals the lapse rate exactly
// and says nothing of the threshold.
class LapseProbe final : public PsychometricFunction {
 public:
  const std::vector<std::string>& parameter_names() const override { return params_; }
  const std::vector<std::string>& stimulus_names() const override { return stimuli_; }
  int outcome_count() const override { return 2; }
  void probabilities(const double* th, const double* x, double* p) const override {
    if (x[0] >= 100) {
      p[0] = th[1] > 0 ? 1.0 : 0.0;
    } else {
      p[0] = 1.0 - th[1] - (0.5 - th[1]) * std::exp(-std::pow(10.0, 3.5 * (x[0] - th[0]) / 20.0));
    }
    p[1] = 1.0 - p[0];
  }

 private:
  std::vector<std::string> params_{"threshold", "lapse_rate"};
  std::vector<std::string> stimuli_{"intensity"};
};

TEST(GridPosterior, PsiMarginalChoiceIgnoresTheLapseDimension) {
  LapseProbe f;
  GridSpec s;
  s.parameters = {{"lapse_rate", {0.0, 0.04}}, {"threshold", range(-40, 0)}};
  std::vector<double> x = range(-40, 0);
  x.push_back(100);
  s.stimuli = {{"intensity", x}};
  s.outcomes = {"correct", "incorrect"};
  // Joint entropy: the probe removes log 2 exactly, more than any binary
  // answer about a noisy threshold can.
  GridPosterior joint = make_posterior(f, s);
  EXPECT_EQ(joint.next().stimulus, std::vector<double>{100});
  EXPECT_NEAR(joint.next().expected_entropy, joint.entropy() - std::log(2.0), 1e-12);
  // Psi-marginal: the probe tells nothing about the threshold.
  s.marginalise = {"lapse_rate"};
  GridPosterior psi = make_posterior(f, s);
  EXPECT_NEAR(psi.expected_entropies().back(), psi.criterion_entropy(), 1e-12);
  EXPECT_NEAR(psi.criterion_entropy(), std::log(41.0), 1e-12);
  const StimulusChoice c = psi.next();
  EXPECT_LT(c.stimulus[0], 100);
  EXPECT_LT(c.expected_entropy, psi.criterion_entropy());
}

TEST(GridPosterior, TiesGoToTheFirstCandidate) {
  CertainAt99 f;
  GridSpec s;
  s.parameters = {{"threshold", {0}}, {"lapse_rate", {0}}};  // one point: every candidate ties at 0
  s.stimuli = {{"intensity", {-3, 99, 5}}};
  s.outcomes = {"yes", "no"};
  GridPosterior q = make_posterior(f, s);
  EXPECT_EQ(q.next().index, 0u);
  EXPECT_EQ(q.next().expected_entropy, 0.0);
}

TEST(GridPosterior, EstimatesOfAKnownMarginal) {
  auto f = fn("weibull_db");
  GridSpec s;
  s.parameters = {{"threshold", {1, 2, 3, 4}}, {"slope", {2, 3}}, {"lower_asymptote", {0.5}}, {"lapse_rate", {0.02}}};
  s.stimuli = {{"intensity", {0}}};
  s.outcomes = {"correct", "incorrect"};
  s.prior = {{1, 2, 3, 4}, {3, 1}, {1}, {1}};
  GridPosterior q = make_posterior(*f, s);
  const std::size_t t = *q.parameter_index("threshold");
  const std::size_t sl = *q.parameter_index("slope");
  EXPECT_EQ(t, 0u);
  EXPECT_FALSE(q.parameter_index("bias").has_value());
  EXPECT_NEAR(q.mean(t), 3.0, 1e-12);  // (1 + 4 + 9 + 16) / 10
  EXPECT_NEAR(q.sd(t), 1.0, 1e-12);    // 0.1*4 + 0.2*1 + 0 + 0.4*1
  EXPECT_NEAR(q.mean(sl), 2.25, 1e-12);
  EXPECT_NEAR(q.sd(sl), std::sqrt(0.75 * 0.0625 + 0.25 * 0.5625), 1e-12);
  EXPECT_EQ(q.quantile(t, 0.5), 3);
  EXPECT_EQ(q.quantile(t, 0.1), 1);   // CDF 0.1 >= 0.1
  EXPECT_EQ(q.quantile(t, 0.11), 2);
  EXPECT_EQ(q.quantile(t, 1.0), 4);
  EXPECT_EQ(q.credible_interval(t, 0.8), (std::pair<double, double>{1, 4}));
  EXPECT_EQ(q.credible_interval(t, 0.4), (std::pair<double, double>{2, 4}));  // quantiles 0.3, 0.7
  EXPECT_EQ(q.mode(), (std::vector<double>{4, 2, 0.5, 0.02}));
  double h = 0.0;
  for (double a : {0.1, 0.2, 0.3, 0.4})
    for (double b : {0.75, 0.25}) h -= a * b * std::log(a * b);
  EXPECT_NEAR(q.entropy(), h, 1e-12);
  // The posterior is row-major over the declared parameters, last fastest.
  EXPECT_NEAR(q.posterior()[0], 0.1 * 0.75, 1e-15);
  EXPECT_NEAR(q.posterior()[1], 0.1 * 0.25, 1e-15);
  EXPECT_NEAR(q.posterior()[2], 0.2 * 0.75, 1e-15);
}

TEST(GridPosterior, QuantileOfUnsortedValuesUsesTheirOrder) {
  auto f = fn("weibull_db");
  GridSpec s = threshold_spec();
  s.parameters[0].values = {4, 1, 3, 2};
  s.prior = {{0.4, 0.1, 0.3, 0.2}, {1}, {1}, {1}};
  GridPosterior q = make_posterior(*f, s);
  EXPECT_EQ(q.quantile(0, 0.5), 3);
  EXPECT_EQ(q.quantile(0, 0.05), 1);
}

TEST(GridPosterior, ModeTakesTheFirstMaximum) {
  auto f = fn("weibull_db");
  GridPosterior q = make_posterior(*f, threshold_spec({2, 3}));
  EXPECT_EQ(q.mode(), (std::vector<double>{-40, 2, 0.5, 0.02}));
}

TEST(GridPosterior, ParameterAndStimulusOrderMayDifferFromTheFunctions) {
  auto f = fn("csf_weibull_db");
  GridSpec s;
  s.parameters = {{"min_thresh", {-32}}, {"c0", {-56, -50}}, {"cf", {1.4}}, {"cw", {0}},
                  {"slope", {3}}, {"lower_asymptote", {0.5}}, {"lapse_rate", {0.01}}};
  s.stimuli = {{"spatial_freq", {0, 18}}, {"temporal_freq", {0}}, {"contrast", {-30, -26}}};
  s.outcomes = {"correct", "incorrect"};
  GridPosterior q = make_posterior(*f, s);
  ASSERT_TRUE(q.update({18, 0, -26}, "correct").ok());
  // Posterior ratio = likelihood ratio at c0 = -56 (t = -30.8) and -50 (t = -32 floor... -50 + 25.2 = -24.8).
  double pa[2], pb[2];
  const double ta[7] = {-56, 1.4, 0, -32, 3, 0.5, 0.01}, tb[7] = {-50, 1.4, 0, -32, 3, 0.5, 0.01};
  const double x[3] = {-26, 18, 0};
  f->probabilities(ta, x, pa);
  f->probabilities(tb, x, pb);
  EXPECT_NEAR(q.posterior()[0] / q.posterior()[1], pa[0] / pb[0], 1e-12);
  EXPECT_EQ(q.stimulus_at(1), (std::vector<double>{0, 0, -26}));
}

TEST(GridPosterior, SpecErrorsNameTheDimension) {
  auto f = fn("weibull_db");
  GridSpec s = threshold_spec();
  s.parameters[1].name = "steepness";
  EXPECT_NE(error_of(*f, s).find("unknown parameter 'steepness'"), std::string::npos);

  s = threshold_spec();
  s.parameters.pop_back();
  EXPECT_NE(error_of(*f, s).find("missing parameter 'lapse_rate'"), std::string::npos);

  s = threshold_spec();
  s.parameters[1].values.clear();
  EXPECT_NE(error_of(*f, s).find("'slope' has an empty value list"), std::string::npos);

  s = threshold_spec();
  s.parameters.push_back({"slope", {2}});
  EXPECT_NE(error_of(*f, s).find("'slope' is given twice"), std::string::npos);

  s = threshold_spec();
  s.stimuli[0].name = "contrast";
  EXPECT_NE(error_of(*f, s).find("unknown stimulus 'contrast'"), std::string::npos);

  s = threshold_spec();
  s.stimuli.clear();
  EXPECT_NE(error_of(*f, s).find("missing stimulus 'intensity'"), std::string::npos);

  s = threshold_spec();
  s.stimuli[0].values.clear();
  EXPECT_NE(error_of(*f, s).find("'intensity' has an empty value list"), std::string::npos);

  s = threshold_spec();
  s.outcomes = {"correct", "incorrect", "unsure"};
  EXPECT_NE(error_of(*f, s).find("3 names given"), std::string::npos);

  s = threshold_spec();
  s.prior = {{1}, {1}};
  EXPECT_NE(error_of(*f, s).find("2 weight vectors"), std::string::npos);

  s = threshold_spec();
  s.prior = {std::vector<double>(40, 1.0), {1}, {1}, {1}};
  EXPECT_NE(error_of(*f, s).find("prior for parameter 'threshold': 40 weights"), std::string::npos);

  s = threshold_spec();
  s.prior = {std::vector<double>(41, 1.0), {0}, {1}, {1}};
  EXPECT_NE(error_of(*f, s).find("prior for parameter 'slope'"), std::string::npos);

  s = threshold_spec();
  s.prior = {std::vector<double>(41, 1.0), {-1}, {1}, {1}};
  EXPECT_NE(error_of(*f, s).find("weight -1"), std::string::npos);

  s = threshold_spec();
  s.marginalise = {"lapse"};
  EXPECT_NE(error_of(*f, s).find("marginalise: unknown parameter 'lapse'"), std::string::npos);

  s = threshold_spec();
  s.marginalise = {"threshold", "slope", "lower_asymptote", "lapse_rate"};
  EXPECT_NE(error_of(*f, s).find("every parameter"), std::string::npos);

  s = threshold_spec();
  s.parameters[0].values = {-20, 0};
  s.parameters[0].values[1] = std::nan("");
  EXPECT_NE(error_of(*f, s).find("non-finite"), std::string::npos);
}

TEST(GridPosterior, UpdateErrorsNameTheValueAndLeaveThePosterior) {
  auto f = fn("weibull_db");
  GridPosterior q = make_posterior(*f, threshold_spec());
  const std::vector<double> before = q.posterior();
  Status st = q.update({-17.5}, "correct");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("intensity = -17.5 is not on the grid"), std::string::npos) << st.error().message;
  st = q.update({-18, 3}, "correct");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("2 values"), std::string::npos);
  st = q.update({-18}, "maybe");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("unknown outcome 'maybe'"), std::string::npos);
  st = q.update({-18}, 2);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("outcome 2"), std::string::npos);
  EXPECT_EQ(q.posterior(), before);
  EXPECT_EQ(q.responses(), 0);
  // Within 1e-9 of a grid value is on the grid.
  EXPECT_TRUE(q.update({-18 + 1e-12}, "correct").ok());
  EXPECT_EQ(q.outcome_counts(), (std::vector<int>{1, 0}));
}

TEST(GridPosterior, UpdateIndexMatchesUpdateByValue) {
  auto f = fn("weibull_db");
  GridPosterior a = make_posterior(*f, threshold_spec());
  GridPosterior b = a;
  ASSERT_TRUE(a.update({-18}, 1).ok());
  b.update_index(22, 1);
  EXPECT_EQ(a.posterior(), b.posterior());
  EXPECT_EQ(a.next().index, b.next().index);
}

}  // namespace
}  // namespace catra::planner

namespace catra::planner {
namespace {

// A posterior that keeps its function learns from a stimulus off its grid
// exactly as one whose grid holds that stimulus.
TEST(GridPosterior, OffGridUpdateEqualsTheUpdateOfAGridThatHoldsTheStimulus) {
  std::shared_ptr<const PsychometricFunction> f = fn("weibull_db");
  GridSpec coarse = threshold_spec();
  GridSpec holding = threshold_spec();
  holding.stimuli[0].values.push_back(-17.5);
  std::sort(holding.stimuli[0].values.begin(), holding.stimuli[0].values.end());
  auto a = GridPosterior::create(f, coarse);
  ASSERT_TRUE(a.ok()) << a.error().message;
  GridPosterior off = std::move(a).value();
  GridPosterior on = make_posterior(*f, holding);
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(off.update({-17.5}, k % 2).ok());
    ASSERT_TRUE(on.update({-17.5}, k % 2).ok());
  }
  ASSERT_EQ(off.posterior().size(), on.posterior().size());
  for (std::size_t n = 0; n < off.posterior().size(); ++n) EXPECT_DOUBLE_EQ(off.posterior()[n], on.posterior()[n]);
  EXPECT_EQ(off.responses(), 5);
  // It is still never a candidate: next() chooses from the grid.
  const std::vector<double>& grid = coarse.stimuli[0].values;
  EXPECT_NE(std::find(grid.begin(), grid.end(), off.next().stimulus[0]), grid.end());
}

}  // namespace
}  // namespace catra::planner
