// A set of maps over the lens: what a strategy estimates and what `catra truth`
// computes, in the shape of maps.json (session-output.md). A map that was not
// measured is absent from every cell (std::nullopt), never zero.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "engine/core/stimulus.h"

namespace catra {

struct Estimate {
  double mean = 0.0;
  double sd = 0.0;
};

struct CellMaps {
  Cell cell;
  glm::dvec2 xy_mm{0.0, 0.0};  // nominal centre (i, j) * pitch
  double p_opaque = 0.0;
  std::optional<Estimate> attenuation;
  std::optional<Estimate> psf_beta;
  std::optional<Estimate> psf_sigma_deg;
  std::optional<Estimate> contrast_threshold;
};

struct MapSummary {
  double opacity_area_mm2 = 0.0;
  std::optional<glm::dvec2> opacity_centroid_mm;  // absent when no cell is opaque
  double cataract_p = 0.0;
  bool cataract_decision = false;  // p >= 0.5
  // The screening verdict (session-output.md, docs): "present" (p >= 0.95),
  // "clear" (p <= 0.05) or "refer" (the answers could not tell at 95%: the
  // person should see a clinician). Empty for truth maps.
  std::string cataract_outcome;
  // Strategy bayes (issue 26): the share of the reachable lens covered by
  // probed beams whose answers say clear (bayes_covering.h), the least number
  // of answers any design needs to clear this pupil (information_bound.h, at
  // the estimated radius), and, for a "clear" verdict, efficiency = that
  // bound / the scan and brightness answers given. Absent elsewhere.
  std::optional<double> covered_share;
  std::optional<double> information_bound_answers;
  std::optional<double> efficiency;
  std::vector<std::string> warnings;
};

// The person's reliability as the answers show it (strategy bayes; absent
// for the other strategies and for truth maps). Automated perimetry checks
// a person with catch trials (Humphrey's false positives and negatives);
// here every answer the model predicted with 95% or more, from the answers
// before it, is such a check: "contradicted" when it came out the other way.
// A rate well above the expected one (the sum of the predicted
// probabilities of contradiction) says the person's answers, or the model of
// them, are less reliable than the likelihood assumes.
struct Reliability {
  int confident = 0;               // answers predicted at >= 95% either way
  int contradicted = 0;            // of those, answered the other way
  double expected_contradicted = 0.0;
  int scan_confident_clear = 0;    // scans predicted "clear" at >= 95%
  int scan_false_faded = 0;        // ... answered "faded" (a false positive)
  int scan_confident_faded = 0;    // scans predicted "faded" at >= 95%
  int scan_false_clear = 0;        // ... answered "clear" (a false negative)
  // Explicit catch trials (BayesOptions::catch_every; Stimulus::catch_trial).
  int catch_fp_shown = 0;   // scans at a cell believed clear
  int catch_fp_failed = 0;  // ... answered "faded"
  int catch_fn_shown = 0;   // scans beyond the pupil's edge
  int catch_fn_failed = 0;  // ... answered "clear"
};

struct PlannerTiming {
  double mean_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
};

struct MapSet {
  std::string prototype;
  std::string strategy;
  std::uint64_t seed = 0;
  std::string eye;
  // Who was measured, as the session log keeps it ("" none; "hmac-sha256:HEX"
  // or "id:TEXT": session_log.h). Repeatability groups sessions by it.
  std::string subject;
  double opacity_criterion = 0.2;
  Estimate pupil_radius_mm;
  double pitch_mm = 0.0;
  double beam_radius_mm = 0.0;
  std::vector<CellMaps> cells;
  MapSummary summary;
  // Responses by task name ("pupil", "scan", ...) and in total; absent for truth.
  std::optional<std::map<std::string, int>> responses;
  int realignments = 0;
  double duration_s = 0.0;
  std::optional<PlannerTiming> planner_ms;
  std::optional<Reliability> reliability;
  // Why the session ended: the strategy's own stopping rule ("targets met",
  // "no opacity at 95%", ...), or the budget ("max-responses",
  // "max-minutes"). Empty for truth maps.
  std::string stop_reason;
};

// Whether two map sets are on one lattice, so that cell (i, j) is the same
// place on the lens in both: the same pitch, to rounding (cell (i, j) is
// centred on (i, j) x pitch from the optical axis, docs/maps-json.md).
// Comparing maps cell by cell needs it.
inline bool same_lattice(const MapSet& a, const MapSet& b) {
  return std::abs(a.pitch_mm - b.pitch_mm) <= 1e-9 * std::max({1.0, a.pitch_mm, b.pitch_mm});
}

// The screening verdict of a P(cataract_present) (MapSummary::cataract_outcome).
inline const char* cataract_outcome_for(double p) {
  return p >= 0.95 ? "present" : (p <= 0.05 ? "clear" : "refer");
}

// Mean estimated attenuation over the cells estimated opaque (p_opaque >=
// 0.5); absent when none is. The "mean attenuation in the opacity" of
// summaries and studies.
inline std::optional<double> mean_attenuation_in_opacity(const MapSet& m) {
  double sum = 0.0;
  int n = 0;
  for (const CellMaps& c : m.cells) {
    if (c.p_opaque >= 0.5 && c.attenuation) {
      sum += c.attenuation->mean;
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

}  // namespace catra
