// What strategy bayes knows of where the eye is (issue 11, "Drift"; issue
// 26, "Drift"): the spread of the eye's offset from the display's axis at
// each answer, from the realignments the session records and from the
// stretches without one.
//
// The person's eye wanders as a 2-D random walk, SD D * sqrt(minutes) per
// axis, until the offset reaches the person's realignment threshold r and
// the reference ring breaks; the person re-centres (offset 0) and the
// session records a realignment on the next answer (eye-model.md 6). The
// planner never sees the offset, only those events. So (D, r) have a
// posterior over a grid:
//
//  - The prior: a share kSteadyShare of people do not drift at all (a chin
//    rest, a steady hand), the rest log-uniform over [kMinDrift, kMaxDrift]
//    mm per sqrt(minute); r log-normal about the spec's 0.3 mm with a
//    log-SD of 0.3, the cohorts' spread of people at observer_spread 1.5
//    (studies/cohort.cpp: CV 0.2 per unit of spread). Nobody is assumed
//    steady: until the first realignment the spread grows with the time the
//    eye has had to wander, and a long calm stretch is itself evidence
//    against a fast walk.
//  - The likelihood: the walk leaves the disc of radius r at time tau with
//    survival S(t) = P(tau > t) = sum_n c_n exp(-j_n^2 D^2 t / (2 r^2)),
//    c_n = 2 / (j_n J_1(j_n)), j_n the zeros of J_0 (the heat equation in a
//    disc with an absorbing edge, started at the centre; its mean
//    sum_n c_n 2 r^2 / (j_n^2 D^2) = r^2 / (2 D^2), the exit time of Brownian
//    motion from a disc). Each completed stretch between re-centrings
//    contributes the density -dS/dt at its length, the open one S at its
//    length so far. The rate tells D / r; r itself is only bounded by the
//    prior.
//  - At an answer, the offset since the last re-centring has per-axis
//    variance D^2 (t - t_realigned), at most that of the walk's
//    quasi-stationary law in the disc (density J_0(j_1 |d| / r): per-axis
//    variance 0.154 r^2), averaged over the posterior; the offset never
//    exceeds r (offset_bound_mm: r's upper 97.5% point).
//
// The model uses the spread as a blur of each answer's footprint and as the
// chance that a beam near the rim was clipped by the iris
// (bayes_lens_model.h): the answer is about the lens near the cell, not at
// it.
#pragma once

#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "engine/core/stimulus.h"

namespace catra {

class EyeOffsetModel {
 public:
  // The prior (header; the steady share and the drift range tuned on the
  // drift sweep's tuning cohort, seed 31: docs/evaluation.md, "Eye drift").
  static constexpr double kRealignThresholdMedianMm = 0.3;  // eye-model.md 6, the default
  static constexpr double kRealignThresholdLogSd = 0.3;
  static constexpr double kSteadyShare = 0.9;
  static constexpr double kMinDrift = 0.01, kMaxDrift = 1.0;  // mm per sqrt(minute)
  // Per-axis variance of the quasi-stationary offset, in units of r^2:
  // int_0^1 x^3 J0(j_1 x) dx / (2 int_0^1 x J0(j_1 x) dx).
  static constexpr double kQuasiStationaryVariance = 0.1541699;

  EyeOffsetModel();

  // Every trial of the session, in order (the pupil's too).
  void tell(const Trial& trial);

  // Per-axis SD (mm) of the eye's offset at an answer given at session time
  // `t_s` (seconds), from what was told so far and the calm since.
  double offset_sd_mm(double t_s) const;
  // The posterior mean of D (mm per sqrt(minute)) at the last realignment
  // (the warning's figure); 0 before any.
  double drift_mm_per_sqrt_min() const;
  int realignments() const { return realignments_; }
  // The largest offset the person lets happen before re-centring: the upper
  // 97.5% point of r's posterior (mm). It changes only at a realignment.
  double offset_bound_mm() const { return offset_bound_mm_; }

  // The exit law of the walk from the disc of radius r (header): survival
  // and density at t minutes for drift D.
  static double survival(double drift_mm_per_sqrt_min, double threshold_mm, double minutes);
  static double exit_density(double drift_mm_per_sqrt_min, double threshold_mm, double minutes);

 private:
  struct Point {
    double drift, threshold_mm;
    double log_base;  // ln prior + ln likelihood of the completed stretches
  };
  // Posterior weights, the open stretch of `open_minutes` included.
  std::vector<double> posterior_weights(double open_minutes) const;
  double threshold_upper_point_mm() const;
  std::vector<Point> points_;
  double offset_bound_mm_ = 0.0;
  int realignments_ = 0;
  double last_realign_s_ = 0.0;  // when the person last re-centred (session start: 0)
};

// Where the eye is now, as a belief over a grid of 2-D offsets d (issue 26,
// "one offset per re-centring epoch"): consecutive answers share the offset,
// so a beam near the rim that fades again and again while the eye has
// wandered that way is explained by one offset, not by as many opacities.
// Between answers the belief diffuses by what EyeOffsetModel's marginal
// spread adds since the last re-centring (the walk averaged over D's and
// r's posterior, the calm included); a realignment puts it back at 0; the
// ring breaks at the bound, so no mass lies beyond it; each answer reweighs it by the
// answer's likelihood at each offset: a beam the offset carries into the
// iris (its share inside the pupil falls by the loss that decides the
// answer, phi of eye-model.md 6 at the landing point) gives the forced
// answer, any other the answer's predictive without clipping.
class EyeOffsetFilter {
 public:
  static constexpr int kPointsPerAxis = 25;
  static constexpr double kHalfWidthMm = 0.48;  // past the threshold grid's largest r

  EyeOffsetFilter();
  // Re-centred: the offset is 0.
  void recentre();
  // The eye wandered: per-axis variance `variance_mm2` added, nothing kept
  // beyond `bound_mm`.
  void diffuse(double variance_mm2, double bound_mm);

  // A beam whose cell lies at `cell_xy` is clipped at offset d when it lands
  // beyond `landing_mm` from the pupil centre (clip_landing_mm).
  struct Beam {
    glm::dvec2 cell_xy{0.0};
    double landing_mm = 1e9;
  };
  // P(only the test clipped), P(only the reference clipped); for a scan
  // (no reference) the second is 0.
  std::pair<double, double> clip_shares(const Beam& test, const Beam* reference) const;
  // Reweighs by an answer: P(yes | offset) is `p_free_yes` where neither or
  // both beams are clipped, 1 - lapse/2 where only the reference (or a
  // scan's beam) is, lapse/2 where only the test is (a brightness match).
  void update(const Beam& test, const Beam* reference, bool scan, double p_free_yes, double lapse, bool yes);

  // Per-axis RMS of the offset (mm) about 0.
  double rms_mm() const;

 private:
  bool clipped(const Beam& b, int ix, int iy) const;
  // Whether some offset in the belief's support lands the beam beyond its
  // landing distance (else nothing to sum).
  bool can_clip(const Beam& b) const { return glm::length(b.cell_xy) + support_mm_ > b.landing_mm; }
  // Normalises and finds the support's radius; a belief with no mass left
  // is re-centred.
  void normalise();
  double coordinate(int k) const { return -kHalfWidthMm + k * step_mm_; }
  double step_mm_;
  std::vector<double> w_;  // kPointsPerAxis^2, row-major (iy, ix)
  double support_mm_ = 0.0;  // the largest |d| with weight above kNegligible
  double pending_variance_mm2_ = 0.0;
};

// The landing distance from the pupil centre beyond which a beam of
// `beam_radius_mm` whose cell lies `distance_mm` from the centre keeps less
// than (1 - share_loss) of its share phi at the cell (eye-model.md 6; phi
// falls monotonically with the distance); infinite where it cannot.
double clip_landing_mm(double beam_radius_mm, double pupil_radius_mm, double distance_mm, double share_loss);

}  // namespace catra
