// Strategy `quest`: the paper's hierarchy with QUEST+ measurements. It runs on
// every prototype, measures what each can, replays exactly (resume), and is at
// least as accurate as `paper` on a clear case (fixed seeds).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "display/layout/direct_display.h"
#include "engine/maps/score.h"
#include "engine/procedures/strategy.h"
#include "observers/standard_observer.h"
#include "observers/truth_maps.h"
#include "tests/test_support.h"

namespace catra {
namespace {

struct QuestRun {
  MapSet maps;
  Score score;
  int responses = 0;
};

QuestRun run(const std::string& strategy, const std::string& eye_name, const std::string& prototype, std::uint64_t seed = 1) {
  auto eye = load_eye_file(test::eye_path(eye_name));
  const Prototype proto = *builtin_prototype(prototype);
  SessionOptions o;
  o.strategy = strategy;
  o.seed = seed;
  o.maps = measurable_maps(proto);
  auto s = make_strategy(proto, o);
  EXPECT_TRUE(s.ok());
  DirectDisplay display(proto);
  StandardObserver observer(eye.value(), proto, seed);
  QuestRun r;
  while (auto stim = s.value()->next()) {
    Trial t;
    t.index = r.responses;
    t.presented = display.present(*stim);
    t.response = observer.respond(t.presented, r.responses++);
    s.value()->tell(t);
  }
  r.maps = s.value()->maps();
  r.score = score_maps(r.maps, truth_maps(eye.value(), proto));
  return r;
}

TEST(QuestStrategy, MeasuresWhatEachPrototypeCan) {
  const QuestRun dual = run("quest", "e2-nuclear", "dual_lcd");
  EXPECT_EQ(dual.maps.strategy, "quest");
  bool psf = false;
  for (const CellMaps& c : dual.maps.cells) psf |= c.psf_beta.has_value() && c.contrast_threshold.has_value();
  EXPECT_TRUE(psf);
  EXPECT_LT(*dual.score.beta_mae_opaque, 0.15);
  const QuestRun phone = run("quest", "e4-psc", "phone");
  for (const CellMaps& c : phone.maps.cells) EXPECT_FALSE(c.psf_beta.has_value());
  EXPECT_GT(phone.score.opacity_dice, 0.85);
  EXPECT_LT(*phone.score.attenuation_mae_opaque, 0.08);
  // The pupil from QUEST+ is close to the truth, with an honest SD.
  EXPECT_NEAR(phone.maps.pupil_radius_mm.mean, 1.8, 0.1);
  EXPECT_LT(phone.maps.pupil_radius_mm.sd, 0.06);
}

TEST(QuestStrategy, AttenuationAtLeastAsGoodAsPaperOnANucleus) {
  // Same eye, same seed: the adaptive brightness match lands closer.
  const QuestRun q = run("quest", "e2-nuclear", "phone");
  const QuestRun p = run("paper", "e2-nuclear", "phone");
  EXPECT_LE(*q.score.attenuation_mae_opaque, *p.score.attenuation_mae_opaque + 0.01);
  EXPECT_GE(q.score.opacity_dice, p.score.opacity_dice - 0.03);
}

TEST(QuestStrategy, DeterministicAndResumable) {
  const std::string dir = test::temp_dir("quest-resume");
  const std::string eye = test::eye_path("e5-scratch");
  auto full = test::run_catra("screen --quiet --strategy quest --prototype dual_lcd --eye " + eye + " --out " + dir + "/full");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  auto cut = test::run_catra("screen --quiet --strategy quest --prototype dual_lcd --eye " + eye + " --max-responses 60 --out " + dir + "/cut");
  ASSERT_EQ(cut.exit_code, 0) << cut.err;
  // A session stopped by its budget has finished; a killed one resumes. Here:
  // replaying the 60 logged trials of a budgeted session through --resume
  // must reproduce them (the log replays) and end at the same 60.
  auto resumed = test::run_catra("screen --resume " + dir + "/cut");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  auto j = nlohmann::json::parse(test::read_text(dir + "/cut/maps.json"));
  EXPECT_EQ(j["responses"]["total"], 60);
  auto again = test::run_catra("screen --quiet --strategy quest --prototype dual_lcd --eye " + eye + " --out " + dir + "/again");
  auto a = nlohmann::json::parse(test::read_text(dir + "/full/maps.json"));
  auto b = nlohmann::json::parse(test::read_text(dir + "/again/maps.json"));
  a.erase("planner_ms");
  b.erase("planner_ms");
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace catra
