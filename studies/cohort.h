// Cohorts of simulated people (issue 3, "Study files and cohorts"): drawn from
// distributions anchored to published figures, never hand-listed. Each member
// is an eye file (text that `catra screen --eye` reads back to the same eye)
// with its cataract type, age, pupil and observer parameters.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/config_table.h"
#include "engine/base/error.h"
#include "observers/eye.h"

namespace catra {

enum class CataractType { kNuclear, kCortical, kPosteriorSubcapsular, kMixed, kScratch, kUniform, kHealthy };

// "nuclear", "cortical", "posterior_subcapsular", "mixed", "scratch", "uniform", "healthy".
const char* cataract_type_name(CataractType type);
std::optional<CataractType> cataract_type_from_name(const std::string& name);

struct CohortSpec {
  int size = 20;
  // Relative weights of the types (need not sum to 1); absent types never occur.
  std::map<CataractType, double> type_weights = {{CataractType::kNuclear, 1.0}};
  double age_min_years = 50.0;
  double age_max_years = 85.0;
  double luminance_cd_m2 = 100.0;   // test luminance, for the pupil (Watson & Yellott 2012)
  double field_area_deg2 = 100.0;   // adapting field area, for the pupil
  // Spread of the observer parameters around the standard observer's
  // defaults: 0 gives everyone the defaults, 1 the published spreads.
  double observer_spread = 1.0;
  // Density multiplier applied to every member's opacities' scatter and
  // absorption (1 = as drawn); the stability sweep of density uses it.
  double density_scale = 1.0;
  // An observer variant given to every drawn member (observers/eye.h,
  // ObserverParams): the psychometric shape, late scan presses, a bias
  // towards "first is brighter". Applied after the draws, so a cohort with a
  // variant has the same eyes and parameters as without it.
  PsychometricShape observer_model = PsychometricShape::kProbit;
  double late_press_share = 0.0;
  double first_brighter_bias = 0.0;
  // Instead of drawing: these eye files are the cohort (the example eyes, a
  // clinic's own set). Paths as resolved when the study file was read.
  std::vector<std::string> eye_files;
};

// Reads the [cohort] table of a study file (keys as in CohortSpec: size,
// types = {nuclear = 0.3, ...}, age_years = [min, max], luminance_cd_m2,
// field_area_deg2, observer_spread, density_scale, observer_model =
// "probit|logistic|weibull", late_press_share, first_brighter_bias); unknown
// keys are errors.
Result<CohortSpec> parse_cohort(ConfigTable& table);

struct CohortMember {
  int index = 0;
  std::string id;             // e.g. "m007-nuclear"
  CataractType type = CataractType::kHealthy;
  double age_years = 0.0;
  double log_straylight = 0.0;  // log10(s), the C-Quant straylight parameter drawn for this member
  std::string eye_toml;       // the eye file
  Eye eye;                    // parsed from eye_toml
};

// Draws the cohort; member k depends only on (seed, k) and the spec.
std::vector<CohortMember> draw_cohort(const CohortSpec& spec, std::uint64_t seed);

// Pupil diameter (mm) from luminance, field area, age and number of eyes
// adapted: the unified formula of Watson & Yellott 2012 (J. Vision 12(10):12),
// Stanley-Davies base plus their age term.
double pupil_diameter_mm(double luminance_cd_m2, double field_area_deg2, double age_years, int eyes = 2);

// Age norm of the straylight parameter log10(s) in eyes without cataract:
// van den Berg et al. 2007 (Am J Ophthalmol 144:358), log(s) = constant +
// log10(1 + (age/65)^4), with the constant 0.87 (a young normal eye). The
// healthy members of a cohort are drawn around it (population SD 0.10).
double healthy_log_straylight(double age_years);

}  // namespace catra
