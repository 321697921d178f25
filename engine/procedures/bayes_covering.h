// Strategy bayes's record of where it has looked (issue 26, "no verdict
// about an unprobed place").
//
// A verdict of "clear" used to rest on the prior's smoothness: a cell never
// probed could be believed clear by correlation with its neighbours, and
// could even serve as the clear reference of brightness matches (e4-psc under
// the camera observer was cleared with its opaque centre, cell (0,0), the
// reference of 40 trials and never probed itself). This records the beams
// the answers were about and says:
//
//  - which cells may serve as a reference: a cell probed itself (a scan or a
//    brightness match at it) whose node the posterior believes clear
//    (P(a >= criterion | H1) <= kReferenceBelief);
//  - the covering: a point of the reachable disc is covered when it lies
//    within the criterion radius r = sqrt(min_opacity_mm2 / pi) (0.178 mm for
//    0.1 mm^2) of the centre of a beam that took part in a brightness match
//    (test or reference), whose node the posterior believes clear and whose
//    own answers do not favour an opacity (kOwnEvidenceNats). An
//    opacity of min_opacity_mm2 at the criterion anywhere in reach then
//    overlaps such a beam, which a criterion-level match would have seen. A
//    scan does not count: at the criterion it fades with P of about 0.1
//    (delta 0.2 against a fading threshold of 0.3), so it cannot say a place
//    is clear of a criterion-level opacity. `covered_share` is the share of
//    the reachable disc's cells that are covered; a clear verdict needs
//    kMinCoveredShare (bayes_stopping.h).
//
// The reachable disc: the cells inside the estimated pupil within r of a
// test cell (a beam wholly inside the pupil with its two-SD margin), sampled
// at the prototype's own cells: the places a covering can reach at all.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "engine/core/stimulus.h"
#include "engine/procedures/bayes_lens_model.h"

namespace catra {

// A probed node counts as clear for the covering when the posterior puts
// P(a >= criterion | H1) at most this (the length scales averaged by
// evidence), and may serve as a reference at most kReferenceBelief (the
// references are then ranked by their upper bound of attenuation,
// bayes_candidates.h; measured: at 0.05 a person who answers at random 40%
// of the time left no probed cell that clear for hundreds of answers, and
// with no reference no match could be asked).
inline constexpr double kClearBelief = 0.02;
inline constexpr double kReferenceBelief = 0.2;
// A beam that one-pixel matches spoke of (as test, or as the reference of a
// match at equal luminance: BayesLensModel::OwnEvidence) covers only while
// its own answers do not favour an opacity at the criterion over a clear
// beam: the log likelihood ratio of those answers, ln P(answers | a = 0) -
// ln P(answers | a = criterion) with the rest of each match at its
// posterior mean, at least this (nats). Without it an opacity just over the criterion
// (0.275 against 0.2) was cleared after one answer each way at its beam: the
// smooth field's clear neighbours outvoted the beam's own evidence (tuning
// cohort, issue 26).
inline constexpr double kOwnEvidenceNats = 0.0;
// A covering match is asked again at a cell whose answers do not yet say
// clear, up to this many times; then the scored questions decide.
inline constexpr int kMaxCoveringMatches = 4;

class Covering {
 public:
  Covering(const BayesLensModel& model, double min_opacity_mm2);

  // One scan or brightness answer told to the model (catch trials too: a
  // catch at a clear cell is a probe of it). `own`: for a one-pixel match,
  // the answer's log likelihood ratios for its two beams, clear against the
  // criterion (BayesModel computes them before the update).
  void tell(const Stimulus& s, const BayesLensModel::OwnEvidence& own = {});

  // Whether the answers were ever about cell c's beam (a one-pixel scan or
  // match with c as test or reference).
  bool probed(Cell c) const { return probes_.count(c) > 0; }
  // One-pixel scans and brightness matches told, in all.
  int scans() const { return scans_; }
  int matches() const { return matches_; }
  // The brightness matches cell c took part in (test or reference).
  int matches(Cell c) const {
    auto it = probes_.find(c);
    return it == probes_.end() ? 0 : it->second.matches;
  }
  // Probed, and believed clear under `averaged` (node stats over H1) to
  // `belief` (kClearBelief: the covering's reading).
  bool probed_clear(Cell c, const NodeStats& averaged, double belief = kClearBelief) const;

  // Per sample cell: covered or not under `averaged`.
  std::vector<bool> covered(const NodeStats& averaged) const;
  // The share of the reachable disc's cells that `covered` marks.
  double share(const std::vector<bool>& covered) const;
  double covered_share(const NodeStats& averaged) const { return share(covered(averaged)); }
  // How many uncovered sample cells a clear match at test cell t would cover.
  int new_cover(Cell t, const std::vector<bool>& covered) const;

  double radius_mm() const { return radius_mm_; }
  const std::vector<Cell>& samples() const { return samples_; }

 private:
  struct Probe {
    int scans = 0, matches = 0;
    int judged = 0;         // one-pixel matches that spoke of this beam (OwnEvidence's *_counts)
    double own_nats = 0.0;  // their summed log likelihood ratio, clear : criterion
  };
  // The sample cells within radius_mm_ of cell c's centre.
  const std::vector<int>& near(Cell c) const;

  const BayesLensModel* model_;
  double radius_mm_ = 0.0;
  std::vector<Cell> samples_;
  std::map<Cell, int> sample_index_;
  std::map<Cell, Probe> probes_;
  int scans_ = 0, matches_ = 0;
  mutable std::map<Cell, std::vector<int>> near_;
};

}  // namespace catra
