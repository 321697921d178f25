// QUEST+ behind the measurement interfaces (strategy `quest`): every per-cell
// measurement is a grid posterior over the task model of eye-model.md
// section 6, the next stimulus the one of least expected entropy (Watson
// 2017), the person's lapse rate marginalised (Prins 2013). Each stops at a
// target SD or a response budget.
//
// The stimulus grids are the levels the display can show (the transfer
// curve's codes), so what was really shown is always on the grid.
#include <algorithm>
#include <cmath>
#include <memory>

#include "engine/base/error.h"
#include "engine/optics/transfer_curve.h"
#include "engine/procedures/measurement_method.h"
#include "engine/procedures/quest_method.h"
#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

namespace catra {

namespace {

std::vector<double> range(double lo, double hi, double step) {
  std::vector<double> v;
  for (int k = 0;; ++k) {
    const double x = lo + k * step;
    if (x > hi + 1e-9 * std::abs(step)) break;
    v.push_back(x);
  }
  return v;
}

// A posterior built once per kind of measurement and copied for each cell:
// the likelihood table does not depend on the cell. It keeps its function so
// that it learns from a stimulus the display could only show off the grid
// (the pupil ring at an achievable lattice radius, a PSF model pattern's
// moments after quantisation: display/layout/stimulus_layout.h).
planner::GridPosterior build(const std::string& function, planner::GridSpec spec) {
  auto f = planner::make_psychometric(function);
  CATRA_CHECK(f.ok(), "built-in psychometric function");
  std::shared_ptr<const planner::PsychometricFunction> shared = std::move(f).value();
  auto p = planner::GridPosterior::create(std::move(shared), std::move(spec));
  CATRA_CHECK(p.ok(), p.ok() ? "" : p.error().message);
  return std::move(p).value();
}

double value_of(const planner::GridPosterior& p, const char* name, double (planner::GridPosterior::*stat)(std::size_t) const) {
  return (p.*stat)(*p.parameter_index(name));
}

constexpr double kLapses[] = {0.0, 0.02, 0.05};

class QuestPupil final : public PupilMeasure {
 public:
  explicit QuestPupil(const planner::GridPosterior& prior) : post_(prior) {}
  double ring_radius_mm() const override { return post_.next().stimulus[0]; }
  void tell(double shown, bool seen) override {
    const Status s = post_.update({shown}, seen ? 1 : 0);
    CATRA_CHECK(s.ok(), s.ok() ? "" : s.error().message);
  }
  bool done() const override { return post_.responses() >= 40 || (post_.responses() >= 8 && radius_mm().sd <= 0.04); }
  Estimate radius_mm() const override {
    return {value_of(post_, "mean", &planner::GridPosterior::mean), value_of(post_, "mean", &planner::GridPosterior::sd)};
  }

 private:
  planner::GridPosterior post_;
};

class QuestMatch final : public MatchMeasure {
 public:
  explicit QuestMatch(const planner::GridPosterior& prior) : post_(prior) {}
  double log_ratio() const override { return post_.next().stimulus[0]; }
  void tell(double shown, bool test_brighter) override {
    // Outcome 0 (p(first), rising with x): the reference looks brighter.
    const Status s = post_.update({shown}, test_brighter ? 1 : 0);
    CATRA_CHECK(s.ok(), s.ok() ? "" : s.error().message);
  }
  bool done() const override {
    return post_.responses() >= 30 || (post_.responses() >= 5 && match_log_ratio().sd <= 0.05);
  }
  Estimate match_log_ratio() const override {
    return {value_of(post_, "mean", &planner::GridPosterior::mean), value_of(post_, "mean", &planner::GridPosterior::sd)};
  }

 private:
  planner::GridPosterior post_;
};

class QuestPsf final : public PsfMeasure {
 public:
  QuestPsf(const planner::GridPosterior& beta, const planner::GridPosterior& log_sigma) : beta_(beta), log_sigma_(log_sigma) {}
  double model_beta() const override { return beta_.next().stimulus[0]; }
  double model_sigma_deg() const override { return std::exp(log_sigma_.next().stimulus[0]); }
  void tell(double shown_beta, double shown_sigma, bool stronger, bool wider) override {
    // Outcome 0 (rising with the model's value): the model looks stronger / wider.
    const Status a = beta_.update({shown_beta}, stronger ? 0 : 1);
    const Status b = log_sigma_.update({std::log(shown_sigma)}, wider ? 0 : 1);
    CATRA_CHECK(a.ok() && b.ok(), a.ok() ? (b.ok() ? "" : b.error().message) : a.error().message);
  }
  bool done() const override {
    return beta_.responses() >= 40 ||
           (beta_.responses() >= 6 && beta().sd <= 0.03 && value_of(log_sigma_, "mean", &planner::GridPosterior::sd) <= 0.12);
  }
  Estimate beta() const override {
    return {value_of(beta_, "mean", &planner::GridPosterior::mean), value_of(beta_, "mean", &planner::GridPosterior::sd)};
  }
  Estimate sigma_deg() const override {
    const double s = std::exp(value_of(log_sigma_, "mean", &planner::GridPosterior::mean));
    return {s, s * value_of(log_sigma_, "mean", &planner::GridPosterior::sd)};
  }

 private:
  planner::GridPosterior beta_;
  planner::GridPosterior log_sigma_;
};

class QuestContrast final : public ContrastMeasure {
 public:
  explicit QuestContrast(const planner::GridPosterior& prior) : post_(prior) {}
  double contrast() const override { return post_.next().stimulus[0]; }
  void tell(double shown, bool correct) override {
    const Status s = post_.update({shown}, correct ? 0 : 1);
    CATRA_CHECK(s.ok(), s.ok() ? "" : s.error().message);
  }
  bool done() const override {
    const Estimate t = threshold();
    return post_.responses() >= 40 || (post_.responses() >= 8 && t.sd <= 0.15 * t.mean);
  }
  Estimate threshold() const override {
    return {value_of(post_, "threshold", &planner::GridPosterior::mean), value_of(post_, "threshold", &planner::GridPosterior::sd)};
  }

 private:
  planner::GridPosterior post_;
};

}  // namespace

struct QuestMethod::Grids {
  planner::GridPosterior pupil, match, psf_beta, psf_log_sigma;
  std::map<int, planner::GridPosterior> contrast;  // by number of orientations
};

QuestMethod::QuestMethod(const Prototype& prototype) : curve_(prototype) {}
QuestMethod::~QuestMethod() = default;

const QuestMethod::Grids& QuestMethod::grids() const {
  if (grids_) return *grids_;
  // Pupil: P(not seen) = d + (1 - 2d) Phi((r - R) / sd) (eye-model.md 6, pupil).
  planner::GridSpec pupil;
  pupil.parameters = {{"mean", range(0.5, 4.6, 0.025)}, {"sd", {0.05, 0.1, 0.2}}, {"lapse_rate", {kLapses[0], kLapses[1], kLapses[2]}}};
  pupil.stimuli = {{"intensity", range(0.3, 5.0, 0.05)}};
  pupil.outcomes = {"not_seen", "seen"};
  pupil.marginalise = {"lapse_rate"};
  // Brightness: P(reference brighter) = d + (1 - 2d) Phi((x - m) / w), x = ln(L_ref / L_test),
  // m the match point (eye-model.md 6: ln(B_i / B_j) / weber_fraction). The
  // stimuli are the ratios the layer can show: one dot at full white, the
  // other at every second code.
  std::vector<double> ratios;
  for (int c = curve_.max_code(); c >= 0; c -= 2) {
    const double x = std::log(curve_.luminance_rel(c));
    if (x < -3.5) break;
    ratios.push_back(x);
    if (c != curve_.max_code()) ratios.push_back(-x);
  }
  std::sort(ratios.begin(), ratios.end());
  planner::GridSpec match;
  match.parameters = {{"mean", range(-3.5, 0.7, 0.035)}, {"sd", {0.05, 0.08, 0.12}}, {"lapse_rate", {kLapses[0], kLapses[1], kLapses[2]}}};
  match.stimuli = {{"intensity", ratios}};
  match.outcomes = {"reference_brighter", "test_brighter"};
  match.marginalise = {"lapse_rate"};
  // PSF: P(stronger) = Phi((beta' - beta) / sd); P(wider) on ln sigma.
  planner::GridSpec beta;
  beta.parameters = {{"mean", range(0.0, 1.0, 0.01)}, {"sd", {0.03, 0.05, 0.08}}, {"lapse_rate", {kLapses[0], kLapses[1], kLapses[2]}}};
  beta.stimuli = {{"intensity", range(0.0, 1.0, 0.02)}};
  beta.outcomes = {"stronger", "weaker"};
  beta.marginalise = {"lapse_rate"};
  planner::GridSpec sigma;
  sigma.parameters = {{"mean", range(std::log(0.1), std::log(10.0), (std::log(10.0) - std::log(0.1)) / 80)},
                      {"sd", {0.1, 0.15, 0.25}}, {"lapse_rate", {kLapses[0], kLapses[1], kLapses[2]}}};
  sigma.stimuli = {{"intensity", range(std::log(0.1), std::log(10.0), (std::log(10.0) - std::log(0.1)) / 40)}};
  sigma.outcomes = {"wider", "narrower"};
  sigma.marginalise = {"lapse_rate"};
  grids_ = std::unique_ptr<Grids>(new Grids{build("normal_cdf", pupil), build("normal_cdf", match),
                                            build("normal_cdf", beta), build("normal_cdf", sigma), {}});
  return *grids_;
}

const planner::GridPosterior& QuestMethod::contrast_grid(int n) const {
  grids();
  auto it = grids_->contrast.find(n);
  if (it != grids_->contrast.end()) return it->second;
  // Contrast: P(correct) = 1/n + (1 - lambda)(1 - 1/n)(1 - exp(-(C / T)^b)), T the
  // display contrast threshold C0 / (1 - beta): the linear Weibull with guess
  // rate 1/n and lapse d = lambda (1 - 1/n). Stimuli: the contrasts the near
  // layer can show (a dark C on white).
  std::vector<double> thresholds;
  for (int k = 0; k < 50; ++k) thresholds.push_back(0.004 * std::pow(250.0, k / 49.0));
  std::vector<double> contrasts;
  for (int c = curve_.max_code() - 1; c >= 0; --c) contrasts.push_back(1.0 - curve_.luminance_rel(c));
  const double g = 1.0 / n;
  planner::GridSpec spec;
  spec.parameters = {{"threshold", thresholds}, {"slope", {2.0, 3.5, 5.0}}, {"lower_asymptote", {g}},
                     {"lapse_rate", {kLapses[0] * (1 - g), kLapses[1] * (1 - g), kLapses[2] * (1 - g)}}};
  spec.stimuli = {{"intensity", contrasts}};
  spec.outcomes = {"correct", "incorrect"};
  spec.marginalise = {"lapse_rate"};
  return grids_->contrast.emplace(n, build("weibull", spec)).first->second;
}

std::unique_ptr<PupilMeasure> QuestMethod::pupil() const { return std::make_unique<QuestPupil>(grids().pupil); }
std::unique_ptr<MatchMeasure> QuestMethod::brightness(double, double) const {
  return std::make_unique<QuestMatch>(grids().match);
}
std::unique_ptr<PsfMeasure> QuestMethod::psf(double) const {
  return std::make_unique<QuestPsf>(grids().psf_beta, grids().psf_log_sigma);
}
std::unique_ptr<ContrastMeasure> QuestMethod::contrast(int orientations) const {
  return std::make_unique<QuestContrast>(contrast_grid(orientations));
}

}  // namespace catra
