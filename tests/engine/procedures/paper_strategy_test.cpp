// Strategy `paper` (the paper's section 3 and Figure 4) through the library:
// the phases it runs, what it measures on each prototype, and the accuracy it
// reaches on example eyes with fixed seeds (tolerances stated per test).
#include <gtest/gtest.h>

#include "display/layout/direct_display.h"
#include "engine/maps/maps_json.h"
#include "engine/maps/score.h"
#include "engine/procedures/paper_strategy.h"
#include "engine/session/session_log.h"
#include "engine/session/session_runner.h"
#include "engine/session/trial_json.h"
#include "observers/standard_observer.h"
#include "observers/truth_maps.h"
#include "tests/test_support.h"

namespace catra {
namespace {

struct Outcome {
  MapSet maps;
  Score score;
  std::vector<Task> tasks;  // in order
};

SessionOptions paper_options() {
  SessionOptions o;
  o.strategy = "paper";
  return o;
}

Outcome run(const std::string& eye_name, const std::string& prototype, SessionOptions options = paper_options()) {
  auto eye = load_eye_file(test::eye_path(eye_name));
  EXPECT_TRUE(eye.ok());
  const Prototype proto = *builtin_prototype(prototype);
  if (options.maps.empty()) options.maps = measurable_maps(proto);
  auto strategy = make_strategy(proto, options);
  EXPECT_TRUE(strategy.ok());
  const std::string dir = test::temp_dir("paper-" + eye_name + "-" + prototype + "-" + std::to_string(options.scan_points));
  SessionRecord rec;
  rec.options_json = "{}";
  auto log = SessionLog::create(dir + "/session.sqlite", rec);
  EXPECT_TRUE(log.ok());
  DirectDisplay display(proto);
  StandardObserver observer(eye.value(), proto, options.seed);
  SessionRunner runner(*strategy.value(), display, observer, log.value().get(), options);
  auto result = runner.run();
  EXPECT_TRUE(result.ok());
  Outcome o;
  o.maps = result.value().maps;
  o.score = score_maps(o.maps, truth_maps(eye.value(), proto, options.opacity_criterion));
  auto trials = log.value()->trials();
  for (const LoggedTrial& t : trials.value()) o.tasks.push_back(t.trial.presented.stimulus.task);
  return o;
}

TEST(PaperStrategy, HealthyEyeIsPupilThenOneScan) {
  const Outcome o = run("e1-healthy", "phone");
  EXPECT_EQ(o.maps.summary.cataract_decision, false);
  EXPECT_EQ(o.score.opacity_dice, 1.0);
  // Phases in the paper's order: pupil first, then the scan, nothing else
  // unless the scan found something (the slowed scan confirms lapses away).
  std::size_t k = 0;
  while (k < o.tasks.size() && o.tasks[k] == Task::kPupil) ++k;
  EXPECT_GT(k, 5u);
  for (; k < o.tasks.size(); ++k) EXPECT_EQ(o.tasks[k], Task::kScan);
  EXPECT_EQ(o.maps.responses->at("brightness"), 0);
  EXPECT_NEAR(o.maps.pupil_radius_mm.mean, 2.0, 0.1);
}

TEST(PaperStrategy, PinholeMaskMeasuresOpacityAndAttenuationOnly) {
  const Outcome o = run("e4-psc", "phone");
  for (const CellMaps& c : o.maps.cells) {
    EXPECT_TRUE(c.attenuation.has_value());
    EXPECT_FALSE(c.psf_beta.has_value());
    EXPECT_FALSE(c.contrast_threshold.has_value());
  }
  // Fixed seed: Dice and attenuation error well within the paper's reach.
  EXPECT_GT(o.score.opacity_dice, 0.85);
  EXPECT_LT(*o.score.attenuation_mae_opaque, 0.08);
  EXPECT_LT(*o.score.centroid_error_mm, 0.1);
}

TEST(PaperStrategy, DualLcdMeasuresPsfAndContrastAtMarkedCells) {
  const Outcome o = run("e2-nuclear", "dual_lcd");
  EXPECT_GT(o.maps.responses->at("psf"), 0);
  EXPECT_GT(o.maps.responses->at("contrast"), 0);
  for (const CellMaps& c : o.maps.cells) {
    EXPECT_TRUE(c.psf_beta.has_value());
    EXPECT_TRUE(c.contrast_threshold.has_value());
  }
  EXPECT_LT(*o.score.beta_mae_opaque, 0.15);
  // 0.051 on this seed since the pupil ring takes the dual LCD's achievable
  // lattice radii (0.57 mm pitch; display/layout/stimulus_layout.h), 0.04x before.
  EXPECT_LT(*o.score.contrast_mae_opaque, 0.06);
}

TEST(PaperStrategy, WideHaloGoesToTheContrastTest) {
  // A halo wider than the fovea: PSF matching cannot settle its width, so the
  // contrast test runs there, and the maps say so.
  const std::string dir = test::temp_dir("paper-wide-halo");
  const std::string eye = test::write_text(dir + "/wide.toml", R"(
name = "wide-halo"
[optics]
pupil_radius_mm = 2.0
[[opacity]]
shape = "ellipse"
center_mm = [0.0, 0.0]
radii_mm = [0.9, 0.9]
transmission = 0.4
scatter = 0.5
scatter_sigma_deg = 4.0
)");
  auto r = test::run_catra("screen --quiet --prototype dual_lcd --eye " + eye + " --out " + dir + "/s");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string maps = test::read_text(dir + "/s/maps.json");
  EXPECT_NE(maps.find("halo wider than the fovea at"), std::string::npos);
}

TEST(PaperStrategy, UniformCataractWarnsThatThereIsNoClearReference) {
  const Outcome o = run("e6-uniform", "dual_lcd");
  bool warned = false;
  for (const std::string& w : o.maps.summary.warnings) warned |= w.find("no clear reference") != std::string::npos;
  EXPECT_TRUE(warned);
  // And on the phone.
  const Outcome phone = run("e6-uniform", "phone");
  warned = false;
  for (const std::string& w : phone.maps.summary.warnings) warned |= w.find("no clear reference") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(PaperStrategy, ScanPointsScanAnEvenSubsetAndInterpolate) {
  SessionOptions opt = paper_options();
  opt.scan_points = 24;
  const Outcome sub = run("e2-nuclear", "phone", opt);
  const Outcome all = run("e2-nuclear", "phone");
  // The first pass covers about 24 cells.
  std::size_t k = 0;
  while (sub.tasks[k] == Task::kPupil) ++k;
  const std::size_t first = k;
  // (the automatic pass is followed by the slowed one over the faded cells)
  EXPECT_LT(sub.maps.responses->at("scan"), 24 + 24);
  EXPECT_GE(sub.maps.responses->at("scan"), 18);
  EXPECT_GT(first, 0u);
  EXPECT_EQ(sub.maps.cells.size(), all.maps.cells.size());
  EXPECT_LT(sub.maps.responses->at("scan") + sub.maps.responses->at("brightness"),
            all.maps.responses->at("scan") + all.maps.responses->at("brightness"));
  // A coarse, interpolated map still finds the nucleus.
  EXPECT_GT(sub.score.opacity_dice, 0.5);
  ASSERT_TRUE(sub.score.centroid_error_mm);
  EXPECT_LT(*sub.score.centroid_error_mm, 0.4);
}

TEST(PaperStrategy, StrategyIsAFunctionOfItsTrials) {
  // Replaying a session's trials into a fresh strategy asks the same stimuli
  // and gives the same maps, along the way and at the end.
  const Prototype proto = *builtin_prototype("dual_lcd");
  SessionOptions options = paper_options();
  options.maps = measurable_maps(proto);
  auto eye = load_eye_file(test::eye_path("e5-scratch"));
  auto a = make_strategy(proto, options);
  auto b = make_strategy(proto, options);
  DirectDisplay display(proto);
  StandardObserver observer(eye.value(), proto, 1);
  int n = 0;
  while (auto s = a.value()->next()) {
    Trial t;
    t.index = n;
    t.presented = display.present(*s);
    t.response = observer.respond(t.presented, n);
    a.value()->tell(t);
    auto sb = b.value()->next();
    ASSERT_TRUE(sb.has_value());
    ASSERT_EQ(stimulus_to_json(*sb).dump(), stimulus_to_json(*s).dump()) << "trial " << n;
    b.value()->tell(t);
    if (n % 40 == 0) {
      ASSERT_EQ(maps_to_json(b.value()->maps()).dump(), maps_to_json(a.value()->maps()).dump()) << "after trial " << n;
    }
    ++n;
  }
  EXPECT_FALSE(b.value()->next().has_value());
  EXPECT_GT(n, 50);
  EXPECT_EQ(maps_to_json(b.value()->maps()).dump(), maps_to_json(a.value()->maps()).dump());
}

TEST(PaperStrategy, UnknownStrategiesAreErrors) {
  const Prototype proto = *builtin_prototype("phone");
  SessionOptions o;
  o.strategy = "magic";
  auto s = make_strategy(proto, o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("available: bayes, paper, quest"), std::string::npos);
}

}  // namespace
}  // namespace catra
