// Strategy bayes's covering (engine/procedures/bayes_covering.h): which
// places a probed beam has looked at, exactly, on the phone's lattice.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <boost/math/distributions/normal.hpp>

#include "engine/procedures/bayes_candidates.h"
#include "engine/procedures/bayes_covering.h"
#include "engine/procedures/bayes_lens_model.h"

namespace catra {
namespace {

struct Fixture {
  Prototype proto = *builtin_prototype("phone");
  SessionOptions options;
  BayesLensModel model{proto, options, Estimate{1.0, 0.02}};
  Covering covering{model, 0.1};

  // Node stats with every node believed clear, but for `opaque`.
  NodeStats believed(std::vector<Cell> opaque = {}) const {
    NodeStats st;
    st.p.assign(model.lattice().size(), 0.0);
    for (const Cell& c : opaque) st.p[model.lattice().index.at(c)] = 0.5;
    return st;
  }
  static Stimulus match(Cell test, Cell reference) {
    Stimulus s;
    s.task = Task::kBrightness;
    s.cell = test;
    s.reference_cell = reference;
    return s;
  }
};

TEST(BayesCovering, TheRadiusIsTheSmallestOpacitysAndTheSamplesAreReachable) {
  Fixture f;
  EXPECT_NEAR(f.covering.radius_mm(), std::sqrt(0.1 / M_PI), 1e-12);  // 0.178 mm
  // Every sample lies inside the pupil and within the radius of a test cell.
  ASSERT_FALSE(f.covering.samples().empty());
  for (const Cell& s : f.covering.samples()) {
    EXPECT_LE(glm::length(f.model.xy(s)), 1.0 + 1e-9);
    bool near_test = false;
    for (const Cell& t : f.model.lattice().tests) {
      near_test = near_test || glm::length(f.model.xy(t) - f.model.xy(s)) <= f.covering.radius_mm() + 1e-9;
    }
    EXPECT_TRUE(near_test) << s.i << "," << s.j;
  }
  EXPECT_EQ(f.covering.covered_share(f.believed()), 0.0);
}

TEST(BayesCovering, AMatchCoversBothBeamsNeighbourhoodsAScanNone) {
  Fixture f;
  const double n = static_cast<double>(f.covering.samples().size());
  Stimulus scan;
  scan.task = Task::kScan;
  scan.cell = Cell{0, 0};
  f.covering.tell(scan);
  EXPECT_TRUE(f.covering.probed(Cell{0, 0}));
  EXPECT_TRUE(f.covering.probed_clear(Cell{0, 0}, f.believed()));  // a reference now
  EXPECT_EQ(f.covering.covered_share(f.believed()), 0.0);           // but no cover
  // Within 0.178 mm of a cell centre on the 0.138 mm lattice: the cell and its
  // four neighbours (the diagonals are 0.195 mm away). (0,0) and (1,0) share
  // two of them: 8 cells.
  f.covering.tell(Fixture::match(Cell{1, 0}, Cell{0, 0}));
  EXPECT_EQ(f.covering.matches(Cell{0, 0}), 1);
  EXPECT_NEAR(f.covering.covered_share(f.believed()), 8.0 / n, 1e-12);
  // A beam whose node is not believed clear covers nothing.
  EXPECT_NEAR(f.covering.covered_share(f.believed({Cell{1, 0}})), 5.0 / n, 1e-12);
  EXPECT_FALSE(f.covering.probed_clear(Cell{1, 0}, f.believed({Cell{1, 0}})));
  // What a match would add: at (0,3) its own five cells; at (3,0) four
  // ((2,0) is covered by (1,0)); at (2,0) three.
  const std::vector<bool> cov = f.covering.covered(f.believed());
  EXPECT_EQ(f.covering.new_cover(Cell{0, 3}, cov), 5);
  EXPECT_EQ(f.covering.new_cover(Cell{3, 0}, cov), 4);
  EXPECT_EQ(f.covering.new_cover(Cell{2, 0}, cov), 3);
  // A wide dot is no probe of its cell.
  Stimulus wide = Fixture::match(Cell{0, 3}, Cell{0, 0});
  wide.dot_radius_px = 2;
  f.covering.tell(wide);
  EXPECT_FALSE(f.covering.probed(Cell{0, 3}));
}

TEST(BayesCovering, ATestBeamCoversOnlyWhileItsOwnAnswersDoNotFavourAnOpacity) {
  Fixture f;
  const double n = static_cast<double>(f.covering.samples().size());
  // (1,0) answered against an opacity once (-1 nat): only the reference's
  // five cells are covered, however clear the field believes (1,0).
  auto test_said = [](double nats) {
    BayesLensModel::OwnEvidence e;
    e.test_nats = nats, e.test_counts = true;
    return e;
  };
  f.covering.tell(Fixture::match(Cell{1, 0}, Cell{0, 0}), test_said(-1.0));
  EXPECT_NEAR(f.covering.covered_share(f.believed()), 5.0 / n, 1e-12);
  f.covering.tell(Fixture::match(Cell{1, 0}, Cell{0, 0}), test_said(0.6));
  EXPECT_NEAR(f.covering.covered_share(f.believed()), 5.0 / n, 1e-12);  // -0.4 in all
  f.covering.tell(Fixture::match(Cell{1, 0}, Cell{0, 0}), test_said(0.6));
  EXPECT_NEAR(f.covering.covered_share(f.believed()), 8.0 / n, 1e-12);  // +0.2: covers
  // The reference's own evidence is not the test's: (0,0) still covers.
  EXPECT_EQ(f.covering.matches(Cell{0, 0}), 3);
  // A reference the answer spoke of (a match at equal luminance) is judged
  // by its own answers too; one that it did not (counts false) is not.
  BayesLensModel::OwnEvidence against_ref;
  against_ref.reference_nats = -0.7, against_ref.reference_counts = true;
  f.covering.tell(Fixture::match(Cell{0, 3}, Cell{0, 0}), against_ref);
  BayesLensModel::OwnEvidence silent;
  silent.reference_nats = -5.0;  // counts false: ignored
  f.covering.tell(Fixture::match(Cell{0, 3}, Cell{0, 6}), silent);
  // (0,0) covers nothing now: of its five cells the three (1,0) does not
  // reach are uncovered. (0,3), a test nothing judged, covers its five, and
  // (0,6) its five: 5 + 5 + 5.
  EXPECT_NEAR(f.covering.covered_share(f.believed()), 15.0 / n, 1e-12);
}

TEST(BayesCovering, AMatchsOwnEvidenceIsTheLikelihoodRatioOfItsTestBeamClearAgainstTheCriterion) {
  Fixture f;
  Stimulus scan;
  scan.task = Task::kScan;
  scan.cell = Cell{1, 0};
  EXPECT_EQ(f.model.own_match_evidence(scan, true).test_nats, 0.0);
  EXPECT_FALSE(f.model.own_match_evidence(scan, true).test_counts);
  // Test and reference at the same radius (the Stiles-Crawford term is 0).
  const Cell t{1, 0}, ref{0, 1};
  Stimulus wide = brightness_question(f.proto, t, 2, ref, 0.0);
  EXPECT_EQ(f.model.own_match_evidence(wide, true).test_nats, 0.0);
  EXPECT_FALSE(f.model.own_match_evidence(wide, true).reference_counts);
  // From the two answers' ratios, P(yes | clear) and P(yes | criterion):
  // ln(p0 / pc) and ln((1 - p0) / (1 - pc)).
  const double lapse = BayesPopulation::kLapse;
  const boost::math::normal z;
  std::vector<double> yes_at, no_at, ref_swing, test_swing;
  const std::vector<double> levels = {-0.3, 0.0, 0.223, 0.5};
  for (double log_ratio : levels) {
    const Stimulus s = brightness_question(f.proto, t, 0, ref, log_ratio);
    const BayesLensModel::OwnEvidence on_yes = f.model.own_match_evidence(s, true);
    const BayesLensModel::OwnEvidence on_no = f.model.own_match_evidence(s, false);
    const double yes = on_yes.test_nats, no = on_no.test_nats;
    // The reference's ratios mirror the test's: "test brighter" speaks
    // against a clear reference, never for it.
    EXPECT_LT(on_yes.reference_nats, 0.0) << log_ratio;
    EXPECT_GT(on_no.reference_nats, 0.0) << log_ratio;
    ref_swing.push_back(on_no.reference_nats - on_yes.reference_nats);
    test_swing.push_back(yes - no);
    EXPECT_EQ(on_yes.test_counts, yes - no >= BayesLensModel::kOwnEvidenceSwingNats);
    EXPECT_GT(yes, 0.0) << log_ratio;  // "test brighter" says clear
    EXPECT_LT(no, 0.0) << log_ratio;
    const double ey = std::exp(yes), en = std::exp(no);
    const double pc = (1.0 - en) / (ey - en), p0 = ey * pc;
    // The probit gap is the criterion's log share over the Weber fraction,
    // narrowed by the spread of the rest of the match (reference, rho).
    auto probit = [&](double p) { return boost::math::quantile(z, (p - 0.5 * lapse) / (1.0 - lapse)); };
    const double gap = probit(p0) - probit(pc);
    EXPECT_GT(gap, 0.0);
    EXPECT_LE(gap, -std::log(1.0 - f.model.opacity_criterion()) / BayesPopulation::weber() + 1e-9);
    yes_at.push_back(yes), no_at.push_back(no);
  }
  // "Brighter" says most at equal luminance (a criterion-level test would
  // look dimmer there: P(yes) about 0.01 against 0.5), "dimmer" says most at
  // the criterion's level (ln(1 / 0.8) = 0.223: a clear test looks dimmer
  // only by a lapse); far from both, an answer says little.
  EXPECT_EQ(std::max_element(yes_at.begin(), yes_at.end()) - yes_at.begin(), 1);
  EXPECT_EQ(std::min_element(no_at.begin(), no_at.end()) - no_at.begin(), 2);
  EXPECT_GT(yes_at[1], 2.0);
  EXPECT_LT(no_at[2], -2.0);
  EXPECT_LT(yes_at[0], 0.1);
  EXPECT_GT(no_at[3], -0.5);
  // At equal luminance an answer speaks of both beams (a swing of 4.3 nats
  // each: 3.6 for the one it clears, 0.68 against the other); at the
  // criterion's level of the test only (the reference's swing near 0).
  EXPECT_GT(ref_swing[1], 3.0);
  EXPECT_GT(test_swing[1], 3.0);
  EXPECT_LT(ref_swing[2], BayesLensModel::kOwnEvidenceSwingNats);
  EXPECT_GT(test_swing[2], 3.0);
}

TEST(BayesCovering, APartnerIsAnUncoveredBeamAtTheTargetsRadiusOutsideItsDisc) {
  Fixture f;
  const std::vector<bool> none(f.covering.samples().size(), false);
  const Cell t{3, 0};
  const std::optional<Cell> p = covering_partner(f.covering, f.model, none, t);
  ASSERT_TRUE(p.has_value());
  const double rt = glm::length(f.model.xy(t)), rp = glm::length(f.model.xy(*p));
  EXPECT_GT(glm::length(f.model.xy(*p) - f.model.xy(t)), 2.0 * f.covering.radius_mm());
  // Within a tenth of the Weber fraction of Stiles-Crawford uncertainty.
  EXPECT_LE(std::abs(rp * rp - rt * rt) * std::log(10.0) * BayesPopulation::kRhoSd, 0.1 * BayesPopulation::weber() + 1e-12);
  EXPECT_EQ(f.covering.new_cover(*p, none), 5);  // a whole disc of new cover
  // With every cell covered there is none.
  const std::vector<bool> all(f.covering.samples().size(), true);
  EXPECT_FALSE(covering_partner(f.covering, f.model, all, t).has_value());
}

}  // namespace
}  // namespace catra
