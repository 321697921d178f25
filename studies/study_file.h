// A study file (TOML): the cohort, the strategies and prototypes, the
// budgets at which each session is scored, the repetitions, an optional
// stability sweep, and the analyses to run (issue 3, "Study files").
//
//   name = "speed-accuracy"
//   description = "..."
//   seed = 1
//   strategies = ["paper"]
//   prototypes = ["phone"]           # built-in names or prototype files
//   repetitions = 1
//   analyses = ["speed_accuracy"]    # speed_accuracy repeatability screening stability paper_replication
//   [budgets]                        # checkpoints; a session stops at the largest
//   responses = [50, 100, 200]       # answers so far
//   minutes = [1, 2, 5]              # simulated session time
//   run_to_end = true                # or let every session finish its method (default true)
//   [cohort] ...                     # studies/cohort.h
//   [stability]
//   parameter = "lapse_rate"         # lapse_rate drift_mm_per_sqrt_min pupil_radius_mm density
//                                    # halo_width_deg stiles_crawford_rho
//   values = [0.0, 0.05, 0.1]
//   [session]                        # options of every session
//   scan_points = 0
//   screen = false
//   opacity_criterion = 0.2
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/base/error.h"
#include "engine/procedures/strategy.h"
#include "studies/cohort.h"

namespace catra {

enum class Analysis { kSpeedAccuracy, kRepeatability, kScreening, kStability, kPaperReplication };
const char* analysis_name(Analysis a);

struct StabilitySweep {
  std::string parameter;
  std::vector<double> values;
};

struct StudySpec {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  CohortSpec cohort;
  std::vector<std::string> strategies;
  std::vector<std::string> prototypes;
  // Who answers: "simulated" (the standard observer and its variants,
  // observers/standard_observer.h) or "camera" (observers/camera_observer.h,
  // the paper's section 5.1).
  std::string observer = "simulated";
  int repetitions = 1;
  std::vector<int> budget_responses;
  std::vector<double> budget_minutes;
  bool run_to_end = true;
  std::set<Analysis> analyses;
  std::optional<StabilitySweep> sweep;
  SessionOptions session;  // strategy and seed are set per job
  std::string source_text;
};

Result<StudySpec> load_study_file(const std::string& path);
Result<StudySpec> parse_study_toml(const std::string& text, const std::string& label);

// Applies a sweep value to an eye ("density" is applied when drawing the cohort).
Status apply_sweep(const std::string& parameter, double value, Eye& eye);

}  // namespace catra
