#include "engine/procedures/bayes_eye_offset.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/special_functions/bessel.hpp>

#include <glm/geometric.hpp>

#include "engine/optics/geometry.h"

namespace catra {
namespace {

constexpr int kTerms = 40;           // of the exit law's series (header)
constexpr int kDriftPoints = 60;     // of D, log-spaced, beside the steady D = 0
constexpr int kThresholdPoints = 7;  // of r

struct ExitSeries {
  std::array<double, kTerms> rate;    // j_n^2 / 2
  std::array<double, kTerms> weight;  // c_n = 2 / (j_n J_1(j_n))
};
const ExitSeries& exit_series() {
  static const ExitSeries s = [] {
    ExitSeries e;
    for (int n = 0; n < kTerms; ++n) {
      const double j = boost::math::cyl_bessel_j_zero(0.0, n + 1);
      e.rate[n] = 0.5 * j * j;
      e.weight[n] = 2.0 / (j * boost::math::cyl_bessel_j(1, j));
    }
    return e;
  }();
  return s;
}

// Below this D^2 t / r^2 the walk has had no time to reach the edge: exit
// chance under exp(-1 / (2 x)) = e^-100, where the truncated series is not
// yet accurate.
constexpr double kNoExitYet = 0.005;

}  // namespace

double EyeOffsetModel::survival(double drift_mm_per_sqrt_min, double threshold_mm, double minutes) {
  const double k = drift_mm_per_sqrt_min / threshold_mm;
  const double x = k * k * std::max(0.0, minutes);
  if (x < kNoExitYet) return 1.0;
  const ExitSeries& e = exit_series();
  double s = 0.0;
  for (int n = 0; n < kTerms; ++n) s += e.weight[n] * std::exp(-e.rate[n] * x);
  return std::clamp(s, 0.0, 1.0);
}

double EyeOffsetModel::exit_density(double drift_mm_per_sqrt_min, double threshold_mm, double minutes) {
  const double k = drift_mm_per_sqrt_min / threshold_mm;
  const double x = k * k * std::max(0.0, minutes);  // D^2 t / r^2
  if (x < kNoExitYet) return 0.0;
  const ExitSeries& e = exit_series();
  double f = 0.0;
  for (int n = 0; n < kTerms; ++n) f += e.weight[n] * e.rate[n] * k * k * std::exp(-e.rate[n] * x);
  return std::max(0.0, f);
}

EyeOffsetModel::EyeOffsetModel() {
  // r: kThresholdPoints midpoints of equal prior mass of the log-normal.
  std::vector<double> thresholds;
  const boost::math::normal z;
  for (int k = 0; k < kThresholdPoints; ++k) {
    const double u = boost::math::quantile(z, (k + 0.5) / kThresholdPoints);
    thresholds.push_back(kRealignThresholdMedianMm * std::exp(kRealignThresholdLogSd * u));
  }
  const double lo = std::log(kMinDrift), hi = std::log(kMaxDrift);
  for (const double r : thresholds) {
    points_.push_back({0.0, r, std::log(kSteadyShare / kThresholdPoints)});
    for (int k = 0; k < kDriftPoints; ++k) {
      const double d = std::exp(lo + (k + 0.5) * (hi - lo) / kDriftPoints);
      points_.push_back({d, r, std::log((1.0 - kSteadyShare) / kDriftPoints / kThresholdPoints)});
    }
  }
  offset_bound_mm_ = threshold_upper_point_mm();
}

void EyeOffsetModel::tell(const Trial& trial) {
  if (!trial.response.realigned) return;
  // The person re-centred before answering: at the moment it was shown.
  const double t_s = std::max(last_realign_s_, trial.session_time_s - trial.response.response_time_s);
  const double stretch_min = (t_s - last_realign_s_) / 60.0;
  ++realignments_;
  last_realign_s_ = t_s;
  // A stretch too short for any walk on the grid to leave its disc (a
  // realignment logged at the moment of the last one) says nothing the
  // grid can hold: every density 0. It is left out rather than zeroing the
  // posterior.
  std::vector<double> f(points_.size());
  bool any = false;
  for (std::size_t k = 0; k < points_.size(); ++k) {
    f[k] = exit_density(points_[k].drift, points_[k].threshold_mm, stretch_min);
    any = any || f[k] > 0.0;
  }
  if (!any) return;
  for (std::size_t k = 0; k < points_.size(); ++k) {
    points_[k].log_base += f[k] > 0.0 ? std::log(f[k]) : -std::numeric_limits<double>::infinity();
  }
  offset_bound_mm_ = threshold_upper_point_mm();
}

std::vector<double> EyeOffsetModel::posterior_weights(double open_minutes) const {
  std::vector<double> w(points_.size());
  double mx = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const double s = survival(points_[k].drift, points_[k].threshold_mm, open_minutes);
    w[k] = s > 0.0 ? points_[k].log_base + std::log(s) : -std::numeric_limits<double>::infinity();
    mx = std::max(mx, w[k]);
  }
  if (!std::isfinite(mx)) {
    // No point survives the open stretch (hours of calm after a realignment
    // under the fastest walks only): the completed stretches alone.
    for (std::size_t k = 0; k < points_.size(); ++k) w[k] = points_[k].log_base;
    mx = *std::max_element(w.begin(), w.end());
  }
  double total = 0.0;
  for (double& x : w) total += (x = std::isfinite(x) ? std::exp(x - mx) : 0.0);
  for (double& x : w) x /= total;
  return w;
}

double EyeOffsetModel::drift_mm_per_sqrt_min() const {
  if (realignments_ == 0) return 0.0;
  const std::vector<double> w = posterior_weights(0.0);
  double d = 0.0;
  for (std::size_t k = 0; k < points_.size(); ++k) d += w[k] * points_[k].drift;
  return d;
}

double EyeOffsetModel::threshold_upper_point_mm() const {
  const std::vector<double> w = posterior_weights(0.0);
  std::map<double, double> by_threshold;
  for (std::size_t k = 0; k < points_.size(); ++k) by_threshold[points_[k].threshold_mm] += w[k];
  double below = 0.0;
  for (const auto& [r, p] : by_threshold) {
    below += p;
    if (below >= 0.975) return r;
  }
  return by_threshold.rbegin()->first;
}

double EyeOffsetModel::offset_sd_mm(double t_s) const {
  const double minutes = std::max(0.0, t_s - last_realign_s_) / 60.0;
  if (minutes <= 0.0) return 0.0;
  const std::vector<double> w = posterior_weights(minutes);
  double var = 0.0;
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const Point& p = points_[k];
    var += w[k] * std::min(p.drift * p.drift * minutes, kQuasiStationaryVariance * p.threshold_mm * p.threshold_mm);
  }
  return std::sqrt(var);
}

double clip_landing_mm(double beam_radius_mm, double pupil_radius_mm, double distance_mm, double share_loss) {
  const double phi_cell = pupil_share(beam_radius_mm, pupil_radius_mm, distance_mm);
  const double never = std::numeric_limits<double>::infinity();
  if (phi_cell <= 0.0) return never;
  const double target = (1.0 - share_loss) * phi_cell;
  double lo = distance_mm, hi = pupil_radius_mm + beam_radius_mm;
  if (pupil_share(beam_radius_mm, pupil_radius_mm, hi) >= target) return never;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (lo + hi);
    (pupil_share(beam_radius_mm, pupil_radius_mm, mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

EyeOffsetFilter::EyeOffsetFilter() : step_mm_(2.0 * kHalfWidthMm / (kPointsPerAxis - 1)) { recentre(); }

void EyeOffsetFilter::recentre() {
  w_.assign(kPointsPerAxis * kPointsPerAxis, 0.0);
  w_[(kPointsPerAxis / 2) * kPointsPerAxis + kPointsPerAxis / 2] = 1.0;
  support_mm_ = 0.0;
  pending_variance_mm2_ = 0.0;
}

// Weights below this are dropped (a clip chance of 1e-12 changes no answer).
constexpr double kNegligible = 1e-12;

void EyeOffsetFilter::normalise() {
  double s = 0.0;
  for (double x : w_) s += x;
  if (!(s > 0.0)) return recentre();
  const int n = kPointsPerAxis;
  support_mm_ = 0.0;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      double& w = w_[iy * n + ix];
      w /= s;
      if (w < kNegligible) w = 0.0;
      if (w > 0.0) support_mm_ = std::max(support_mm_, std::hypot(coordinate(ix), coordinate(iy)));
    }
  }
}

void EyeOffsetFilter::diffuse(double variance_mm2, double bound_mm) {
  pending_variance_mm2_ += std::max(0.0, variance_mm2);
  // A kernel narrower than half a grid step is a delta on the grid: keep
  // the variance until it is not.
  const double sigma_steps = std::sqrt(pending_variance_mm2_) / step_mm_;
  if (sigma_steps < 0.5) return;
  pending_variance_mm2_ = 0.0;
  const int half = std::min(kPointsPerAxis - 1, static_cast<int>(std::ceil(4.0 * sigma_steps)));
  std::vector<double> kernel(2 * half + 1);
  double total = 0.0;
  for (int k = -half; k <= half; ++k) total += kernel[k + half] = std::exp(-0.5 * k * k / (sigma_steps * sigma_steps));
  for (double& x : kernel) x /= total;
  const int n = kPointsPerAxis;
  std::vector<double> tmp(w_.size(), 0.0);
  for (int iy = 0; iy < n; ++iy) {  // along x
    for (int ix = 0; ix < n; ++ix) {
      double acc = 0.0;
      for (int k = -half; k <= half; ++k) {
        const int jx = ix - k;
        if (jx >= 0 && jx < n) acc += kernel[k + half] * w_[iy * n + jx];
      }
      tmp[iy * n + ix] = acc;
    }
  }
  for (int iy = 0; iy < n; ++iy) {  // along y, then the ring's bound
    for (int ix = 0; ix < n; ++ix) {
      double acc = 0.0;
      for (int k = -half; k <= half; ++k) {
        const int jy = iy - k;
        if (jy >= 0 && jy < n) acc += kernel[k + half] * tmp[jy * n + ix];
      }
      w_[iy * n + ix] = std::hypot(coordinate(ix), coordinate(iy)) < bound_mm ? acc : 0.0;
    }
  }
  normalise();
}

bool EyeOffsetFilter::clipped(const Beam& b, int ix, int iy) const {
  const double x = b.cell_xy.x + coordinate(ix), y = b.cell_xy.y + coordinate(iy);
  return x * x + y * y > b.landing_mm * b.landing_mm;
}

std::pair<double, double> EyeOffsetFilter::clip_shares(const Beam& test, const Beam* reference) const {
  // No offset the belief holds reaches the landing distance: nothing to sum.
  const bool test_can = can_clip(test);
  const bool ref_can = reference && can_clip(*reference);
  if (!test_can && !ref_can) return {0.0, 0.0};
  const int n = kPointsPerAxis;
  double only_test = 0.0, only_ref = 0.0;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const double w = w_[iy * n + ix];
      if (w == 0.0) continue;
      const bool t = test_can && clipped(test, ix, iy);
      const bool r = ref_can && clipped(*reference, ix, iy);
      if (t && !r) only_test += w;
      if (r && !t) only_ref += w;
    }
  }
  return {only_test, only_ref};
}

void EyeOffsetFilter::update(const Beam& test, const Beam* reference, bool scan, double p_free_yes, double lapse,
                             bool yes) {
  const bool test_can = can_clip(test);
  const bool ref_can = reference && can_clip(*reference);
  if (!test_can && !ref_can) return;  // the answer says nothing of the offset
  const int n = kPointsPerAxis;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      double& w = w_[iy * n + ix];
      if (w == 0.0) continue;
      const bool t = test_can && clipped(test, ix, iy);
      const bool r = ref_can && clipped(*reference, ix, iy);
      double p_yes = p_free_yes;
      if (scan ? t : (t && !r)) p_yes = scan ? 1.0 - 0.5 * lapse : 0.5 * lapse;
      if (!scan && r && !t) p_yes = 1.0 - 0.5 * lapse;
      w *= yes ? p_yes : 1.0 - p_yes;
    }
  }
  normalise();
}

double EyeOffsetFilter::rms_mm() const {
  const int n = kPointsPerAxis;
  double v = 0.0;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) v += w_[iy * n + ix] * 0.5 * (coordinate(ix) * coordinate(ix) + coordinate(iy) * coordinate(iy));
  }
  return std::sqrt(v + pending_variance_mm2_);
}

}  // namespace catra
