// What strategy bayes infers about the eye's drift from the realignments
// (engine/procedures/bayes_eye_offset.h): the closed forms, and the estimate
// against simulated random walks of known drift.
#include <gtest/gtest.h>

#include <cmath>

#include <boost/math/distributions/non_central_chi_squared.hpp>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "engine/core/rng.h"
#include "engine/optics/geometry.h"
#include "engine/procedures/bayes_eye_offset.h"

namespace catra {
namespace {

Trial trial_at(double session_time_s, double response_time_s, bool realigned) {
  Trial t;
  t.session_time_s = session_time_s;
  t.response.response_time_s = response_time_s;
  t.response.realigned = realigned;
  return t;
}

TEST(EyeOffset, ExitLawOfTheDisc) {
  // The survival starts at 1 and falls; its density integrates to 1; the
  // mean exit time is r^2 / (2 D^2) (E|X_t|^2 = 2 D^2 t is the compensator
  // of a martingale, stopped at the edge).
  const double r = 0.3;
  for (const double d : {0.05, 0.2}) {
    EXPECT_DOUBLE_EQ(EyeOffsetModel::survival(d, r, 0.0), 1.0);
    const double mean_exit = r * r / (2.0 * d * d);
    double mass = 0.0, mean = 0.0;
    const double h = mean_exit / 2000.0;
    for (double t = 0.5 * h; t < 40.0 * mean_exit; t += h) {
      mass += EyeOffsetModel::exit_density(d, r, t) * h;
      mean += EyeOffsetModel::survival(d, r, t) * h;
    }
    EXPECT_NEAR(mass, 1.0, 1e-3) << d;
    EXPECT_NEAR(mean, mean_exit, 2e-3 * mean_exit) << d;
    // The density is minus the survival's slope.
    const double t = 0.7 * mean_exit, dt = 1e-4 * mean_exit;
    EXPECT_NEAR(EyeOffsetModel::exit_density(d, r, t),
                -(EyeOffsetModel::survival(d, r, t + dt) - EyeOffsetModel::survival(d, r, t - dt)) / (2.0 * dt),
                1e-6 / mean_exit);
  }
  // A steady eye never leaves.
  EXPECT_EQ(EyeOffsetModel::survival(0.0, r, 1e6), 1.0);
  EXPECT_EQ(EyeOffsetModel::exit_density(0.0, r, 10.0), 0.0);
}

TEST(EyeOffset, BeforeAnyRealignmentTheSpreadComesFromThePrior) {
  // Nobody is assumed steady: the spread grows from 0 while the eye has had
  // time to wander, and stays below the quasi-stationary bound; a long calm
  // stretch rules out the fast walks, so the spread at a fixed time since
  // the start is what D's posterior makes of "no exit yet".
  EyeOffsetModel m;
  for (int k = 1; k <= 100; ++k) m.tell(trial_at(1.2 * k, 1.2, false));
  EXPECT_EQ(m.realignments(), 0);
  EXPECT_EQ(m.drift_mm_per_sqrt_min(), 0.0);
  EXPECT_EQ(m.offset_sd_mm(0.0), 0.0);
  // The spread never exceeds the quasi-stationary SD of the largest
  // threshold on the grid (the prior's upper 1/14 midpoint, under 0.3 e^0.9).
  const double bound = std::sqrt(EyeOffsetModel::kQuasiStationaryVariance) * 0.3 * std::exp(0.9);
  double before = 0.0;
  for (const double minutes : {0.5, 2.0, 5.0}) {
    const double sd = m.offset_sd_mm(60.0 * minutes);
    EXPECT_GT(sd, before) << minutes;
    EXPECT_LT(sd, bound) << minutes;
    before = sd;
  }
  // Two hours without a realignment leave only the slow walks: the spread
  // has fallen from its peak.
  EXPECT_LT(m.offset_sd_mm(7200.0), before);
  // By hand at 5 minutes: D on its grid, r at the median (the other
  // thresholds change the figure little this early), weight prior x
  // survival, the variance min(D^2 t, cap) averaged.
  const double lo = std::log(EyeOffsetModel::kMinDrift), hi = std::log(EyeOffsetModel::kMaxDrift);
  const double r = EyeOffsetModel::kRealignThresholdMedianMm;
  double w_total = EyeOffsetModel::kSteadyShare, var = 0.0;
  for (int k = 0; k < 60; ++k) {
    const double d = std::exp(lo + (k + 0.5) * (hi - lo) / 60);
    const double w = (1.0 - EyeOffsetModel::kSteadyShare) / 60 * EyeOffsetModel::survival(d, r, 5.0);
    w_total += w;
    var += w * std::min(d * d * 5.0, EyeOffsetModel::kQuasiStationaryVariance * r * r);
  }
  EXPECT_NEAR(m.offset_sd_mm(300.0), std::sqrt(var / w_total), 0.1 * std::sqrt(var / w_total));
  // The bound on the offset is r's prior upper 97.5% point (the grid's top
  // point, 0.3 exp(0.3 z) at z = 1.47).
  EXPECT_NEAR(m.offset_bound_mm(), 0.3 * std::exp(0.3 * 1.4652), 1e-3);
}

TEST(EyeOffset, ARealignmentRulesOutTheSteadyEye) {
  EyeOffsetModel m;
  // Realigned on the answer shown at 60 s (told at 61.2 s): one exit after
  // one minute. The moment estimate would say D = r / sqrt(2) = 0.21; the
  // posterior of one exit is wide but centred near it, and excludes D = 0.
  m.tell(trial_at(61.2, 1.2, true));
  EXPECT_EQ(m.realignments(), 1);
  const double r = EyeOffsetModel::kRealignThresholdMedianMm;
  EXPECT_GT(m.drift_mm_per_sqrt_min(), 0.5 * r / std::sqrt(2.0));
  EXPECT_LT(m.drift_mm_per_sqrt_min(), 2.0 * r / std::sqrt(2.0));
  // Just re-centred: no offset yet; then it grows to the quasi-stationary bound.
  EXPECT_NEAR(m.offset_sd_mm(60.0), 0.0, 1e-12);
  EXPECT_GT(m.offset_sd_mm(60.0 + 15.0), m.offset_sd_mm(60.0 + 3.0));
  EXPECT_LE(m.offset_sd_mm(60.0 + 600.0), std::sqrt(EyeOffsetModel::kQuasiStationaryVariance) * m.offset_bound_mm());
  m.tell(trial_at(241.0, 1.0, true));
  EXPECT_EQ(m.realignments(), 2);
}

// The Rice closed form: d ~ N(0, sd^2 I), |c + d|^2 / sd^2 non-central
// chi-squared (2 degrees of freedom, non-centrality |c|^2 / sd^2).
double rice_beyond(double distance_mm, double sd_mm, double landing_mm) {
  const boost::math::non_central_chi_squared dist(2.0, (distance_mm / sd_mm) * (distance_mm / sd_mm));
  return boost::math::cdf(boost::math::complement(dist, (landing_mm / sd_mm) * (landing_mm / sd_mm)));
}

TEST(EyeOffset, ARealignmentAtTheSameMomentLeavesTheEstimateWhole) {
  // A log may record a realignment shown at the moment of the last one (a
  // stretch of 0 s): no walk leaves the disc that fast, so it is left out
  // of the likelihood instead of zeroing every point.
  EyeOffsetModel m;
  m.tell(trial_at(1.0, 1.0, true));  // shown at t = 0
  m.tell(trial_at(61.2, 1.2, true));
  m.tell(trial_at(61.5, 0.3, true));  // shown at 61.2 s again
  EXPECT_EQ(m.realignments(), 3);
  EXPECT_TRUE(std::isfinite(m.drift_mm_per_sqrt_min()));
  EXPECT_GT(m.drift_mm_per_sqrt_min(), 0.0);
  EXPECT_TRUE(std::isfinite(m.offset_sd_mm(120.0)));
  EXPECT_GT(m.offset_sd_mm(120.0), 0.0);
}

TEST(EyeOffset, LandingDistanceOfAClip) {
  const double beam = 0.07, pupil = 1.75;
  // The share at the landing distance is the cell's less the loss.
  for (const double dist : {0.0, 1.2, 1.6}) {
    const double l = clip_landing_mm(beam, pupil, dist, 0.3);
    EXPECT_NEAR(pupil_share(beam, pupil, l), 0.7 * pupil_share(beam, pupil, dist), 1e-9);
  }
  // A beam wholly outside cannot lose more.
  EXPECT_TRUE(std::isinf(clip_landing_mm(beam, pupil, 2.0, 0.3)));
}

TEST(EyeOffset, FilterDiffusesAsTheRiceLaw) {
  // Diffused from 0 by sd^2 with the bound far away, the filter's clip share
  // is the Rice tail beyond the landing distance (grid step 0.04 mm against
  // sd 0.09-0.15: within 0.015), at cells where that tail is 0.03 or more.
  const double beam = 0.07, pupil = 1.75;
  for (const auto& [sd, dist] : {std::pair{0.09, 1.62}, std::pair{0.12, 1.55}, std::pair{0.15, 1.45},
                                 std::pair{0.15, 1.62}}) {
    EyeOffsetFilter f;
    f.diffuse(sd * sd, 10.0);
    EXPECT_NEAR(f.rms_mm(), sd, 0.01 * sd + 1e-3);
    const EyeOffsetFilter::Beam b{{dist, 0.0}, clip_landing_mm(beam, pupil, dist, 0.3)};
    const double rice = rice_beyond(dist, sd, b.landing_mm);
    EXPECT_GT(rice, 0.03) << sd << " " << dist;
    EXPECT_NEAR(f.clip_shares(b, nullptr).first, rice, 0.015) << sd << " " << dist;
    // The same beam from the other side of the axis: the belief is symmetric.
    const EyeOffsetFilter::Beam mirrored{{-dist, 0.0}, b.landing_mm};
    EXPECT_NEAR(f.clip_shares(mirrored, nullptr).first, f.clip_shares(b, nullptr).first, 1e-12);
  }
  // Re-centred, nothing is clipped; a bound keeps every offset inside it.
  EyeOffsetFilter f;
  f.diffuse(0.2 * 0.2, 0.25);
  EXPECT_LT(f.rms_mm(), 0.25);
  const EyeOffsetFilter::Beam far{{1.2, 0.0}, clip_landing_mm(beam, pupil, 1.2, 0.3)};
  EXPECT_EQ(f.clip_shares(far, nullptr).first, 0.0);  // 1.2 + 0.25 stays inside
  f.recentre();
  EXPECT_EQ(f.rms_mm(), 0.0);
}

TEST(EyeOffsetFilter, FadedRimBeamsPointTheOffsetTheirWay) {
  // A beam on the right rim fades again and again while the lens there is
  // believed clear (p_free 0.05): the belief moves right, so the next right
  // rim beam is likely clipped and a left rim beam is not.
  const double beam = 0.07, pupil = 1.75;
  EyeOffsetFilter f;
  f.diffuse(0.12 * 0.12, 0.45);
  const EyeOffsetFilter::Beam right{{1.5, 0.0}, clip_landing_mm(beam, pupil, 1.5, 0.3)};
  const EyeOffsetFilter::Beam left{{-1.5, 0.0}, clip_landing_mm(beam, pupil, 1.5, 0.3)};
  const double right_before = f.clip_shares(right, nullptr).first;
  const double left_before = f.clip_shares(left, nullptr).first;
  EXPECT_NEAR(right_before, left_before, 1e-12);  // symmetric to start with
  for (int k = 0; k < 3; ++k) f.update(right, nullptr, true, 0.05, 0.04, true);
  EXPECT_GT(f.clip_shares(right, nullptr).first, 0.8);
  EXPECT_LT(f.clip_shares(left, nullptr).first, left_before);
  // A clear answer there says the eye was not that way.
  EyeOffsetFilter g;
  g.diffuse(0.12 * 0.12, 0.45);
  g.update(right, nullptr, true, 0.05, 0.04, false);
  EXPECT_LT(g.clip_shares(right, nullptr).first, right_before);
  // A brightness match lost by a right rim test against a central reference
  // points the same way.
  EyeOffsetFilter h;
  h.diffuse(0.12 * 0.12, 0.45);
  const EyeOffsetFilter::Beam centre{{0.0, 0.0}, clip_landing_mm(beam, pupil, 0.0, 0.16)};
  const EyeOffsetFilter::Beam right_match{{1.5, 0.0}, clip_landing_mm(beam, pupil, 1.5, 0.16)};
  const double before = h.clip_shares(right_match, &centre).first;
  for (int k = 0; k < 3; ++k) h.update(right_match, &centre, false, 0.9, 0.04, false);
  EXPECT_GT(h.clip_shares(right_match, &centre).first, before);
}

// The eye-model.md 6 walk (per-axis SD D sqrt(minutes), re-centred at the
// threshold 0.3 mm), 1.2 s per answer: the rate of realignments gives D / r
// back, and D with r at its prior (mean 0.3 e^(0.3^2 / 2) = 0.314: 4.6%
// high). Tolerance 10%: about 50 to 200 exits per walk (a relative SD of
// 7% to 3.5%), and the discrete steps overshoot the threshold a little
// (exits come late, so D reads slightly low).
TEST(EyeOffset, EstimatesTheDriftOfSimulatedWalks) {
  const double step_s = 1.2;
  for (const double d_true : {0.1, 0.2, 0.3}) {
    Rng rng(11, static_cast<std::uint64_t>(d_true * 100), RngComponent::kObserverDrift);
    EyeOffsetModel m;
    glm::dvec2 offset(0.0);
    double t_s = 0.0;
    const double minutes = d_true < 0.15 ? 240.0 : 60.0;
    for (int k = 0; t_s < minutes * 60.0; ++k) {
      const double sd = d_true * std::sqrt(step_s / 60.0);
      offset += sd * glm::dvec2(rng.normal(), rng.normal());
      bool realigned = false;
      if (glm::length(offset) >= 0.3) offset = glm::dvec2(0.0), realigned = true;
      t_s += step_s;
      m.tell(trial_at(t_s, step_s, realigned));
    }
    EXPECT_GT(m.realignments(), 40) << d_true;
    EXPECT_NEAR(m.drift_mm_per_sqrt_min(), d_true, 0.1 * d_true) << m.realignments() << " realignments";
  }
}

}  // namespace
}  // namespace catra
