// What strategy bayes infers about the eye's drift from the realignments
// (engine/procedures/bayes_eye_offset.h): the closed forms, and the estimate
// against simulated random walks of known drift.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "engine/core/rng.h"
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

TEST(EyeOffset, NoDriftUntilTheFirstRealignment) {
  EyeOffsetModel m;
  for (int k = 1; k <= 100; ++k) m.tell(trial_at(1.2 * k, 1.2, false));
  EXPECT_EQ(m.realignments(), 0);
  EXPECT_EQ(m.drift_mm_per_sqrt_min(), 0.0);
  EXPECT_EQ(m.offset_sd_mm(120.0), 0.0);
  EXPECT_EQ(m.offset_sd_mm(1e6), 0.0);
}

TEST(EyeOffset, ClosedForms) {
  EyeOffsetModel m;
  // Realigned on the answer shown at 60 s (told at 61.2 s): one exit in one
  // minute, so D^2 = r^2 / 2 per minute.
  m.tell(trial_at(61.2, 1.2, true));
  const double r = EyeOffsetModel::kRealignThresholdMm;
  EXPECT_NEAR(m.drift_mm_per_sqrt_min(), r / std::sqrt(2.0), 1e-12);
  // Just re-centred: no offset yet; after t minutes D^2 t; capped at the
  // variance of a uniform distribution over the disc, r^2 / 4.
  EXPECT_NEAR(m.offset_sd_mm(60.0), 0.0, 1e-12);
  EXPECT_NEAR(m.offset_sd_mm(60.0 + 0.25 * 60.0), std::sqrt(r * r / 2.0 * 0.25), 1e-12);
  EXPECT_NEAR(m.offset_sd_mm(60.0 + 10 * 60.0), r / 2.0, 1e-12);
  // A second exit two minutes later: k = 2 in T = 3 minutes.
  m.tell(trial_at(241.0, 1.0, true));
  EXPECT_EQ(m.realignments(), 2);
  EXPECT_NEAR(m.drift_mm_per_sqrt_min(), std::sqrt(2.0 * r * r / (2.0 * 4.0)), 1e-12);
}

// The eye-model.md 6 walk (per-axis SD D sqrt(minutes), re-centred at the
// threshold), 1.2 s per answer: the rate of realignments gives D back.
// Tolerance 10%: about 50 to 200 exits per walk (a relative SD of the
// moment estimate of 7% to 3.5%), and the discrete steps overshoot the
// threshold a little (exits come late, so D reads slightly low).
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
      if (glm::length(offset) >= EyeOffsetModel::kRealignThresholdMm) offset = glm::dvec2(0.0), realigned = true;
      t_s += step_s;
      m.tell(trial_at(t_s, step_s, realigned));
    }
    EXPECT_GT(m.realignments(), 40) << d_true;
    EXPECT_NEAR(m.drift_mm_per_sqrt_min(), d_true, 0.1 * d_true) << m.realignments() << " realignments";
  }
}

}  // namespace
}  // namespace catra
