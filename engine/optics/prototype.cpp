#include "engine/optics/prototype.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/core/config_table.h"

namespace catra {

bool Prototype::supports(Task task) const {
  return std::find(tests.begin(), tests.end(), task) != tests.end();
}

namespace {

// prototypes.md, "The three prototypes". Values marked "inferred" there are
// the project's reading of the paper.
Prototype dual_lcd() {
  Prototype p;
  p.name = "dual_lcd";
  p.far_layer = "18-inch monochrome medical LCD, 90 DPI";
  p.near_layer = NearLayer::kLcd;
  p.pixel_pitch_mm = 0.280;
  p.layer_gap_mm = 24.0;
  p.lens_diopters = 20.0;
  p.contrast_ratio = 550.0;
  p.max_luminance_cd_m2 = 700.0;
  p.tests = {Task::kPupil, Task::kScan, Task::kBrightness, Task::kContrast, Task::kPsf};
  p.far_width_px = p.near_width_px = 1280;
  p.far_height_px = p.near_height_px = 1024;
  p.near_pixel_pitch_mm = p.pixel_pitch_mm;
  return p;
}

Prototype dlp_mask() {
  Prototype p;
  p.name = "dlp_mask";
  p.far_layer = "Mitsubishi PK10 pocket DLP onto a 50 x 40 mm diffuser";
  p.near_layer = NearLayer::kPinholeMask;
  p.pixel_pitch_mm = 0.0625;
  p.layer_gap_mm = 81.0;
  p.lens_diopters = 16.0;
  p.pinhole_radius_mm = 0.1;
  p.contrast_ratio = 2000.0;
  p.max_luminance_cd_m2 = 1000.0;
  p.tests = {Task::kPupil, Task::kScan, Task::kBrightness};
  p.far_width_px = 800;
  p.far_height_px = 600;
  return p;
}

Prototype phone() {
  Prototype p;
  p.name = "phone";
  p.far_layer = "Samsung Behold II LCD, 180 DPI";
  p.near_layer = NearLayer::kPinholeMask;
  p.pixel_pitch_mm = 0.141;
  p.layer_gap_mm = 40.0;
  p.lens_diopters = 25.0;
  p.pinhole_radius_mm = 0.1;
  p.contrast_ratio = 300.0;
  p.max_luminance_cd_m2 = 300.0;
  p.tests = {Task::kPupil, Task::kScan, Task::kBrightness};
  p.far_width_px = 240;
  p.far_height_px = 400;
  return p;
}

const char* near_layer_name(NearLayer n) { return n == NearLayer::kLcd ? "lcd" : "pinhole_mask"; }

// The `transfer_curve` key's [code, luminance_rel] pairs as knots, checked
// against the rules of Prototype::transfer_curve so that TransferCurve can
// interpolate and invert it without further checks.
Result<std::vector<TransferKnot>> transfer_knots(const ConfigTable& t, const std::vector<std::array<double, 2>>& pairs,
                                                 int max_code, const std::string& key) {
  if (pairs.size() < 2) return t.error(key, "must have at least 2 [code, luminance_rel] knots (code 0 and code " +
                                                std::to_string(max_code) + ")");
  std::vector<TransferKnot> knots;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto [code, luminance] = pairs[i];
    const std::string at = "knot " + std::to_string(i) + " [" + format_number(code) + ", " + format_number(luminance) + "]";
    if (code != std::floor(code) || code < 0.0 || code > max_code) {
      return t.error(key, at + ": the code must be a whole number in 0 .. " + std::to_string(max_code) +
                              " (2^bit_depth - 1)");
    }
    if (!(luminance > 0.0 && luminance <= 1.0)) {
      return t.error(key, at + ": the luminance relative to full white must be in (0, 1]");
    }
    if (!knots.empty() && !(code > knots.back().code)) {
      return t.error(key, at + ": codes must be strictly increasing");
    }
    if (!knots.empty() && !(luminance > knots.back().luminance_rel)) {
      return t.error(key, at + ": luminances must be strictly increasing with the code");
    }
    knots.push_back({static_cast<int>(code), luminance});
  }
  if (knots.front().code != 0) return t.error(key, "the first knot must be at code 0 (got " + std::to_string(knots.front().code) + ")");
  if (knots.back().code != max_code) {
    return t.error(key, "the last knot must be at code " + std::to_string(max_code) + " (2^bit_depth - 1; got " +
                            std::to_string(knots.back().code) + ")");
  }
  if (knots.back().luminance_rel != 1.0) {
    return t.error(key, "the last knot's luminance must be 1 (full white, the unit of luminance_rel; got " +
                            format_number(knots.back().luminance_rel) + ")");
  }
  return knots;
}

// The pieces of parse_prototype_toml below, in the order it calls them: the
// order is the order of the checks, so that a file with several mistakes is
// told of the same one first whatever piece reads it (prototype-file.md,
// "Key reference" and "Errors").

// A key that must be present and > 0.
Status read_positive(ConfigTable& t, const std::string& key, double& out) {
  auto v = t.required_number(key);
  CATRA_TRY(v);
  if (!(v.value() > 0.0)) return t.error(key, "must be > 0 (got " + format_number(v.value()) + ")");
  out = v.value();
  return {};
}

// The layers: the prototype's name, the far layer's description and what the
// near layer is (an LCD or a fixed pinhole mask), which later keys depend on.
Status read_layers(ConfigTable& t, Prototype& p) {
  auto name = t.required_string("name");
  CATRA_TRY(name);
  p.name = name.value();
  auto far = t.string("far_layer");
  CATRA_TRY(far);
  p.far_layer = far.value().value_or("");
  auto near = t.required_string("near_layer");
  CATRA_TRY(near);
  if (near.value() == "lcd") {
    p.near_layer = NearLayer::kLcd;
  } else if (near.value() == "pinhole_mask") {
    p.near_layer = NearLayer::kPinholeMask;
  } else {
    return t.error("near_layer", "must be \"lcd\" or \"pinhole_mask\" (got \"" + near.value() + "\")");
  }
  return {};
}

// The geometry of Eq. 1 (prototype-file.md, "Geometry"): the far layer's pixel
// pitch, the gap between the layers and the lens power.
Status read_geometry(ConfigTable& t, Prototype& p) {
  CATRA_TRY(read_positive(t, "pixel_pitch_mm", p.pixel_pitch_mm));
  CATRA_TRY(read_positive(t, "layer_gap_mm", p.layer_gap_mm));
  CATRA_TRY(read_positive(t, "lens_diopters", p.lens_diopters));
  return {};
}

// One layer's transfer curve from the keys PREFIX gamma and PREFIX
// transfer_curve (one or the other), checked against that layer's contrast
// ratio (already read) and the codes of `bit_depth`.
Status read_layer_curve(ConfigTable& t, const std::string& prefix, double contrast_ratio, int bit_depth,
                        double& gamma_out, std::vector<TransferKnot>& table_out) {
  auto gamma = t.number(prefix + "gamma");
  CATRA_TRY(gamma);
  gamma_out = gamma.value().value_or(2.2);
  if (!(gamma_out > 0.0)) return t.error(prefix + "gamma", "must be > 0");
  auto knots = t.points(prefix + "transfer_curve");
  CATRA_TRY(knots);
  if (knots.value()) {
    if (gamma.value()) {
      return t.error(prefix + "gamma", "cannot be given with `" + prefix +
                                           "transfer_curve` (a layer has one transfer curve; the table replaces "
                                           "the gamma curve)");
    }
    auto curve = transfer_knots(t, *knots.value(), (1 << bit_depth) - 1, prefix + "transfer_curve");
    CATRA_TRY(curve);
    table_out = std::move(curve.value());
    // Code 0 of the table is the black level, which other parts read as
    // 1 / contrast_ratio: the two must agree (to a hand-edited file's
    // rounding), or the layer would have two black levels.
    const double black = table_out.front().luminance_rel;
    if (!(std::abs(contrast_ratio * black - 1.0) <= 1e-6)) {
      return t.error(prefix + "contrast_ratio", "must be 1 / the luminance of code 0 in `" + prefix +
                                                    "transfer_curve` (" + format_number(1.0 / black) + "; got " +
                                                    format_number(contrast_ratio) + ")");
    }
  }
  return {};
}

// The photometry and its calibration (prototype-file.md, "Transfer curves"
// and "Calibration"): full white, the contrast ratio, the bit depth and the
// far layer's transfer curve, then an LCD near layer's own curve if the file
// gives one.
Status read_photometry(ConfigTable& t, Prototype& p) {
  CATRA_TRY(read_positive(t, "max_luminance_cd_m2", p.max_luminance_cd_m2));
  auto cr = t.required_number("contrast_ratio");
  CATRA_TRY(cr);
  if (!(cr.value() > 1.0)) return t.error("contrast_ratio", "must be > 1 (got " + format_number(cr.value()) + ")");
  p.contrast_ratio = cr.value();

  auto bits = t.integer("bit_depth");
  CATRA_TRY(bits);
  p.bit_depth = bits.value().value_or(8);
  if (p.bit_depth < 1 || p.bit_depth > 16) return t.error("bit_depth", "must be in 1 .. 16 (got " + std::to_string(p.bit_depth) + ")");

  CATRA_TRY(read_layer_curve(t, "", p.contrast_ratio, p.bit_depth, p.gamma, p.transfer_curve));

  // The near layer's own curve (an lcd near layer calibrated apart).
  if (t.has("near_contrast_ratio") || t.has("near_gamma") || t.has("near_transfer_curve")) {
    const std::string key = t.has("near_contrast_ratio") ? "near_contrast_ratio" : t.has("near_gamma") ? "near_gamma" : "near_transfer_curve";
    if (p.near_layer != NearLayer::kLcd) {
      return t.error(key, "only an lcd near layer has a transfer curve (a pinhole mask shows no codes)");
    }
    auto ncr = t.number("near_contrast_ratio");
    CATRA_TRY(ncr);
    if (!ncr.value()) return t.error("near_contrast_ratio", "is required with near_gamma or near_transfer_curve");
    if (!(*ncr.value() > 1.0)) return t.error("near_contrast_ratio", "must be > 1 (got " + format_number(*ncr.value()) + ")");
    Prototype::NearCurve nc;
    nc.contrast_ratio = *ncr.value();
    CATRA_TRY(read_layer_curve(t, "near_", nc.contrast_ratio, p.bit_depth, nc.gamma, nc.transfer_curve));
    p.near_curve = std::move(nc);
  }
  return {};
}

// The optional keys of the eye's side (prototype-file.md, "Beam radius"):
// the eye relief, a pinhole mask's pinhole radius and a measured beam radius
// in place of the computed one.
Status read_eye_side(ConfigTable& t, Prototype& p) {
  auto relief = t.number("eye_relief_mm");
  CATRA_TRY(relief);
  p.eye_relief_mm = relief.value().value_or(0.0);
  if (!(p.eye_relief_mm >= 0.0)) return t.error("eye_relief_mm", "must be >= 0");

  auto pinhole = t.number("pinhole_radius_mm");
  CATRA_TRY(pinhole);
  if (pinhole.value()) {
    if (p.near_layer != NearLayer::kPinholeMask) return t.error("pinhole_radius_mm", "only a pinhole_mask near layer has a pinhole radius");
    if (!(*pinhole.value() > 0.0)) return t.error("pinhole_radius_mm", "must be > 0");
    p.pinhole_radius_mm = *pinhole.value();
  }

  auto beam = t.number("beam_radius_mm");
  CATRA_TRY(beam);
  if (beam.value()) {
    if (!(*beam.value() > 0.0)) return t.error("beam_radius_mm", "must be > 0 (got " + format_number(*beam.value()) + ")");
    p.beam_radius_mm_override = *beam.value();
  }
  return {};
}

// A [width, height] pair of pixel counts; `w` and `h` keep their values when
// the key is absent.
Status read_pixel_count(ConfigTable& t, const std::string& key, int& w, int& h) {
  auto v = t.numbers(key);
  CATRA_TRY(v);
  if (!v.value()) return {};
  const std::vector<double>& xs = *v.value();
  if (xs.size() != 2 || xs[0] != std::floor(xs[0]) || xs[1] != std::floor(xs[1]) || xs[0] < 16 || xs[1] < 16 ||
      xs[0] > 16384 || xs[1] > 16384) {
    return t.error(key, "must be [width, height], whole pixel counts in 16 .. 16384");
  }
  w = static_cast<int>(xs[0]);
  h = static_cast<int>(xs[1]);
  return {};
}

// The layers' pixel grids (prototype.h, far_width_px): the far layer's, and an
// LCD near layer's grid and pitch, which default to the far layer's.
Status read_pixel_grids(ConfigTable& t, Prototype& p) {
  CATRA_TRY(read_pixel_count(t, "far_layer_px", p.far_width_px, p.far_height_px));
  p.near_width_px = p.far_width_px;
  p.near_height_px = p.far_height_px;
  p.near_pixel_pitch_mm = p.near_layer == NearLayer::kLcd ? p.pixel_pitch_mm : 0.0;
  if (t.has("near_layer_px") && p.near_layer != NearLayer::kLcd) {
    return t.error("near_layer_px", "only an lcd near layer has pixels (a pinhole mask is fixed)");
  }
  CATRA_TRY(read_pixel_count(t, "near_layer_px", p.near_width_px, p.near_height_px));
  auto near_pitch = t.number("near_pixel_pitch_mm");
  CATRA_TRY(near_pitch);
  if (near_pitch.value()) {
    if (p.near_layer != NearLayer::kLcd) return t.error("near_pixel_pitch_mm", "only an lcd near layer has pixels (a pinhole mask is fixed)");
    if (!(*near_pitch.value() > 0.0)) return t.error("near_pixel_pitch_mm", "must be > 0");
    p.near_pixel_pitch_mm = *near_pitch.value();
  }
  return {};
}

// The tests the prototype can run (prototype-file.md, "What a prototype can
// measure"): known names, none a pinhole mask cannot draw, the pupil and the
// scan always among them.
Status read_tests(ConfigTable& t, Prototype& p) {
  auto tests = t.strings("tests");
  CATRA_TRY(tests);
  if (!tests.value()) return t.error("tests", "is required (a list of: pupil, scan, brightness, contrast, psf)");
  for (const std::string& s : *tests.value()) {
    auto task = task_from_name(s);
    if (!task) return t.error("tests", "unknown test \"" + s + "\" (known: pupil, scan, brightness, contrast, psf)");
    if (p.near_layer == NearLayer::kPinholeMask && (*task == Task::kContrast || *task == Task::kPsf)) {
      return t.error("tests", "a pinhole_mask near layer cannot run the " + s + " test (it cannot draw the Landolt C or the PSF model pattern)");
    }
    if (!p.supports(*task)) p.tests.push_back(*task);
  }
  for (Task needed : {Task::kPupil, Task::kScan}) {
    if (!p.supports(needed)) return t.error("tests", std::string("must include \"") + task_name(needed) + "\": every session measures the pupil and scans the lens");
  }
  return {};
}

}  // namespace

std::vector<std::string> builtin_prototype_names() { return {"dual_lcd", "dlp_mask", "phone"}; }

std::optional<Prototype> builtin_prototype(const std::string& name) {
  if (name == "dual_lcd") return dual_lcd();
  if (name == "dlp_mask") return dlp_mask();
  if (name == "phone") return phone();
  return std::nullopt;
}

Status require_task(const Prototype& p, Task task) {
  if (p.supports(task)) return {};
  std::string why;
  if (p.near_layer == NearLayer::kPinholeMask && (task == Task::kContrast || task == Task::kPsf)) {
    why = ": its near layer is a fixed pinhole mask, which cannot draw the " +
          std::string(task == Task::kContrast ? "Landolt C of the contrast test"
                                              : "PSF model pattern") +
          " (prototypes.md); it measures the pupil, opacity and attenuation maps only";
  }
  return Error{"prototype `" + p.name + "` cannot run the " + task_name(task) + " test" + why};
}

// Reads the file piece by piece (the functions above); the last check is
// that no key was left unread (a misspelt key is an error, not a default).
Result<Prototype> parse_prototype_toml(const std::string& text, const std::string& label) {
  auto parsed = parse_toml_text(text, label);
  CATRA_TRY(parsed);
  ConfigTable t(parsed.value(), label, "");
  Prototype p;
  CATRA_TRY(read_layers(t, p));
  CATRA_TRY(read_geometry(t, p));
  CATRA_TRY(read_photometry(t, p));
  CATRA_TRY(read_eye_side(t, p));
  CATRA_TRY(read_pixel_grids(t, p));
  CATRA_TRY(read_tests(t, p));
  CATRA_TRY(t.finish());
  return p;
}

Result<Prototype> load_prototype_file(const std::string& file) {
  auto table = parse_toml_file(file);  // only to report a missing file with its name
  CATRA_TRY(table);
  std::ostringstream text;
  text << toml::toml_formatter(table.value());
  return parse_prototype_toml(text.str(), file);
}

Result<Prototype> load_prototype(const std::string& name_or_file) {
  if (auto p = builtin_prototype(name_or_file)) return *p;
  // The non-throwing overload: a name the system cannot take as a path (too
  // long, found by the study fuzzer) is refused like any other bad name.
  std::error_code ec;
  if (std::filesystem::exists(name_or_file, ec)) return load_prototype_file(name_or_file);
  return Error{"--prototype: `" + name_or_file +
               "` is neither a built-in prototype (dual_lcd, dlp_mask, phone) nor a readable file" +
               (ec ? " (" + ec.message() + ")" : std::string())};
}

std::string prototype_to_toml(const Prototype& p) {
  toml::table t;
  t.insert("name", p.name);
  t.insert("far_layer", p.far_layer);
  t.insert("near_layer", near_layer_name(p.near_layer));
  t.insert("pixel_pitch_mm", p.pixel_pitch_mm);
  t.insert("layer_gap_mm", p.layer_gap_mm);
  t.insert("lens_diopters", p.lens_diopters);
  if (p.near_layer == NearLayer::kPinholeMask) t.insert("pinhole_radius_mm", p.pinhole_radius_mm);
  t.insert("contrast_ratio", p.contrast_ratio);
  t.insert("max_luminance_cd_m2", p.max_luminance_cd_m2);
  t.insert("bit_depth", p.bit_depth);
  if (p.transfer_curve.empty()) {
    t.insert("gamma", p.gamma);
  } else {
    toml::array knots;
    for (const TransferKnot& k : p.transfer_curve) knots.push_back(toml::array{k.code, k.luminance_rel});
    t.insert("transfer_curve", knots);
  }
  if (p.near_curve) {
    t.insert("near_contrast_ratio", p.near_curve->contrast_ratio);
    if (p.near_curve->transfer_curve.empty()) {
      t.insert("near_gamma", p.near_curve->gamma);
    } else {
      toml::array knots;
      for (const TransferKnot& k : p.near_curve->transfer_curve) knots.push_back(toml::array{k.code, k.luminance_rel});
      t.insert("near_transfer_curve", knots);
    }
  }
  t.insert("eye_relief_mm", p.eye_relief_mm);
  if (p.beam_radius_mm_override) t.insert("beam_radius_mm", *p.beam_radius_mm_override);
  t.insert("far_layer_px", toml::array{p.far_width_px, p.far_height_px});
  if (p.near_layer == NearLayer::kLcd) {
    t.insert("near_layer_px", toml::array{p.near_width_px, p.near_height_px});
    t.insert("near_pixel_pitch_mm", p.near_pixel_pitch_mm);
  }
  toml::array tests;
  for (Task task : p.tests) tests.push_back(task_name(task));
  t.insert("tests", tests);
  std::ostringstream out;
  out << t;
  return out.str();
}

}  // namespace catra
