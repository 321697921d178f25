#include "studies/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <utility>

#include <boost/math/constants/constants.hpp>
#include <boost/math/statistics/univariate_statistics.hpp>

#include "engine/base/error.h"

namespace catra {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The normal distribution's 97.5th percentile to the two decimals that
// Bland & Altman (1999, Stat Methods Med Res 8:135) use for limits of
// agreement and the repeatability coefficient; their 1986 Lancet paper rounds
// it to 2. Kept at 1.96, not the exact 1.95996..., so that published figures
// can be reproduced digit for digit.
constexpr double kNormal975 = 1.96;

bool any_nan(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isnan(x); });
}

// Mean and sample variance (n - 1) in one pass by Welford's update (Higham,
// Accuracy and Stability of Numerical Algorithms, eq. 1.6a-b), which Boost
// implements; the textbook sum-of-squares formula loses digits when the mean
// is large against the spread (e.g. differences of near-equal thresholds).
// Needs at least two values.
std::pair<double, double> mean_and_sample_variance(const std::vector<double>& v) {
  CATRA_CHECK(v.size() >= 2);
  return boost::math::statistics::mean_and_sample_variance(v);
}

}  // namespace

double quantile_type7(const std::vector<double>& sorted, double p) {
  CATRA_CHECK(p >= 0.0 && p <= 1.0, "p = " + std::to_string(p));
  if (sorted.empty()) return kNaN;
  // Hyndman & Fan (1996), Am Stat 50:361, definition 7: with h = (n - 1) p
  // (0-based), Q(p) = x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h]).
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const double fraction = h - static_cast<double>(lo);
  // An exact order statistic is returned as is, so that an infinite neighbour
  // cannot turn it into 0 * inf = NaN.
  if (fraction == 0.0 || lo + 1 >= sorted.size()) return sorted[lo];
  return sorted[lo] + fraction * (sorted[lo + 1] - sorted[lo]);
}

Summary summarise(std::vector<double> values) {
  CATRA_CHECK(!any_nan(values), "summarise: NaN among the values");
  Summary s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) {
    s.mean = s.sd = s.median = s.q25 = s.q75 = s.min = s.max = kNaN;
    return s;
  }
  std::sort(values.begin(), values.end());
  if (values.size() == 1) {
    s.mean = values[0];
    s.sd = 0.0;  // the header's contract for a single value
  } else {
    const auto [mean, variance] = mean_and_sample_variance(values);
    s.mean = mean;
    s.sd = std::sqrt(variance);
  }
  s.median = quantile_type7(values, 0.5);
  s.q25 = quantile_type7(values, 0.25);
  s.q75 = quantile_type7(values, 0.75);
  s.min = values.front();
  s.max = values.back();
  return s;
}

BlandAltman bland_altman(const std::vector<double>& a, const std::vector<double>& b) {
  CATRA_CHECK(a.size() == b.size(), "bland_altman: " + std::to_string(a.size()) + " values of a against " +
                                        std::to_string(b.size()) + " of b");
  CATRA_CHECK(!any_nan(a) && !any_nan(b), "bland_altman: NaN among the values");
  BlandAltman r;
  r.n = static_cast<int>(a.size());
  r.mean_difference = r.sd_difference = r.lower_limit = r.upper_limit = kNaN;
  if (a.empty()) return r;
  std::vector<double> d(a.size());
  std::transform(a.begin(), a.end(), b.begin(), d.begin(), [](double x, double y) { return x - y; });
  if (d.size() == 1) {
    r.mean_difference = d[0];
    return r;
  }
  const auto [mean, variance] = mean_and_sample_variance(d);
  r.mean_difference = mean;
  r.sd_difference = std::sqrt(variance);
  // Bland & Altman (1986), Lancet 327:307, "limits of agreement": 95% of
  // differences lie within mean +- 1.96 SD if they are roughly normal.
  r.lower_limit = mean - kNormal975 * r.sd_difference;
  r.upper_limit = mean + kNormal975 * r.sd_difference;
  return r;
}

Repeatability repeatability(const std::vector<std::vector<double>>& values) {
  Repeatability r;
  r.subjects = static_cast<int>(values.size());
  r.within_subject_sd = r.coefficient_of_repeatability = r.icc = r.repeats_k0 = kNaN;
  if (values.empty()) return r;
  double sum_k2 = 0.0, sum_x = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    CATRA_CHECK(!values[i].empty(), "repeatability: subject " + std::to_string(i) + " has no values");
    CATRA_CHECK(!any_nan(values[i]), "repeatability: NaN among subject " + std::to_string(i) + "'s values");
    const auto ki = static_cast<double>(values[i].size());
    r.sessions += static_cast<int>(values[i].size());
    r.single_session_subjects += values[i].size() == 1 ? 1 : 0;
    sum_k2 += ki * ki;
    for (double x : values[i]) sum_x += x;
  }
  const auto n = static_cast<double>(values.size());
  const auto total = static_cast<double>(r.sessions);

  // One-way random-effects ANOVA (Shrout & Fleiss 1979, Psychol Bull 86:420,
  // Case 1): subjects are the groups (their "targets"), repeats the replicates.
  const double grand_mean = sum_x / total;  // of every observation, not of the subject means
  double ss_within = 0.0, ss_between = 0.0;
  for (const std::vector<double>& v : values) {
    const double m = boost::math::statistics::mean(v);
    for (double x : v) ss_within += (x - m) * (x - m);
    ss_between += static_cast<double>(v.size()) * (m - grand_mean) * (m - grand_mean);
  }
  const double df_within = total - n;
  if (df_within <= 0.0) return r;  // nobody measured twice: no within-subject variance
  const double ms_within = ss_within / df_within;
  r.within_subject_sd = std::sqrt(ms_within);
  // Bland & Altman (1999), "repeatability coefficient": two measurements of
  // one subject differ by sqrt(2) Sw in SD, so 95% of such differences lie
  // within 1.96 sqrt(2) Sw (= 2.77 Sw; ISO 5725-6's repeatability limit 2.8 Sw).
  r.coefficient_of_repeatability = kNormal975 * boost::math::constants::root_two<double>() * r.within_subject_sd;

  if (values.size() < 2) return r;  // MSB has n - 1 = 0 degrees of freedom
  const double ms_between = ss_between / (n - 1.0);
  r.repeats_k0 = (total - sum_k2 / total) / (n - 1.0);
  // Shrout & Fleiss (1979), ICC(1,1) with k0 for k: (BMS - WMS) / (BMS + (k0 - 1) WMS).
  const double denominator = ms_between + (r.repeats_k0 - 1.0) * ms_within;
  // Both mean squares are >= 0 and k0 >= 1, so a zero denominator means
  // every value is the same: undefined (see the header), not 0 or 1.
  r.icc = denominator > 0.0 ? (ms_between - ms_within) / denominator : kNaN;
  return r;
}

std::vector<RocPoint> roc_curve(const std::vector<double>& scores, const std::vector<bool>& positive) {
  CATRA_CHECK(scores.size() == positive.size(), "roc_curve: " + std::to_string(scores.size()) + " scores against " +
                                                    std::to_string(positive.size()) + " labels");
  CATRA_CHECK(std::all_of(scores.begin(), scores.end(), [](double s) { return std::isfinite(s); }),
              "roc_curve: scores must be finite (+inf is the threshold above every score)");
  std::vector<RocPoint> curve;
  if (scores.empty()) return curve;

  const auto n_positive = static_cast<double>(std::count(positive.begin(), positive.end(), true));
  const auto n_negative = static_cast<double>(positive.size()) - n_positive;
  // Counts divided only at the end, so that rates are exact fractions of the
  // class sizes (and 0 / 0 gives the documented NaN).
  const auto rates = [&](double true_positives, double false_positives, double threshold) {
    return RocPoint{threshold, n_positive > 0 ? true_positives / n_positive : kNaN,
                    n_negative > 0 ? (n_negative - false_positives) / n_negative : kNaN};
  };

  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return scores[i] > scores[j]; });

  curve.push_back(rates(0.0, 0.0, std::numeric_limits<double>::infinity()));
  double true_positives = 0.0, false_positives = 0.0;
  for (std::size_t at = 0; at < order.size();) {
    // Lowering the threshold to this score admits every case with that score
    // at once: ties of both classes make one diagonal step (Fawcett 2006,
    // Pattern Recogn Lett 27:861, Algorithm 1).
    const double threshold = scores[order[at]];
    for (; at < order.size() && scores[order[at]] == threshold; ++at) {
      (positive[order[at]] ? true_positives : false_positives) += 1.0;
    }
    curve.push_back(rates(true_positives, false_positives, threshold));
  }
  return curve;
}

double roc_auc(const std::vector<RocPoint>& curve) {
  if (curve.size() < 2) return kNaN;
  // Trapezoids in (x, y) = (1 - specificity, sensitivity), in curve order;
  // a NaN rate propagates into the sum, as documented.
  double area = 0.0;
  for (std::size_t i = 1; i < curve.size(); ++i) {
    const double dx = (1.0 - curve[i].specificity) - (1.0 - curve[i - 1].specificity);
    area += dx * 0.5 * (curve[i].sensitivity + curve[i - 1].sensitivity);
  }
  return area;
}

}  // namespace catra
