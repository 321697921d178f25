// The session log's form of a stimulus (engine/session/trial_json.h): exact
// round trips, the contrast target, and logs written before it was recorded.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/session/options_json.h"
#include "engine/session/trial_json.h"

namespace catra {
namespace {

Stimulus contrast_trial(ContrastTarget target) {
  Stimulus s;
  s.task = Task::kContrast;
  s.cell = {3, -2};
  s.contrast = 0.0123456789012345;
  s.orientation = 2;
  s.contrast_target = target;
  return s;
}

TEST(TrialJson, ContrastTargetRoundTrips) {
  for (const ContrastTarget t : {ContrastTarget::kCell, ContrastTarget::kClearLens, ContrastTarget::kUnstated}) {
    const Stimulus s = contrast_trial(t);
    auto back = stimulus_from_json(stimulus_to_json(s));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back.value().contrast_target, t);
    EXPECT_EQ(back.value().contrast, s.contrast);
    EXPECT_TRUE(same_stimulus(back.value(), s));
  }
  EXPECT_EQ(stimulus_to_json(contrast_trial(ContrastTarget::kClearLens))["contrast_target"], "clear_lens");
  EXPECT_FALSE(stimulus_to_json(contrast_trial(ContrastTarget::kUnstated)).contains("contrast_target"));
}

TEST(TrialJson, AnOldLogWithoutTheTargetStillReplays) {
  // A log written before the target was recorded matches either target; two
  // stated targets must agree.
  EXPECT_TRUE(same_stimulus(contrast_trial(ContrastTarget::kUnstated), contrast_trial(ContrastTarget::kClearLens)));
  EXPECT_TRUE(same_stimulus(contrast_trial(ContrastTarget::kCell), contrast_trial(ContrastTarget::kUnstated)));
  EXPECT_FALSE(same_stimulus(contrast_trial(ContrastTarget::kCell), contrast_trial(ContrastTarget::kClearLens)));
  Stimulus other = contrast_trial(ContrastTarget::kUnstated);
  other.contrast = 0.5;
  EXPECT_FALSE(same_stimulus(other, contrast_trial(ContrastTarget::kCell)));
}

TEST(TrialJson, AnUnknownTargetIsRefusedByName) {
  auto j = stimulus_to_json(contrast_trial(ContrastTarget::kCell));
  j["contrast_target"] = "lens";
  auto r = stimulus_from_json(j);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("contrast_target"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace catra

namespace catra {
namespace {

TEST(TrialJson, CatchTrialRoundTripsAndIsAbsentOtherwise) {
  Stimulus s;
  s.task = Task::kScan;
  s.cell = {-7, 4};
  s.catch_trial = true;
  auto back = stimulus_from_json(stimulus_to_json(s));
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back.value().catch_trial);
  EXPECT_TRUE(same_stimulus(back.value(), s));
  s.catch_trial = false;
  EXPECT_FALSE(stimulus_to_json(s).contains("catch_trial"));  // logs of sessions without catches are unchanged
  EXPECT_FALSE(same_stimulus(back.value(), s));
}

TEST(OptionsJson, CatchEveryRoundTripsAndIsValidated) {
  SessionOptions o;
  o.bayes.catch_every = 12;
  auto back = options_from_json(nlohmann::json::parse(options_to_json(o).dump()));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back.value().bayes.catch_every, 12);
  EXPECT_FALSE(options_to_json(SessionOptions{}).contains("catch_every"));
  nlohmann::json j = options_to_json(o);
  j["catch_every"] = 1;
  auto bad = options_from_json(j);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("catch_every"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace catra
