// The planner of strategy `bayes` (bayes_strategy.h): each step reads the
// model (bayes_lens_model.h), runs the miss check every 25th answer
// (bayes_miss_check.h), checks the stopping rules (bayes_stopping.h), scores
// the candidate questions (bayes_candidates.h, and the dual LCD's PSF and
// contrast measurements here) by the acquisition functions
// (planner/acquisition/look_ahead.h), and asks the best.
#include "engine/procedures/bayes_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <boost/math/distributions/poisson.hpp>
#include <glm/geometric.hpp>

#include "engine/core/rng.h"
#include "engine/optics/geometry.h"
#include "engine/procedures/bayes_candidates.h"
#include "engine/procedures/bayes_covering.h"
#include "engine/procedures/bayes_lens_model.h"
#include "engine/procedures/map_assembly.h"
#include "engine/procedures/bayes_miss_check.h"
#include "engine/procedures/bayes_stopping.h"
#include "engine/procedures/information_bound.h"
#include "planner/acquisition/look_ahead.h"

namespace catra {

namespace {

using planner::BinaryObservation;
using planner::GaussianField;
using planner::LinearForm;
using planner::std_normal_cdf;

constexpr double kResponseTimeS = 1.2;
// A QUEST+ trial of a PSF or contrast measurement takes about this share of
// its parameter's variance (measured on the quest grids: 6-10 trials bring the
// SD to a third).
constexpr double kQuestShrink = 0.3;
// The miss check runs every this many field answers (it costs a Cholesky of
// each field of weight), and every kMissCheckNearEvery when the last one was
// near a verdict (issue 26: "the check near the threshold every few answers,
// not every 25").
constexpr int kMissCheckEvery = 25;
constexpr int kMissCheckNearEvery = 5;

// What a candidate question measures.
enum class Measures { kField, kPsf, kContrastCell, kContrastC0 };

struct Candidate {
  Stimulus stimulus;
  double score = -1.0;
  Measures measures = Measures::kField;
};

}  // namespace

struct BayesModel::Impl {
  Prototype proto;
  SessionOptions opts;
  const MeasurementMethod* quest = nullptr;
  BayesLensModel model;
  MissCheck miss;
  Covering covering;
  bool checked_covered = false;        // a miss check ran with the covering complete

  // PSF and contrast (dual LCD).
  std::map<Cell, std::unique_ptr<PsfMeasure>> psf;
  std::map<Cell, int> psf_trials;
  std::map<Cell, std::unique_ptr<ContrastMeasure>> contrast;
  std::map<Cell, int> contrast_trials;
  std::unique_ptr<ContrastMeasure> c0;
  int c0_trials = 0;
  // The maps read only measurements with answers: plan() creates a
  // measurement when it first scores it, and a strategy rebuilt from its
  // trials alone (tell() without next()) must give the same maps.
  std::optional<Cell> c0_cell;
  std::set<Cell> halo_wide;
  Measures last_measures = Measures::kField;  // for logs that do not name the contrast target
  bool trace = false;       // CATRA_BAYES_TRACE set: one line per question on stderr
  bool trace_risk = false;  // CATRA_BAYES_TRACE=2: also the nodes of highest miss risk at each check

  // The last miss check (every kMissCheckEvery field answers): at which
  // answer, and its values.
  int exceedance_at = -1;
  Exceedance exceedance_now;
  double p_missed = 1.0;
  // The lowest p_missed so far (by a 20% step) and the answer it came at:
  // the stall rule reads how long it has not fallen.
  double best_p_missed = 1.0;
  int best_p_missed_at = 0;

  Impl(const Prototype& p, const SessionOptions& o, Estimate pupil, const MeasurementMethod& q)
      : proto(p),
        opts(o),
        quest(&q),
        model(p, o, pupil),
        miss(model.lattice(), o.seed, o.bayes.min_opacity_mm2, model.pitch_mm()),
        covering(model, o.bayes.min_opacity_mm2) {}

  bool wants(MapKind k) const { return opts.maps.count(k) > 0; }
  bool fresh() const { return exceedance_at >= 0 && exceedance_at == model.field_answers(); }

  // p_large does not depend on which nodes are called opaque, and the draws
  // use the same normals at every check: when plan() has just run the check
  // on these fields, its value is this one exactly.
  double p_large_h1() const {
    if (fresh()) return exceedance_now.p_large;
    return miss.run(model, std::vector<bool>(model.lattice().size(), true)).p_large;
  }

  // The implicit catch trials (Reliability, map_set.h).
  Reliability reliability;
  void count_reliability(Task task, double p_yes, bool yes) {
    constexpr double kConfident = 0.95;
    const bool sure_yes = p_yes >= kConfident, sure_no = p_yes <= 1.0 - kConfident;
    if (!sure_yes && !sure_no) return;
    const bool contradicted = sure_yes != yes;
    ++reliability.confident;
    reliability.contradicted += contradicted;
    reliability.expected_contradicted += sure_yes ? 1.0 - p_yes : p_yes;
    if (task != Task::kScan) return;
    if (sure_no) ++reliability.scan_confident_clear, reliability.scan_false_faded += contradicted;
    if (sure_yes) ++reliability.scan_confident_faded, reliability.scan_false_clear += contradicted;
  }

  void run_miss_check(const std::vector<bool>& called_opaque, double pi1, double pi2, const NodeStats& sp);
  // The dual LCD's PSF and contrast measurements worth a trial now; clears
  // `targets_met` where one has not reached its target.
  void measurement_candidates(const NodeStats& st, double pi1, double pi2, const std::vector<bool>& called_opaque,
                              const std::vector<std::pair<double, Cell>>& refs, bool& targets_met, Candidate& best);
};

BayesModel::BayesModel(const Prototype& prototype, const SessionOptions& options, Estimate pupil_radius_mm,
                       const MeasurementMethod& quest)
    : impl_(std::make_unique<Impl>(prototype, options, pupil_radius_mm, quest)) {
  impl_->trace = std::getenv("CATRA_BAYES_TRACE") != nullptr;
  impl_->trace_risk = impl_->trace && std::string(std::getenv("CATRA_BAYES_TRACE")) == "2";
}

BayesModel::~BayesModel() = default;

double BayesModel::p_cataract() const {
  // P(cataract_present) = P(H2) + P(H1) P(an opacity of at least
  // min_opacity_mm2 at the criterion within reach | H1), the second by Monte
  // Carlo over the H1 fields (bayes_miss_check.h; fixed seed:
  // deterministic): the value the verdicts read, so that the reported P and
  // the outcome agree with the rule that stopped the session.
  const Impl& m = *impl_;
  const auto pr = m.model.hypothesis_probabilities();
  return std::clamp(pr.h2 + pr.h1 * m.p_large_h1(), 0.0, 1.0);
}

void BayesModel::advance_eye(bool recentred, double offset_variance_mm2, double bound_mm) {
  impl_->model.advance_eye(recentred, offset_variance_mm2, bound_mm);
}

void BayesModel::tell(const Trial& trial) {
  Impl& m = *impl_;
  const Stimulus& s = trial.presented.stimulus;
  const Response& r = trial.response;
  if (s.task == Task::kScan || s.task == Task::kBrightness) {
    // The beam's own evidence is read before the update (the same state on a
    // resumed session's replay).
    const BayesLensModel::OwnEvidence own = m.model.own_match_evidence(s, r.yes);
    const double p_yes = m.model.tell(s, r.yes);
    m.covering.tell(s, own);
    if (s.catch_trial) {
      // Which kind: beyond the pupil's edge (mostly outside it: expected
      // "faded") or at a clear cell (expected "clear").
      const double phi = pupil_share(m.model.beam_radius_mm(), m.model.pupil_radius_mm().mean,
                                     glm::length(m.model.xy(s.cell)));
      if (phi < 0.5) {
        ++m.reliability.catch_fn_shown, m.reliability.catch_fn_failed += !r.yes;
      } else {
        ++m.reliability.catch_fp_shown, m.reliability.catch_fp_failed += r.yes;
      }
      return;
    }
    m.count_reliability(s.task, p_yes, r.yes);
    return;
  }
  if (s.task == Task::kPsf) {
    auto it = m.psf.find(s.cell);
    if (it == m.psf.end()) it = m.psf.emplace(s.cell, m.quest->psf(0.3)).first;
    it->second->tell(s.model_beta, s.model_sigma_deg, r.yes, r.yes2);
    const int n = ++m.psf_trials[s.cell];
    // The width answers cannot settle beyond the fovea: a halo there keeps
    // its sigma at or past the fovea radius.
    if (n >= 6 && map_assembly::halo_wider_than_fovea(it->second->sigma_deg().mean)) m.halo_wide.insert(s.cell);
    return;
  }
  if (s.task == Task::kContrast) {
    const bool correct = r.orientation == s.orientation;
    // The trial names its measurement; logs written before it did are read
    // by what was last planned (a replay plans every trial before telling it).
    const bool clear_lens = s.contrast_target == ContrastTarget::kUnstated
                                ? m.last_measures == Measures::kContrastC0
                                : s.contrast_target == ContrastTarget::kClearLens;
    if (clear_lens) {
      if (!m.c0) m.c0 = m.quest->contrast(m.opts.contrast_orientations);
      m.c0->tell(s.contrast, correct);
      ++m.c0_trials;
    } else {
      auto it = m.contrast.find(s.cell);
      if (it == m.contrast.end()) it = m.contrast.emplace(s.cell, m.quest->contrast(m.opts.contrast_orientations)).first;
      it->second->tell(s.contrast, correct);
      ++m.contrast_trials[s.cell];
    }
  }
}

void BayesModel::Impl::run_miss_check(const std::vector<bool>& called_opaque, double pi1, double pi2,
                                      const NodeStats& sp) {
  const NodeLattice& L = model.lattice();
  const int M = L.size();
  exceedance_now = miss.run(model, called_opaque);
  exceedance_at = model.field_answers();
  bool all_opaque = true;
  for (int n = 0; n < M; ++n) all_opaque = all_opaque && (!L.inside[n] || called_opaque[n]);
  p_missed = pi1 * exceedance_now.p_missed + (all_opaque ? 0.0 : pi2);
  if (p_missed < 0.8 * best_p_missed) best_p_missed = p_missed, best_p_missed_at = model.field_answers();
  if (trace_risk) {
    std::vector<std::pair<double, int>> top;
    for (int n = 0; n < M; ++n) top.emplace_back(-exceedance_now.miss_risk[n], n);
    std::sort(top.begin(), top.end());
    std::fprintf(stderr, "risk:");
    for (int k = 0; k < 8 && k < M; ++k) {
      const int n = top[k].second;
      std::fprintf(stderr, " (%d,%d r=%.2f risk=%.3f sd=%.2f m=%.2f)", L.nodes[n].i, L.nodes[n].j,
                   glm::length(L.xy_mm[n]), -top[k].first, std::sqrt(sp.v[n]), sp.m[n]);
    }
    std::fprintf(stderr, "\n");
  }
}

void BayesModel::Impl::measurement_candidates(const NodeStats& st, double pi1, double pi2,
                                              const std::vector<bool>& called_opaque,
                                              const std::vector<std::pair<double, Cell>>& refs, bool& targets_met,
                                              Candidate& best) {
  const bool want_psf = wants(MapKind::kPsf) && !opts.screen;
  const bool want_contrast = wants(MapKind::kContrast) && !opts.screen;
  if ((!want_psf && !want_contrast) || refs.empty()) return;
  const BayesOptions& b = opts.bayes;
  const NodeLattice& L = model.lattice();
  const Cell clear = refs.front().second;
  int clear_cells = 0;
  for (int n = 0; n < L.size(); ++n) clear_cells += L.inside[n] && !called_opaque[n];
  auto offer = [&](double gain, Measures measures, Stimulus s) {
    const double score = gain / kResponseTimeS;
    if (score > best.score) best = Candidate{s, score, measures};
  };
  for (const Cell& t : L.tests) {
    const int n = L.index.at(t);
    const double pm = pi1 * st.p[n] + pi2;
    if (pm < 0.5) continue;
    // A measurement that has reached its own QUEST+ stopping rule (target SD
    // or 40 trials) is not offered again.
    if (want_psf && !halo_wide.count(t) && !(psf.count(t) && psf.at(t)->done())) {
      auto it = psf.find(t);
      if (it == psf.end()) it = psf.emplace(t, quest->psf(std::clamp(st.ea[n], 0.05, 0.95))).first;
      const PsfMeasure& pm_ = *it->second;
      const double vb = std::pow(pm_.beta().sd / b.target_beta_sd, 2);
      const double sl = pm_.sigma_deg().sd / std::max(1e-6, pm_.sigma_deg().mean);
      const double vs = std::pow(sl / b.target_log_sigma_sd, 2);
      if (pm_.beta().sd > b.target_beta_sd || sl > b.target_log_sigma_sd) targets_met = false;
      Stimulus s;
      s.task = Task::kPsf;
      s.cell = t;
      s.reference_cell = clear;
      s.model_beta = pm_.model_beta();
      s.model_sigma_deg = pm_.model_sigma_deg();
      offer(pm * kQuestShrink * (vb + vs), Measures::kPsf, s);
    }
    if ((want_contrast || want_psf) && halo_wide.count(t) && !(contrast.count(t) && contrast.at(t)->done())) {
      auto it = contrast.find(t);
      if (it == contrast.end()) it = contrast.emplace(t, quest->contrast(opts.contrast_orientations)).first;
      const Estimate c = it->second->threshold();
      if (c.sd > b.target_contrast_sd) targets_met = false;
      Stimulus s;
      s.task = Task::kContrast;
      s.cell = t;
      s.contrast = it->second->contrast();
      s.contrast_target = ContrastTarget::kCell;
      offer(pm * kQuestShrink * std::pow(c.sd / b.target_contrast_sd, 2), Measures::kContrastCell, s);
    }
  }
  if ((want_contrast || !halo_wide.empty()) && !(c0 && c0->done())) {
    if (!c0) c0 = quest->contrast(opts.contrast_orientations);
    if (!c0_cell) c0_cell = clear;
    const Estimate c = c0->threshold();
    if (c.sd > b.target_contrast_sd) targets_met = false;
    Stimulus s;
    s.task = Task::kContrast;
    s.cell = *c0_cell;
    s.contrast = c0->contrast();
    s.contrast_target = ContrastTarget::kClearLens;
    offer(std::max(1, clear_cells) * kQuestShrink * std::pow(c.sd / b.target_contrast_sd, 2), Measures::kContrastC0,
          s);
  }
}

std::optional<Stimulus> BayesModel::plan(int trial_index) {
  Impl& m = *impl_;
  const BayesLensModel& model = m.model;
  const NodeLattice& L = model.lattice();
  const BayesOptions& b = m.opts.bayes;
  // Stopping rules read the fields averaged by their evidence; questions are
  // scored under the three length scales in turn (answer n under field n mod
  // 3), so that a cell only the smooth field believes clear, by correlation
  // with its neighbours, is still asked about (measured: scoring under the
  // best field alone never probed the centre of e2-nuclear on the dual LCD
  // and declared it clear).
  const auto st = model.node_stats_averaged();
  const GaussianField& g = model.fields()[model.field_answers() % model.fields().size()];
  const auto sp = model.node_stats(g);
  const auto pr_models = model.hypothesis_probabilities();
  const auto h0 = model.h0().summary();
  const auto h2 = model.h2().summary();
  const double pi1 = pr_models.h1, pi0 = pr_models.h0, pi2 = pr_models.h2;
  const int M = L.size();
  const double t_a = b.target_attenuation_sd;
  const bool want_opacity = m.wants(MapKind::kOpacity) || m.opts.screen;
  const bool want_att = m.wants(MapKind::kAttenuation) && !m.opts.screen;

  // --- The state the stopping rules read ---
  BayesStopState stop;
  stop.screen = m.opts.screen;
  stop.field_answers = model.field_answers();
  stop.pi0 = pi0, stop.pi1 = pi1, stop.pi2 = pi2;
  double e_mis = 0.0, sd2_opaque = 0.0;
  int n_opaque = 0;
  std::vector<bool> called_opaque(M, false);
  for (int n = 0; n < M; ++n) {
    if (!L.inside[n]) continue;
    stop.p_max = std::max(stop.p_max, st.p[n]);
    const double pm = pi1 * st.p[n] + pi2;
    e_mis += L.cells_per_node * std::min(pm, 1.0 - pm);
    stop.e_opaque += L.cells_per_node * pm;
    if (pm >= 0.5) {
      called_opaque[n] = true;
      sd2_opaque += model.mixture(pr_models, st.ea[n], st.va[n], h0, h2).second;
      ++n_opaque;
    }
  }
  // Which sample cells are covered, once per question (the covering below
  // reads it too).
  const std::vector<bool> covered_now = m.covering.covered(st);
  const double covered_share = m.covering.share(covered_now);
  stop.covered_share = covered_share;
  stop.scans = m.covering.scans();
  // The miss check every kMissCheckEvery answers (the time to choose a
  // question is a goal: p95 stays clear of it), every kMissCheckNearEvery
  // near a verdict (the last check's P(cataract_present) within 0.15 of
  // "clear" with the lens covered, or, screening, past 0.8, or a single
  // node already opaque at 90%), and once when the covering completes.
  const int answers = model.field_answers();
  bool check = answers % kMissCheckEvery == 0;
  const bool covered = covered_share >= kMinCoveredShare;
  if (m.exceedance_at >= 0 && answers % kMissCheckNearEvery == 0) {
    const double p = pi2 + pi1 * m.exceedance_now.p_large;
    check = check || (covered && p <= 0.15) || (m.opts.screen && (p >= 0.8 || pi2 + pi1 * stop.p_max >= 0.9));
  }
  check = check || (covered && !m.checked_covered);
  if (check && m.exceedance_at != answers) {
    m.run_miss_check(called_opaque, pi1, pi2, sp);
    m.checked_covered = m.checked_covered || covered;
  }
  if (m.exceedance_at >= 0) stop.p_large = m.exceedance_now.p_large;
  stop.p_large_fresh = m.fresh();
  stop.miss_checked = m.exceedance_at >= 0;
  stop.p_missed = m.p_missed;
  stop.answers_since_p_missed_fell = model.field_answers() - m.best_p_missed_at;
  if (auto reason = first_stop(rules_before_scoring(), stop)) {
    stop_reason_ = *reason;
    return std::nullopt;
  }

  const auto refs = reference_cells(model, st, m.covering);

  // --- A catch trial when one is due (BayesOptions::catch_every) ---
  if (b.catch_every > 0 && model.field_answers() % b.catch_every == b.catch_every - 1) {
    const Reliability& r = m.reliability;
    Stimulus s;
    s.task = Task::kScan;
    s.catch_trial = true;
    s.dwell_s = m.opts.scan_dwell_s;
    if ((r.catch_fp_shown + r.catch_fn_shown) % 2 == 0) {
      // The most trusted clear cell: the best reference, or before there is
      // one the test cell of lowest upper bound.
      s.cell = refs.empty() ? most_trusted_test_cell(model, st) : refs.front().second;
    } else {
      // Beyond the edge: three pupil SDs, two beam radii and a cell past the
      // estimated radius, at a new angle each time (the golden angle).
      const double R = model.pupil_radius_mm().mean + 3.0 * model.pupil_radius_mm().sd +
                       2.0 * model.beam_radius_mm() + model.pitch_mm();
      const double angle = 2.39996323 * r.catch_fn_shown;
      s.cell = pixel_from_lens(m.proto, R * glm::dvec2(std::cos(angle), std::sin(angle)));
    }
    return s;
  }

  // --- The covering (bayes_covering.h), while the eye looks healthy ---
  // No cell called opaque and no uniform cataract believed: every point of
  // the reachable disc gets a match of a beam within the smallest opacity's
  // radius (at equal luminance against a partner beam, or failing one at the
  // criterion's level against a reference) before the scored questions
  // resume (measured on the tuning cohort as issue 26 reports: the scored
  // questions alone probed 32-59% of the disc at a clear verdict, 148 of 150
  // scans within 0.5 mm of the centre). The greedy order: the test cell that
  // covers the most uncovered cells, the nearest the centre among equals (so the
  // covering grows outwards from the references, at radii like theirs,
  // where the Stiles-Crawford rho matters least). Before any reference, a
  // scan of the central test cell not yet probed.
  if (want_opacity && covered_share < kMinCoveredShare && n_opaque == 0 && pi2 < 0.5) {
    std::optional<Cell> target;
    if (refs.empty()) {
      double best_r = std::numeric_limits<double>::infinity();
      for (const Cell& t : L.tests) {
        const double r = glm::length(model.xy(t));
        if (!m.covering.probed(t) && r < best_r) best_r = r, target = t;
      }
      if (target) return scan_question(*target, m.opts.scan_dwell_s);
    } else {
      int best_new = 0;
      double best_r = std::numeric_limits<double>::infinity();
      for (const Cell& t : L.tests) {
        if (m.covering.matches(t) >= kMaxCoveringMatches) continue;
        const int k = m.covering.new_cover(t, covered_now);
        const double r = glm::length(model.xy(t));
        if (k > best_new || (k == best_new && k > 0 && r < best_r)) best_new = k, best_r = r, target = t;
      }
      if (target && best_new > 0 && !(refs.size() == 1 && refs.front().second == *target)) {
        m.last_measures = Measures::kField;
        // One scan per six matches until kMinScansForClear, at the covering's
        // current target: spread over the disc as the covering grows.
        if (m.covering.scans() < kMinScansForClear && m.covering.matches() >= 6 * m.covering.scans()) {
          return scan_question(*target, m.opts.scan_dwell_s);
        }
        // A partner for the target: another uncovered test cell at nearly
        // its radius (the Stiles-Crawford term cancels) and more than two
        // criterion radii away (its own disc), asked at equal luminance: one
        // answer then speaks of both beams, 3.0 nats in all against "an
        // opacity at either" (scripts/healthy_clear_bound.py), and clears the
        // one it finds brighter by 3.6, where a criterion-level match
        // against a trusted reference clears its test by 0.69 only: a beam
        // inside an opacity just over the criterion loses every such match
        // and is never covered (tuning cohort of eval-camera's recipe, seed
        // 41: its two single-cell opacities at 0.208 were called clear at
        // the criterion's level, found with partners; healthy eyes there
        // 122 answers against 95, on the phone's screening cohort seed 7 145
        // against 125). Partners across radii (up to half the Weber
        // fraction of rho uncertainty) found a flat central opacity the
        // same-radius pairs cannot see, but cost healthy eyes 173 answers on
        // the phone and 238 under the camera: not kept. Without a partner,
        // the reference.
        if (std::optional<Cell> partner = covering_partner(m.covering, model, covered_now, *target)) {
          return partner_question(model, g, *target, *partner);
        }
        return covering_question(model, g, refs, *target);
      }
    }
  }

  // --- Node weights of the look-ahead (bayes_strategy.h) ---
  // Targets of the maps (the PSF and contrast ones are checked below).
  bool targets_met = !m.opts.screen;
  if (!m.opts.screen) {
    if (want_opacity && e_mis > std::max(1.0, b.target_misclassified_share * stop.e_opaque)) targets_met = false;
    if (want_att && n_opaque > 0 && std::sqrt(sd2_opaque / n_opaque) > t_a) targets_met = false;
  }
  // Search mode: the maps meet their targets but might still leave an
  // opacity unfound; only finding it is worth asking about (measured on the
  // default eye: with the map terms kept, the answers went on refining the
  // nuclear opacity's attenuation, far below its target, and the session took
  // 1,137 answers).
  const bool search_only = targets_met && stop.miss_blocks() && stop.miss_checked;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(g.size());
  double between = 0.0;  // weight of Var(P(not H0))
  for (int n = 0; n < M; ++n) {
    if (!L.inside[n]) continue;
    double wn = 0.0;
    if (want_opacity) {
      wn += 4.0 * sp.dp[n] * sp.dp[n];
      between += L.cells_per_node * 4.0 * sp.p[n] * sp.p[n];
    }
    if (want_att) {
      wn += sp.dea[n] * sp.dea[n] / (t_a * t_a);
      between += L.cells_per_node * std::pow(sp.ea[n] - h0.a_mean, 2) / (t_a * t_a);
    }
    // Where the maps might leave an opacity unfound: resolving a node in
    // such a draw's excursion is worth a coin-flip cell of opacity per unit
    // of its risk (weight per unit of Var(f_n) reduced).
    if (search_only) wn = 0.0;
    if (stop.miss_blocks() && stop.miss_checked) wn += 4.0 * m.exceedance_now.miss_risk[n] / sp.v[n];
    w[n] = L.cells_per_node * wn;
  }
  if (search_only) between = 0.0;
  // Screening: the decision itself is what is uncertain. Var(cataract_present)
  // is weighed as much as the whole map (one unit per cell), or questions
  // that only tell H0 from H1 look worth nothing while every cell's own
  // P(opaque) is small.
  if (m.opts.screen) {
    int inside = 0;
    for (int n = 0; n < M; ++n) inside += L.inside[n];
    between = std::max(between, 4.0 * L.cells_per_node * inside);
  }

  // --- Score the candidates: gain within H1 and between the hypotheses, per
  // second of the person's time ---
  Candidate best;
  for (const Stimulus& s : field_questions(model, g, refs, m.opts.scan_dwell_s)) {
    const BinaryObservation o = model.observation(g, s, true);
    const planner::Prediction pr = g.predict(o);
    const double gain_h1 = planner::acquisition::weighted_variance_reduction(g, pr, o.u, w);
    // Between the models: the expected change of P(not H0) (H1 and H2 as one).
    const UniformLensQuestion q = model.uniform_question(s);
    const double p0 = model.h0().predictive_p_yes(q);
    const double p_rest = (pi1 * pr.p_yes + pi2 * model.h2().predictive_p_yes(q)) / std::max(1e-12, pi1 + pi2);
    const double pi_rest = pi1 + pi2;
    const double dvar = planner::acquisition::hypothesis_variance_reduction(pi_rest, pi0, p_rest, p0);
    const double gain = pi1 * gain_h1 + between * dvar;
    const double py = pi_rest * p_rest + pi0 * p0;
    const double time =
        planner::acquisition::expected_answer_time_s(s.task == Task::kScan, py, s.dwell_s, kResponseTimeS);
    const double score = gain / time;
    if (score > best.score) best = Candidate{s, score, Measures::kField};
  }

  // --- PSF and contrast (prototypes with a programmable near layer) ---
  m.measurement_candidates(st, pi1, pi2, called_opaque, refs, targets_met, best);

  stop.targets_met = targets_met;
  stop.best_score = best.score;
  if (auto reason = first_stop(rules_after_scoring(), stop)) {
    stop_reason_ = *reason;
    return std::nullopt;
  }
  if (best.stimulus.task == Task::kContrast) {
    best.stimulus.n_orientations = m.opts.contrast_orientations;
    Rng rng(m.opts.seed, static_cast<std::uint64_t>(trial_index), RngComponent::kStrategy);
    best.stimulus.orientation = rng.uniform_int(best.stimulus.n_orientations);
  }
  m.last_measures = best.measures;
  if (m.trace) {
    std::fprintf(stderr,
                 "t=%d pmiss=%.3f pi2=%.4f pi1=%.4f logZ1=%.2f logZ0=%.2f pmax=%.3f emis=%.1f eop=%.1f rms=%.3f "
                 "best=%s k=%d cell=(%d,%d) score=%.4f L=%.3f/%.3f\n",
                 model.field_answers(), m.p_missed, pi2, pi1, model.log_evidence_h1(), model.h0().log_evidence(),
                 stop.p_max, e_mis, stop.e_opaque, n_opaque ? std::sqrt(sd2_opaque / n_opaque) : 0.0,
                 task_name(best.stimulus.task), best.stimulus.dot_radius_px, best.stimulus.cell.i,
                 best.stimulus.cell.j, best.score, best.stimulus.luminance_rel, best.stimulus.reference_luminance_rel);
  }
  return best.stimulus;
}

void BayesModel::fill(MapSet& out) const {
  const Impl& m = *impl_;
  const BayesLensModel& model = m.model;
  const double pitch = model.pitch_mm();
  const int stride = model.lattice().stride;
  // Each cell's H1 belief averaged over the length scales by their evidence,
  // then mixed over the hypotheses.
  const std::vector<double> fw = model.field_weights();
  const auto pr = model.hypothesis_probabilities();
  const auto h0 = model.h0().summary();
  const auto h2 = model.h2().summary();
  const Estimate c0 = m.c0_trials > 0 ? m.c0->threshold() : map_assembly::kUnmeasuredContrastReference;
  int opaque = 0;
  glm::dvec2 sum(0.0);
  for (const Cell& c : cells_within_radius(m.proto, model.pupil_radius_mm().mean)) {
    CellMaps cm;
    cm.cell = c;
    cm.xy_mm = model.xy(c);
    const LinearForm form = model.cell_form(c);
    double p1 = 0.0, e1 = 0.0, e1_2 = 0.0;
    for (std::size_t k = 0; k < model.fields().size(); ++k) {
      const auto [f, v0] = model.fields()[k].moments(form);
      const double v = std::max(1e-12, v0);
      const double e = model.link().mean_a(f, v);
      p1 += fw[k] * std_normal_cdf((f - model.f_crit()) / std::sqrt(v));
      e1 += fw[k] * e;
      e1_2 += fw[k] * (model.link().var_a(f, v) + e * e);
    }
    cm.p_opaque = std::clamp(pr.h1 * p1 + pr.h2, 0.0, 1.0);  // (rounding can pass 1)
    const auto [mean, var] = model.mixture(pr, e1, std::max(0.0, e1_2 - e1 * e1), h0, h2);
    cm.attenuation = Estimate{mean, std::sqrt(var)};
    const bool is_opaque = cm.p_opaque >= 0.5;
    if (is_opaque) {
      ++opaque;
      sum += cm.xy_mm;
    }
    // PSF and contrast: measured at the probed cells; a cell takes the nearest
    // measured opaque cell's values when it is itself opaque, the clear lens's otherwise.
    const PsfMeasure* psf = nullptr;
    const ContrastMeasure* con = nullptr;
    if (is_opaque) {
      double bd = std::numeric_limits<double>::infinity();
      for (const auto& [pc, meas] : m.psf) {
        const double d = glm::length(model.xy(pc) - cm.xy_mm);
        if (m.psf_trials.count(pc) && d < bd && d <= 1.5 * pitch * stride) bd = d, psf = meas.get();
      }
      bd = std::numeric_limits<double>::infinity();
      for (const auto& [pc, meas] : m.contrast) {
        const double d = glm::length(model.xy(pc) - cm.xy_mm);
        if (m.contrast_trials.count(pc) && d < bd && d <= 1.5 * pitch * stride) bd = d, con = meas.get();
      }
    }
    Estimate beta = map_assembly::kClearBeta, sigma = map_assembly::kClearSigmaDeg;
    if (is_opaque) {
      beta = psf ? psf->beta() : Estimate{std::clamp(mean, 0.0, 1.0), map_assembly::kBetaFromAttenuationSd};
      sigma = psf ? psf->sigma_deg() : map_assembly::kUnmatchedSigmaDeg;
      if (con) {
        beta = {map_assembly::beta_from_contrast_threshold(c0.mean, con->threshold().mean),
                map_assembly::kBetaFromContrastSd};
      }
    }
    Estimate contrast = c0;
    if (is_opaque) {
      if (con) {
        contrast = con->threshold();
      } else {
        const double ct = map_assembly::contrast_threshold_through_halo(c0.mean, beta.mean);
        contrast = {ct, std::max(c0.sd, ct * map_assembly::kPredictedContrastRelativeSd)};
      }
    }
    if (m.wants(MapKind::kPsf)) {
      cm.psf_beta = beta;
      cm.psf_sigma_deg = sigma;
    }
    if (m.wants(MapKind::kContrast)) cm.contrast_threshold = contrast;
    out.cells.push_back(cm);
  }
  out.summary.opacity_area_mm2 = opaque * pitch * pitch;
  if (opaque > 0) out.summary.opacity_centroid_mm = sum / static_cast<double>(opaque);
  out.summary.cataract_p = p_cataract();
  out.summary.cataract_decision = out.summary.cataract_p >= 0.5;
  // What the verdict rests on (issue 26): how much of the reachable lens was
  // looked at, and against the information bound of this pupil (at its
  // estimated radius, the standard observer's lapse and Weber fraction).
  out.summary.covered_share = m.covering.covered_share(model.node_stats_averaged());
  InformationBoundModel bound;
  bound.criterion = m.opts.opacity_criterion;
  bound.min_opacity_mm2 = m.opts.bayes.min_opacity_mm2;
  out.summary.information_bound_answers = healthy_clear_bound_answers(model.pupil_radius_mm().mean, bound);
  if (std::string(cataract_outcome_for(out.summary.cataract_p)) == "clear") {
    if (*out.summary.covered_share < kMinCoveredShare || m.covering.scans() < kMinScansForClear) {
      // A session cut short (budget, quit) before the covering: P may be low,
      // but no verdict about a place not looked at.
      out.summary.cataract_outcome = "refer";
      out.summary.warnings.push_back("the answers looked at " +
                                     std::to_string(static_cast<int>(100.0 * *out.summary.covered_share)) +
                                     "% of the reachable lens: too little for a \"clear\" verdict; refer");
    } else if (model.field_answers() > 0) {
      out.summary.efficiency = *out.summary.information_bound_answers / model.field_answers();
    }
  }
  if (!out.cells.empty() && opaque * 2 > static_cast<int>(out.cells.size())) {
    out.summary.warnings.push_back(
        "no clear reference region: " + std::to_string(100 * opaque / out.cells.size()) +
        "% of the lens is opaque, so brightness matches fix attenuation only relative to the clearest cells; its "
        "absolute level rests on the scan answers (see the SDs)");
  }
  if (m.exceedance_at >= 0 && m.p_missed > kMaxMissProbability) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f", m.p_missed);
    out.summary.warnings.push_back(std::string("P(an opacity lies where the maps say clear) = ") + buf +
                                   " at the last check: the answers could not rule it out (a region near the "
                                   "criterion, or one whose level rests on the person's own parameters); retest or refer");
  }
  out.reliability = m.reliability;
  {
    const Reliability& r = m.reliability;
    // Automated perimetry's rule of thumb (Humphrey): false positives over
    // 15% or false negatives over 33% make a test unreliable; here once at
    // least five catches of the kind were shown.
    auto rate = [](int failed, int shown) { return shown > 0 ? static_cast<double>(failed) / shown : 0.0; };
    const bool fp = r.catch_fp_shown >= 5 && rate(r.catch_fp_failed, r.catch_fp_shown) > 0.15;
    const bool fn = r.catch_fn_shown >= 5 && rate(r.catch_fn_failed, r.catch_fn_shown) > 0.33;
    if (fp || fn) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "unreliable answers: %d of %d false-positive catches and %d of %d false-negative catches failed "
                    "(perimetry's limits 15%% and 33%%): retest",
                    r.catch_fp_failed, r.catch_fp_shown, r.catch_fn_failed, r.catch_fn_shown);
      out.summary.warnings.push_back(buf);
    }
    // More contradictions of confident predictions than chance allows: a
    // one-sided Poisson test at 1% on the expected count (the sum of the
    // predicted probabilities of contradiction; the answers' outcomes are
    // nearly independent given the belief before each).
    if (r.contradicted >= 3 && r.expected_contradicted > 0.0 &&
        boost::math::cdf(boost::math::complement(boost::math::poisson_distribution<>(r.expected_contradicted),
                                                 static_cast<double>(r.contradicted - 1))) < 0.01) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "the person contradicted %d of %d answers the model was sure of (%.1f expected): their answers, or "
                    "the model of them, are less reliable than the likelihood assumes, so the SDs may be too small",
                    r.contradicted, r.confident, r.expected_contradicted);
      out.summary.warnings.push_back(buf);
    }
  }
  const int wide = static_cast<int>(m.halo_wide.size());
  if (wide > 0) {
    out.summary.warnings.push_back(map_assembly::halo_wider_than_fovea_warning(
        wide, "the PSF width there is not measurable, contrast was measured instead"));
  }
}

}  // namespace catra
