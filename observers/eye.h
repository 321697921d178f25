// An eye: its optics, its lens opacities and the simulated person behind it, as
// an eye file defines them (eye-model.md section 2). Every rule of that page
// that a file can break is checked by `load_eye_file`; nothing is guessed.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "engine/base/error.h"

namespace catra {

enum class Shape { kEllipse, kRing, kPolyline, kPolygon, kImage, kUniform };

// A grey image over the square [-extent/2, extent/2]^2 (row 0 at +y).
struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<float> grey;  // row-major, 0 .. 1
};

// One [[opacity]] region.
struct Region {
  Shape shape = Shape::kUniform;
  glm::dvec2 center_mm{0.0, 0.0};
  glm::dvec2 radii_mm{0.0, 0.0};
  double angle_deg = 0.0;
  double inner_radius_mm = 0.0;
  double outer_radius_mm = 0.0;
  std::vector<glm::dvec2> points_mm;
  double width_mm = 0.0;
  std::string image_file;            // as written in the eye file
  std::shared_ptr<const GreyImage> image;
  double extent_mm = 0.0;
  double edge_mm = 0.05;
  double transmission = 1.0;         // t0
  double scatter = 0.0;              // s0
  double scatter_sigma_deg = 0.0;    // sigma0

  // Strength m(x, y) in [0, 1] (eye-model.md 2).
  double strength(glm::dvec2 xy_mm) const;
  // Signed distance to the region's boundary, negative inside (not for image
  // or uniform). Exact for every shape; inside a polyline it is the distance
  // to the boundary of the whole region, deeper than r - dist at bends.
  double signed_distance_mm(glm::dvec2 xy_mm) const;
  // The strength over a whole disk when it is the same everywhere in it (the
  // disk lies wholly inside or outside the region and its soft edge).
  std::optional<double> constant_strength_over_disk(glm::dvec2 center_mm, double radius_mm) const;
};

// The shape of the psychometric functions of the pupil, scan and brightness
// tasks. The spec's standard observer is probit (eye-model.md 6); the others
// are observers unlike the planner's likelihood, for evaluating it
// (issue 11). Each keeps the probit's threshold and its slope there:
//  - logistic: P = 1 / (1 + exp(-z pi / sqrt(3))), z the probit's argument
//    (a logistic of the same SD, heavier tails);
//  - weibull: the scan is a detection, P(faded) = 1 - exp(-ln 2 (delta /
//    theta)^k) with k = 2 theta / (ln 2 fading_sd sqrt(2 pi)) (equal slope at
//    delta = theta, nothing seen at delta <= 0); the pupil and brightness
//    tasks are two-sided comparisons with no Weibull form and use the
//    logistic.
enum class PsychometricShape { kProbit, kLogistic, kWeibull };
const char* psychometric_shape_name(PsychometricShape s);
// The shape of a name ("probit", "logistic", "weibull"); none for another.
std::optional<PsychometricShape> psychometric_shape_from_name(const std::string& name);
inline constexpr const char* kPsychometricShapeNames = "probit, logistic, weibull";

// The standard observer's parameters (eye-model.md 6, "Observer keys"), and
// the keys of the observer variants (docs/sessions.md, "Observer variants").
struct ObserverParams {
  PsychometricShape model = PsychometricShape::kProbit;
  // Share of scan presses that come late and land on the next scan
  // position: the position that faded is passed as "clear" and the next scan
  // trial is answered "faded" whatever it showed (a press pending when a
  // trial of another task comes is lost).
  double late_press_share = 0.0;
  // A bias towards "the first is brighter" in brightness matches (the test
  // dot is shown first: display/layout/stimulus_layout.cpp), in ln units added to
  // ln(B_test / B_reference).
  double first_brighter_bias = 0.0;
  double lapse_rate = 0.02;
  double fatigue_per_min = 0.0;
  double pupil_judgment_sd_mm = 0.1;
  double fading_threshold = 0.3;
  double fading_sd = 0.08;
  double weber_fraction = 0.08;
  double contrast_threshold = 0.05;
  double contrast_slope = 3.5;
  double psf_strength_sd = 0.05;
  double psf_width_sd = 0.15;
  double fovea_radius_deg = 2.5;
  double stiles_crawford_rho = 0.05;
  double drift_mm_per_sqrt_min = 0.0;
  double realign_threshold_mm = 0.3;
  double response_time_s = 1.2;
  double response_time_cv = 0.3;
};

struct Eye {
  std::string name;
  double pupil_radius_mm = 2.0;
  double cornea_to_lens_mm = 0.5;  // c of Eq. 1
  double axial_length_mm = 24.0;   // f_e of Eq. 1 and 2
  std::vector<Region> regions;
  ObserverParams observer;

  std::string source_label;  // the file it came from, or "built-in default eye"
  std::string source_text;   // the TOML it was read from (kept in the session log)
};

// Reads and checks an eye file; images are resolved relative to it.
Result<Eye> load_eye_file(const std::string& file);
// The same from text; `label` names it in messages, `base_dir` resolves images.
Result<Eye> parse_eye_toml(const std::string& text, const std::string& label,
                           const std::string& base_dir);

// The built-in default eye (an early nuclear cataract with a cortical spoke).
Eye default_eye();
const char* default_eye_toml();

}  // namespace catra
