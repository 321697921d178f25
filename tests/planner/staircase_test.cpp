// The adjustment staircase: converges on a deterministic responder's
// threshold, halves its step at reversals, stops, and reports pinned bounds.
#include <cmath>

#include <gtest/gtest.h>

#include "planner/staircase.h"

namespace catra::planner {
namespace {

TEST(Staircase, ConvergesOnADeterministicThreshold) {
  StaircaseOptions o;
  o.start = 0.0;
  o.initial_step = 0.3;
  o.min_step = 0.02;
  o.reversals_to_stop = 8;
  o.max_steps = 60;
  Staircase s(o);
  const double threshold = -0.437;
  while (!s.done()) s.tell(s.current(), s.current() > threshold);
  EXPECT_EQ(s.reversals(), 8);
  EXPECT_NEAR(s.estimate(), threshold, 0.03);
  EXPECT_LE(s.standard_error(), 0.05);
}

TEST(Staircase, StepHalvesAtEachReversalDownToTheFloor) {
  StaircaseOptions o;
  o.start = 1.0;
  o.initial_step = 0.4;
  o.min_step = 0.1;
  Staircase s(o);
  s.tell(1.0, true);   // down 0.4 -> 0.6
  EXPECT_DOUBLE_EQ(s.current(), 0.6);
  s.tell(0.6, false);  // reversal: step 0.2, up -> 0.8
  EXPECT_DOUBLE_EQ(s.current(), 0.8);
  s.tell(0.8, true);   // reversal: step 0.1 -> 0.7
  EXPECT_NEAR(s.current(), 0.7, 1e-12);
  s.tell(0.7, false);  // reversal: floor 0.1 -> 0.8
  EXPECT_NEAR(s.current(), 0.8, 1e-12);
  EXPECT_EQ(s.reversals(), 3);
}

TEST(Staircase, StopsWhenPinnedAtABound) {
  StaircaseOptions o;
  o.start = 0.0;
  o.initial_step = 0.5;
  o.lower = -1.0;
  o.upper = 1.0;
  Staircase s(o);
  int steps = 0;
  while (!s.done() && steps < 100) {
    s.tell(s.current(), /*too_high=*/true);  // the match lies below the range
    ++steps;
  }
  EXPECT_TRUE(s.pinned_at_lower());
  EXPECT_LT(steps, 10);
  EXPECT_DOUBLE_EQ(s.estimate(), -1.0);
}

TEST(Staircase, StopsAtTheStepBudget) {
  StaircaseOptions o;
  o.max_steps = 5;
  o.reversals_to_stop = 100;
  Staircase s(o);
  for (int k = 0; k < 5; ++k) s.tell(s.current(), k % 2 == 0);
  EXPECT_TRUE(s.done());
}

}  // namespace
}  // namespace catra::planner
