// The model of strategy bayes (bayes_strategy.h): its belief about the lens
// after the answers so far, and the likelihood of each answer. Three
// hypotheses: H0 (haze below the criterion) and H2 (a uniform cataract) as
// exact grids (uniform_lens_hypothesis.h), H1 (opacities) as three latent
// Gaussian fields over a lattice of nodes, one per Matern length scale
// (planner/gaussian_field.h), each with the person's Stiles-Crawford rho and
// fading threshold as two more latent dimensions.
//
// Nothing here chooses questions or decides to stop: the candidate generator
// (bayes_candidates.h), the acquisition functions (planner/acquisition/) and
// the stopping rules (bayes_stopping.h) read this model; bayes_model.cpp
// puts them together.
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include "engine/core/stimulus.h"
#include "engine/optics/prototype.h"
#include "engine/procedures/bayes_eye_offset.h"
#include "engine/procedures/bayes_link.h"
#include "engine/procedures/strategy.h"
#include "engine/procedures/uniform_lens_hypothesis.h"
#include "planner/gaussian_field.h"

namespace catra {

// Population values the likelihood assumes (eye-model.md 6; cohort spreads,
// studies/cohort.cpp). The person's fading threshold theta is inferred (a
// latent dimension of every field and a grid axis of the uniform-lens
// hypotheses): it is what ties a scan answer to an absolute attenuation, and
// a person two SDs from the mean otherwise moves a uniform cataract's level
// by several posterior SDs. Its prior is N(0.3, 0.075^2), 1.5 times the
// cohort's spread (issue 26: with the cohort's own 0.05 a uniform cataract
// seen by a person of threshold 0.42 was declared clear at P = 0.02, the
// model sure of what the answers cannot tell; the evaluation cohorts draw
// people with 1.5 times the spread). The Stiles-Crawford rho likewise: prior
// N(0.06, 0.024^2), whose +-2.5 SD grid of the uniform-lens hypotheses spans
// [0, 0.12], so that a camera (rho = 0) and a person of rho 0.1 can be
// fitted (with the cohort's N(0.05, 0.01^2) a camera ran healthy e1 to the
// 3,200-answer cap, H0's rho pinned at the grid's edge).
// The fading SD and the Weber fraction keep their population values with
// their person-to-person CV of 0.3 folded in (they scale the likelihood's
// noise, not its centre).
struct BayesPopulation {
  static constexpr double kLapse = 0.04;
  static constexpr double kFadingThresholdMean = 0.3;
  static constexpr double kFadingThresholdSd = 0.075;
  static double fading_sd() { return 0.08 * std::sqrt(1.0 + 0.3 * 0.3); }
  static double weber() { return 0.08 * std::sqrt(1.0 + 0.3 * 0.3); }
  static constexpr double kRhoMean = 0.06;
  static constexpr double kRhoSd = 0.024;
};

// The lattice of latent nodes: cells with i and j multiples of `stride`.
struct NodeLattice {
  int stride = 1;
  double cells_per_node = 1.0;
  std::vector<Cell> nodes;
  std::vector<glm::dvec2> xy_mm;
  std::vector<bool> inside;  // centre inside the estimated pupil
  // Inside and within one node of a test cell's reach: where the miss rule
  // looks. The rim beyond (the pupil's 2-SD band) is never probed by a beam
  // wholly inside the pupil; its cells keep the prior's SD in the maps.
  std::vector<bool> reachable;
  std::map<Cell, int> index;
  std::vector<std::vector<int>> neighbours;  // 4-neighbours on the lattice
  // Cells a beam may probe: node-aligned, the footprint inside the pupil
  // with a two-SD margin.
  std::vector<Cell> tests;
  int size() const { return static_cast<int>(nodes.size()); }
};

// Posterior probabilities of H0, H1, H2.
struct HypothesisProbabilities {
  double h0 = 0.0, h1 = 0.0, h2 = 0.0;
};

// Per-node statistics of a field: latent mean m and variance v, E[a],
// dE[a]/dm, Var(a), P(a >= criterion) and its derivative in m.
struct NodeStats {
  std::vector<double> m, v, ea, dea, va, p, dp;
};

class BayesLensModel {
 public:
  BayesLensModel(const Prototype& prototype, const SessionOptions& options, Estimate pupil_radius_mm);

  // Takes one scan or brightness answer (every field and both grids);
  // returns P(yes) as predicted before it, mixed over the hypotheses and
  // the length scales.
  double tell(const Stimulus& stimulus, bool yes);
  // The per-axis SD of the eye's offset (mm) at the answers told and scored
  // from now on (bayes_eye_offset.h). Above a quarter of the node spacing a
  // one-pixel answer keeps its cell's likelihood with the spread of its
  // argument over where the beam may have landed added to its noise
  // (position_noise), and a wide dot's footprint is blurred by it. Blurring
  // the one-pixel footprint too (the answer about a weighted mean of the
  // nearby cells, statistically linearised) was measured on the tuning
  // drift sweep (seed 4): no better in Dice (0.82-0.87 against 0.79-0.87),
  // worse in attenuation error at drift 0.1 (0.129 against 0.081), and the
  // planner four times slower (p95 180 ms on e7).
  //
  // The offset also carries beams near the rim into the iris: each answer's
  // chance of a beam clipped enough to decide it (EyeOffsetFilter's share of
  // offsets that land it beyond clip_landing_mm) enters its likelihood as a
  // forced answer (a clipped scan beam "faded", a clipped test beam
  // "reference brighter"), so a faded rim beam is not read as an opacity
  // while a clear one still counts in full.
  //
  // The eye at the next stimulus: re-centred, or wandered since the last
  // re-centring so that its per-axis variance before any answer reweighed
  // it is `offset_variance_mm2` (EyeOffsetModel::offset_sd_mm squared: the
  // walk averaged over the drift's and the threshold's posterior, each
  // capped by its own threshold), never beyond `bound_mm`.
  void advance_eye(bool recentred, double offset_variance_mm2, double bound_mm);
  int field_answers() const { return field_answers_; }

  // The likelihood of a scan or brightness answer under field g (outcome
  // `yes`), and its geometry for the uniform-lens hypotheses.
  planner::BinaryObservation observation(const planner::GaussianField& g, const Stimulus& s, bool yes) const;
  // For a one-pixel brightness match: the answer's log likelihood ratio for
  // each of its two beams alone, ln P(answer | beam clear) - ln P(answer |
  // beam at the criterion), the other beam, rho and the known terms at
  // their moments under the first field (the covering's own evidence,
  // bayes_covering.h). A role counts (`*_counts`) when the two answers'
  // ratios for it differ by at least kOwnEvidenceSwingNats: a
  // criterion-level match can clear its test but says next to nothing of its
  // reference (ratios -0.01 and +0.01), a match at equal luminance speaks of
  // both. Nothing counts for any other question.
  static constexpr double kOwnEvidenceSwingNats = 1.0;
  struct OwnEvidence {
    double test_nats = 0.0, reference_nats = 0.0;
    bool test_counts = false, reference_counts = false;
  };
  OwnEvidence own_match_evidence(const Stimulus& s, bool yes) const;
  UniformLensQuestion uniform_question(const Stimulus& s) const;

  HypothesisProbabilities hypothesis_probabilities() const;
  // The length scales' posterior weights under an even prior (their
  // evidence ratio), and H1's evidence (their average).
  std::vector<double> field_weights() const;
  double log_evidence_h1() const;
  // Mean and variance of a cell's attenuation mixed over H0, H1 (its
  // length-scale average e1, v1) and H2 (law of total variance).
  std::pair<double, double> mixture(const HypothesisProbabilities& pr, double e1, double v1,
                                    const UniformLensHypothesis::Summary& u0,
                                    const UniformLensHypothesis::Summary& u2) const;
  NodeStats node_stats(const planner::GaussianField& g) const;
  // Averaged over the length scales by their weights (Bayesian model
  // averaging; mixture moments for ea and va): what the maps and the
  // stopping rules read.
  NodeStats node_stats_averaged() const;
  // A cell's latent value as a bilinear form over the nodes.
  planner::LinearForm cell_form(Cell c) const;

  const NodeLattice& lattice() const { return lattice_; }
  const std::vector<planner::GaussianField>& fields() const { return fields_; }
  const UniformLensHypothesis& h0() const { return *h0_; }
  const UniformLensHypothesis& h2() const { return *h2_; }
  const BayesLink& link() const { return link_; }
  double opacity_criterion() const { return opacity_criterion_; }
  double f_crit() const { return f_crit_; }  // the criterion on the latent scale
  const Prototype& prototype() const { return proto_; }
  Estimate pupil_radius_mm() const { return pupil_; }
  double pitch_mm() const { return pitch_mm_; }
  double beam_radius_mm() const { return beam_mm_; }
  glm::dvec2 xy(Cell c) const;

 private:
  // The nodes a test beam's answer is about, with weights summing to 1: a
  // dot of radius `radius_mm` (uniform over the nodes it covers), its edge
  // blurred by the eye's offset (Gaussian shoulders of SD blur_sd_mm).
  std::vector<std::pair<int, double>> footprint_weights(glm::dvec2 centre, double radius_mm, double blur_sd_mm) const;
  // The footprint-mean share A = sum_n w_n (1 - a(f_n)) under field g,
  // statistically linearised (bayes_lens_model.cpp).
  planner::LinearForm share_form(const planner::GaussianField& g, const std::vector<std::pair<int, double>>& weights,
                                 double& residual_var) const;
  // The variance of the likelihood's argument eta over where a one-pixel
  // beam at s.cell may have landed (the eye's offset; the nodes' expected
  // shares under g): added to the answer's noise, so that an answer next to
  // an edge the eye may have crossed counts for less.
  double position_noise(const planner::GaussianField& g, const Stimulus& s,
                        const std::function<double(double)>& eta_of_share) const;
  // The share of stimulus s's test beam inside the pupil, at its cell.
  double test_phi(const Stimulus& s) const;
  // The weights of the test beam of stimulus s.
  std::vector<std::pair<int, double>> test_weights(const Stimulus& s) const;
  bool blurred() const { return offset_sd_mm_ > 0.25 * lattice_.stride * pitch_mm_; }
  // The forced answers of stimulus s under the offset's belief: P(only the
  // test clipped), P(only the reference clipped) (a scan: the second 0).
  std::pair<double, double> clip_shares(const Stimulus& s) const;
  // The beams of s as the offset filter sees them.
  EyeOffsetFilter::Beam clip_beam(Cell c, double beam_radius_mm, bool scan) const;
  // How much a clip takes before it decides an answer: a scan, at the
  // population's fading threshold; a brightness match, two Weber fractions.
  static double scan_clip_loss() { return BayesPopulation::kFadingThresholdMean; }
  static double match_clip_loss() { return 1.0 - std::exp(-2.0 * BayesPopulation::weber()); }

  Prototype proto_;
  Estimate pupil_;
  double pitch_mm_ = 0.0, beam_mm_ = 0.0;
  double opacity_criterion_ = 0.2;
  BayesLink link_;
  planner::Update update_method_ = planner::Update::kQuadrature;
  double f_crit_ = 0.0;
  NodeLattice lattice_;
  int rho_index_ = 0;
  int theta_index_ = 0;  // the person's fading threshold
  std::vector<planner::GaussianField> fields_;
  std::optional<UniformLensHypothesis> h0_, h2_;
  int field_answers_ = 0;
  double offset_sd_mm_ = 0.0;
  EyeOffsetFilter eye_;
  double eye_variance_mm2_ = 0.0;  // the marginal variance the belief has taken on
  // Where a one-pixel beam at a cell may have landed under the current
  // offset SD (node weights): every candidate question reads them several
  // times per plan.
  const std::vector<std::pair<int, double>>& blur_at(Cell c) const;
  mutable std::map<Cell, std::vector<std::pair<int, double>>> blur_cache_;
  // Landing distances beyond which a beam is clipped (clip_landing_mm), per
  // (cell, beam radius, scan or match): fixed for the session.
  mutable std::map<std::tuple<Cell, double, bool>, double> landing_cache_;
  // clip_shares of the current belief, per (test cell, its beam radius,
  // scan, reference cell): a plan scores many luminances of one pair.
  mutable std::map<std::tuple<Cell, double, bool, Cell>, std::pair<double, double>> clip_cache_;
};

}  // namespace catra
