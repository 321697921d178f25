// A display prototype: the far layer, the near layer (a programmable LCD or a
// fixed pinhole mask), the lens, and what it can measure (prototypes.md).
// The three of the paper are built in by name; others load from TOML files
// with exactly the keys of `load_prototype_file`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/base/error.h"
#include "engine/core/task.h"

namespace catra {

enum class NearLayer { kLcd, kPinholeMask };

// One knot of a measured transfer curve: a code value and its luminance
// relative to full white (the last knot's, which is 1).
struct TransferKnot {
  int code = 0;
  double luminance_rel = 0.0;
  friend bool operator==(const TransferKnot&, const TransferKnot&) = default;
};

struct Prototype {
  std::string name;
  std::string far_layer;             // free-text description of the far layer
  NearLayer near_layer = NearLayer::kLcd;
  double pixel_pitch_mm = 0.0;       // p, far layer
  double layer_gap_mm = 0.0;         // f_m
  double lens_diopters = 0.0;        // the lens at the eye; f_l = 1000 / D mm
  double pinhole_radius_mm = 0.0;    // pinhole-mask prototypes only (informative)
  double contrast_ratio = 0.0;       // black level = 1 / contrast_ratio
  double max_luminance_cd_m2 = 0.0;
  int bit_depth = 8;
  double gamma = 2.2;                // transfer curve exponent (prototypes.md "Luminance")
  // A measured transfer curve (`catra calibrate --model monotone`), used
  // instead of `gamma` when not empty: knots strictly increasing in code and
  // in luminance, from code 0 (luminance 1 / contrast_ratio) to the top code
  // (luminance 1), linear in between. File key `transfer_curve`, exclusive
  // with `gamma`.
  std::vector<TransferKnot> transfer_curve;
  // The near layer's own curve, when a programmable near layer was calibrated
  // apart from the far one (two monitors, two curves): keys `near_contrast_ratio`
  // with `near_gamma` or `near_transfer_curve`, the same rules as the far
  // layer's. Without them the near layer shares the far layer's curve.
  struct NearCurve {
    double contrast_ratio = 0.0;
    double gamma = 2.2;
    std::vector<TransferKnot> transfer_curve;
  };
  std::optional<NearCurve> near_curve;
  double eye_relief_mm = 0.0;        // t of Eq. 2: lens-to-eye distance (not in the paper's
                                     // table; 0 puts the lens at the eye as Figure 3 draws it)
  std::vector<Task> tests;           // what it can run
  std::optional<double> beam_radius_mm_override;  // a measured or modelled r_b

  // The screens' pixel grids (not in the paper's table; the display layer needs
  // them to place frames). The optical axis passes through pixel (w/2, h/2) of
  // each layer. Built-ins: the dual LCD's 18-inch 90 DPI monitors are
  // 1280 x 1024 (0.28 mm x 1280 = 358 mm, an 18.1-inch 5:4 panel); the PK10
  // DLP is 800 x 600 (SVGA); the Behold II is 240 x 400. A file without
  // `far_layer_px` gets 1024 x 768.
  int far_width_px = 1024;
  int far_height_px = 768;
  // A programmable (LCD) near layer: its grid and pixel pitch (Eq. 2 sizes
  // patterns on it). Default: the far layer's.
  int near_width_px = 1024;
  int near_height_px = 768;
  double near_pixel_pitch_mm = 0.0;

  double lens_focal_length_mm() const { return 1000.0 / lens_diopters; }
  // f_l / f_m: far-layer millimetres to cornea millimetres.
  double magnification() const { return lens_focal_length_mm() / layer_gap_mm; }
  bool supports(Task task) const;
};

// Built-in prototypes: "dual_lcd", "dlp_mask", "phone".
std::vector<std::string> builtin_prototype_names();
std::optional<Prototype> builtin_prototype(const std::string& name);

// A prototype by built-in name or from a TOML file. Errors name the file, key
// and rule; an unknown key is an error.
Result<Prototype> load_prototype(const std::string& name_or_file);
Result<Prototype> load_prototype_file(const std::string& file);
Result<Prototype> parse_prototype_toml(const std::string& text, const std::string& label);

// The prototype as TOML that `load_prototype_file` reads back to an equal one
// (the session log stores this).
std::string prototype_to_toml(const Prototype& prototype);

// An Error unless the prototype can run `task`; the message says why (a
// pinhole mask cannot draw the Landolt C or the PSF model pattern).
Status require_task(const Prototype& prototype, Task task);

}  // namespace catra
