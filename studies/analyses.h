// The analyses of a study (issue 3, "Analyses"), from its job records: tidy
// CSV (one row per session and checkpoint, and per analysis cell), a JSON
// summary, and charts (PNG and SVG through gnuplot).
//
//   sessions.csv                    every job at every checkpoint
//   speed_accuracy.csv + charts     map error against responses and minutes, median and IQR across the cohort
//   repeatability.csv + chart       Bland-Altman, coefficient of repeatability, ICC per measure
//   screening.csv + charts          sensitivity, specificity, ROC of cataract_present against session length
//   stability.csv + charts          error and can't-answer rate across a swept parameter
//   paper_replication.csv           the simulated counterparts of the paper's section 5 figures
//   summary.json                    the headline figures of each analysis
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/base/error.h"
#include "studies/study_file.h"
#include "studies/study_runner.h"

namespace catra {

// Writes every analysis the study asks for into `dir`; `written` receives the
// paths; `summary` the JSON summary (also written as summary.json).
Status write_analyses(const StudySpec& spec, const StudyResults& results, const std::string& dir,
                      std::vector<std::string>* written, nlohmann::ordered_json* summary);

// The repeatability analysis of sessions given as maps.json files (real
// session folders): sessions of the same eye name are repeated measurements
// of one subject. Writes repeatability.csv and summary.json into `out_dir`.
Status write_session_repeatability(const std::vector<std::string>& session_dirs, const std::string& out_dir,
                                   std::vector<std::string>* written, nlohmann::ordered_json* summary);

}  // namespace catra
