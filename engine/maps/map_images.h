// Pictures of a map set (issue 2, "Outputs"): for each measured map a PNG for
// viewing, with a colour scale, a title and the pupil outline, and an OpenEXR
// file with the float values, both written through OpenImageIO.
#pragma once

#include <string>
#include <vector>

#include "engine/base/error.h"
#include "engine/core/map_set.h"

namespace catra {

// Writes into `out_dir` (which must exist), one pair per map present in the
// cells: p_opaque.{png,exr}, attenuation.{png,exr}, attenuation_sd.exr,
// psf_beta.{png,exr}, psf_sigma_deg.{png,exr}, contrast_threshold.{png,exr}.
// In the EXR, pixel (column, row) holds cell (i_min + column, j_max - row)
// (row 0 at +y, one pixel per cell) and NaN where there is no cell. Each file
// appears whole or not at all. `written` receives the paths written.
Status write_map_images(const MapSet& maps, const std::string& out_dir, std::vector<std::string>* written);

}  // namespace catra
