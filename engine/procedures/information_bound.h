// A lower bound on the answers any design of questions needs to clear a
// healthy eye (docs/evaluation.md, "A bound on clearing a healthy eye";
// scripts/healthy_clear_bound.py is the same argument in Python and the two
// are checked against each other in tests/engine/procedures/
// information_bound_test.cpp).
//
// Pack the probed disc (radius R - 0.2 mm: the beams keep two pupil SDs and
// their own radius from the edge) with N = 0.9069 pi (R - 0.2)^2 / A disjoint
// discs of the smallest opacity A the verdict protects (hexagonal packing).
// A "clear" verdict at 95% against a prior q of an opacity needs, per disc,
// ln(1 / (0.05/0.95 (1 - q) / q)) nats of evidence on average (Jensen), and
// one brightness match carries at most 2 KL*(1) over all discs, KL*(1) the
// best-level Kullback-Leibler evidence of one beam wholly inside an opacity
// at the criterion. So answers >= N ln(...) / (2 KL*(1)).
#pragma once

namespace catra {

struct InformationBoundModel {
  double lapse = 0.02;   // the standard observer's (eye-model.md 6)
  double weber = 0.08;
  double criterion = 0.2;
  double prior = 0.5;    // P(an opacity somewhere) before any answer
  double min_opacity_mm2 = 0.1;
};

// KL*(s): the best-level evidence (nats) of one brightness match against an
// opacity at the criterion over a share s of the test beam's light (the
// level searched on a grid of 0.002 Weber fractions over +-4, as the script).
double brightness_match_evidence(double share, const InformationBoundModel& m);

// The least number of answers that can clear a healthy pupil of radius
// `pupil_radius_mm` (0 for a pupil of 0.2 mm or less).
double healthy_clear_bound_answers(double pupil_radius_mm, const InformationBoundModel& m = {});

}  // namespace catra
