// Reading an eye file (eye-model.md 2): every key through a ConfigTable, so an
// unknown key is an error, and every rule of the spec checked with a message
// naming the file, the key and the rule.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "engine/core/config_table.h"
#include "observers/eye.h"

namespace catra {

namespace {

using Check = std::function<std::string(double)>;  // "" when fine, else the rule

Check in_range(double lo, double hi) {
  return [=](double v) {
    return (v >= lo && v <= hi) ? std::string{}
                                : "must be in [" + format_number(lo) + ", " + format_number(hi) +
                                      "] (got " + format_number(v) + ")";
  };
}
Check positive() {
  return [](double v) { return v > 0.0 ? std::string{} : "must be > 0 (got " + format_number(v) + ")"; };
}
Check non_negative() {
  return [](double v) { return v >= 0.0 ? std::string{} : "must be >= 0 (got " + format_number(v) + ")"; };
}
Check open_unit() {
  return [](double v) {
    return (v > 0.0 && v < 1.0) ? std::string{} : "must be in (0, 1) (got " + format_number(v) + ")";
  };
}

// Reads an optional number into `out` (kept as the default when absent).
Status read_number(ConfigTable& t, const std::string& key, double& out, const Check& check) {
  auto v = t.number(key);
  CATRA_TRY(v);
  if (!v.value()) return {};
  if (!std::isfinite(*v.value())) return t.error(key, "must be finite");
  if (std::string rule = check(*v.value()); !rule.empty()) return t.error(key, rule);
  out = *v.value();
  return {};
}

Status read_required(ConfigTable& t, const std::string& key, double& out, const Check& check) {
  if (!t.has(key)) return t.error(key, "is required");
  return read_number(t, key, out, check);
}

Result<std::shared_ptr<const GreyImage>> load_grey_image(const ConfigTable& t, const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    return t.error("file", "image `" + path + "` cannot be read: " + OIIO::geterror());
  }
  const OIIO::ImageSpec& spec = in->spec();
  auto img = std::make_shared<GreyImage>();
  img->width = spec.width;
  img->height = spec.height;
  const int nch = spec.nchannels;
  if (img->width <= 0 || img->height <= 0 || nch <= 0) return t.error("file", "image `" + path + "` is empty");
  std::vector<float> pixels(static_cast<std::size_t>(img->width) * img->height * nch);
  if (!in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, pixels.data())) {
    return t.error("file", "image `" + path + "` cannot be read: " + in->geterror());
  }
  in->close();
  // Grey: the mean of the colour channels; an alpha channel (2 or 4 channels)
  // is not part of the strength.
  const int colour = (nch == 2 || nch == 4) ? nch - 1 : nch;
  img->grey.resize(static_cast<std::size_t>(img->width) * img->height);
  for (std::size_t px = 0; px < img->grey.size(); ++px) {
    double sum = 0.0;
    for (int c = 0; c < colour; ++c) sum += pixels[px * nch + c];
    img->grey[px] = static_cast<float>(std::clamp(sum / colour, 0.0, 1.0));
  }
  return std::shared_ptr<const GreyImage>(img);
}

Result<Region> parse_region(ConfigTable& t, const std::string& base_dir) {
  Region r;
  auto shape = t.required_string("shape");
  CATRA_TRY(shape);
  const std::string& s = shape.value();
  if (s == "ellipse") r.shape = Shape::kEllipse;
  else if (s == "ring") r.shape = Shape::kRing;
  else if (s == "polyline") r.shape = Shape::kPolyline;
  else if (s == "polygon") r.shape = Shape::kPolygon;
  else if (s == "image") r.shape = Shape::kImage;
  else if (s == "uniform") r.shape = Shape::kUniform;
  else return t.error("shape", "unknown shape \"" + s + "\" (known: ellipse, ring, polyline, polygon, image, uniform)");

  auto center = [&]() -> Status {
    auto c = t.pair("center_mm");
    CATRA_TRY(c);
    if (!c.value()) return t.error("center_mm", "is required for shape " + s);
    r.center_mm = {(*c.value())[0], (*c.value())[1]};
    return {};
  };

  switch (r.shape) {
    case Shape::kEllipse: {
      CATRA_TRY(center());
      auto radii = t.pair("radii_mm");
      CATRA_TRY(radii);
      if (!radii.value()) return t.error("radii_mm", "is required for shape ellipse");
      if (!((*radii.value())[0] > 0.0 && (*radii.value())[1] > 0.0)) return t.error("radii_mm", "both radii must be > 0");
      r.radii_mm = {(*radii.value())[0], (*radii.value())[1]};
      CATRA_TRY(read_number(t, "angle_deg", r.angle_deg, [](double) { return std::string{}; }));
      break;
    }
    case Shape::kRing:
      CATRA_TRY(center());
      CATRA_TRY(read_required(t, "inner_radius_mm", r.inner_radius_mm, non_negative()));
      CATRA_TRY(read_required(t, "outer_radius_mm", r.outer_radius_mm, positive()));
      if (!(r.outer_radius_mm > r.inner_radius_mm)) return t.error("outer_radius_mm", "must be > inner_radius_mm");
      break;
    case Shape::kPolyline:
    case Shape::kPolygon: {
      auto pts = t.points("points_mm");
      CATRA_TRY(pts);
      const std::size_t need = r.shape == Shape::kPolyline ? 2 : 3;
      if (!pts.value()) return t.error("points_mm", "is required for shape " + s);
      if (pts.value()->size() < need) return t.error("points_mm", "shape " + s + " needs at least " + std::to_string(need) + " points");
      for (const auto& p : *pts.value()) r.points_mm.push_back({p[0], p[1]});
      if (r.shape == Shape::kPolyline) CATRA_TRY(read_required(t, "width_mm", r.width_mm, positive()));
      break;
    }
    case Shape::kImage: {
      auto file = t.required_string("file");
      CATRA_TRY(file);
      r.image_file = file.value();
      CATRA_TRY(read_required(t, "extent_mm", r.extent_mm, positive()));
      const std::filesystem::path path = std::filesystem::path(base_dir) / r.image_file;
      if (!std::filesystem::is_regular_file(path)) return t.error("file", "image `" + path.string() + "` does not exist");
      auto img = load_grey_image(t, path.string());
      CATRA_TRY(img);
      r.image = img.value();
      break;
    }
    case Shape::kUniform:
      break;
  }
  if (r.shape != Shape::kImage && r.shape != Shape::kUniform) {
    CATRA_TRY(read_number(t, "edge_mm", r.edge_mm, non_negative()));
  }
  CATRA_TRY(read_required(t, "transmission", r.transmission, in_range(0.0, 1.0)));
  CATRA_TRY(read_number(t, "scatter", r.scatter, in_range(0.0, 1.0)));
  if (r.transmission + r.scatter > 1.0 + 1e-12) {
    return t.error("scatter", "transmission + scatter must be <= 1 (got " + format_number(r.transmission) +
                                  " + " + format_number(r.scatter) + ")");
  }
  if (r.scatter > 0.0) {
    CATRA_TRY(read_required(t, "scatter_sigma_deg", r.scatter_sigma_deg, positive()));
  } else {
    CATRA_TRY(read_number(t, "scatter_sigma_deg", r.scatter_sigma_deg, non_negative()));
  }
  // Keys of other shapes are unknown here: finish() names them.
  CATRA_TRY(t.finish());
  return r;
}

Status parse_observer(ConfigTable& t, ObserverParams& o) {
  auto model = t.string("model");
  CATRA_TRY(model);
  if (model.value()) {
    const auto shape = psychometric_shape_from_name(*model.value());
    if (!shape) {
      return t.error("model", "unknown psychometric model \"" + *model.value() + "\" (known: " +
                                  kPsychometricShapeNames + ")");
    }
    o.model = *shape;
  }
  CATRA_TRY(read_number(t, "late_press_share", o.late_press_share, in_range(0.0, 1.0)));
  CATRA_TRY(read_number(t, "first_brighter_bias", o.first_brighter_bias, [](double v) {
    return std::abs(v) <= 1.0 ? std::string{} : "must be in [-1, 1] ln units (got " + format_number(v) + ")";
  }));
  CATRA_TRY(read_number(t, "lapse_rate", o.lapse_rate, in_range(0.0, 1.0)));
  CATRA_TRY(read_number(t, "fatigue_per_min", o.fatigue_per_min, non_negative()));
  CATRA_TRY(read_number(t, "pupil_judgment_sd_mm", o.pupil_judgment_sd_mm, positive()));
  CATRA_TRY(read_number(t, "fading_threshold", o.fading_threshold, open_unit()));
  CATRA_TRY(read_number(t, "fading_sd", o.fading_sd, positive()));
  CATRA_TRY(read_number(t, "weber_fraction", o.weber_fraction, positive()));
  CATRA_TRY(read_number(t, "contrast_threshold", o.contrast_threshold, [](double v) {
    return (v > 0.0 && v <= 1.0) ? std::string{} : "must be in (0, 1] (got " + format_number(v) + ")";
  }));
  CATRA_TRY(read_number(t, "contrast_slope", o.contrast_slope, positive()));
  CATRA_TRY(read_number(t, "psf_strength_sd", o.psf_strength_sd, positive()));
  CATRA_TRY(read_number(t, "psf_width_sd", o.psf_width_sd, positive()));
  CATRA_TRY(read_number(t, "fovea_radius_deg", o.fovea_radius_deg, positive()));
  CATRA_TRY(read_number(t, "stiles_crawford_rho", o.stiles_crawford_rho, non_negative()));
  CATRA_TRY(read_number(t, "drift_mm_per_sqrt_min", o.drift_mm_per_sqrt_min, non_negative()));
  CATRA_TRY(read_number(t, "realign_threshold_mm", o.realign_threshold_mm, positive()));
  CATRA_TRY(read_number(t, "response_time_s", o.response_time_s, positive()));
  CATRA_TRY(read_number(t, "response_time_cv", o.response_time_cv, non_negative()));
  return t.finish();
}

}  // namespace

const char* psychometric_shape_name(PsychometricShape s) {
  switch (s) {
    case PsychometricShape::kProbit: return "probit";
    case PsychometricShape::kLogistic: return "logistic";
    case PsychometricShape::kWeibull: return "weibull";
  }
  return "probit";
}

std::optional<PsychometricShape> psychometric_shape_from_name(const std::string& name) {
  for (PsychometricShape s : {PsychometricShape::kProbit, PsychometricShape::kLogistic, PsychometricShape::kWeibull}) {
    if (name == psychometric_shape_name(s)) return s;
  }
  return std::nullopt;
}

Result<Eye> parse_eye_toml(const std::string& text, const std::string& label, const std::string& base_dir) {
  auto parsed = parse_toml_text(text, label);
  CATRA_TRY(parsed);
  ConfigTable top(parsed.value(), label, "");
  Eye eye;
  eye.source_label = label;
  eye.source_text = text;

  auto name = top.string("name");
  CATRA_TRY(name);
  eye.name = name.value().value_or(std::filesystem::path(label).stem().string());

  auto optics = top.table("optics");
  CATRA_TRY(optics);
  if (!optics.value()) return top.error("optics", "is required (a table with pupil_radius_mm)");
  ConfigTable& o = *optics.value();
  CATRA_TRY(read_required(o, "pupil_radius_mm", eye.pupil_radius_mm, in_range(0.5, 4.5)));
  CATRA_TRY(read_number(o, "cornea_to_lens_mm", eye.cornea_to_lens_mm, positive()));
  CATRA_TRY(read_number(o, "axial_length_mm", eye.axial_length_mm, positive()));
  if (!(eye.cornea_to_lens_mm < eye.axial_length_mm)) {
    return o.error("cornea_to_lens_mm", "must be < axial_length_mm (" + format_number(eye.axial_length_mm) + ")");
  }
  CATRA_TRY(o.finish());

  auto regions = top.table_array("opacity");
  CATRA_TRY(regions);
  for (ConfigTable& rt : regions.value()) {
    auto region = parse_region(rt, base_dir);
    CATRA_TRY(region);
    eye.regions.push_back(std::move(region.value()));
  }

  auto observer = top.table("observer");
  CATRA_TRY(observer);
  if (observer.value()) CATRA_TRY(parse_observer(*observer.value(), eye.observer));

  CATRA_TRY(top.finish());
  return eye;
}

Result<Eye> load_eye_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file + ": cannot be read (missing or not readable)"};
  std::ostringstream text;
  text << in.rdbuf();
  const std::string base = std::filesystem::path(file).parent_path().string();
  return parse_eye_toml(text.str(), file, base.empty() ? "." : base);
}

const char* default_eye_toml() {
  return R"(# catra's built-in default eye: an early nuclear cataract, a little off
# centre, with one cortical spoke reaching in from the lower left; an average
# observer. Used when `catra screen` is given no --eye.
name = "default-nuclear-spoke"

[optics]
pupil_radius_mm = 2.0

[[opacity]]
shape = "ellipse"
center_mm = [0.35, 0.25]
radii_mm = [0.55, 0.4]
angle_deg = 30.0
edge_mm = 0.15
transmission = 0.45
scatter = 0.35
scatter_sigma_deg = 1.5

[[opacity]]
shape = "polyline"
points_mm = [[-1.9, -1.1], [-1.2, -0.75], [-0.7, -0.45]]
width_mm = 0.3
transmission = 0.4
scatter = 0.4
scatter_sigma_deg = 2.0
)";
}

Eye default_eye() {
  auto eye = parse_eye_toml(default_eye_toml(), "built-in default eye", ".");
  CATRA_CHECK(eye.ok(), eye.ok() ? "" : eye.error().message);
  return eye.value();
}

}  // namespace catra
