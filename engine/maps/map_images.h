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
// cells: p_opaque.{png,exr}, attenuation.{png,exr}, psf_beta.{png,exr},
// psf_sigma_deg.{png,exr}, contrast_threshold.{png,exr}, each estimated map's
// posterior SD as NAME_sd.{png,exr}, and overview.png (every picture, each map
// beside its SD). The PNGs have millimetre axes, a 1 mm scale bar, the pupil
// outline and a colour bar (map_picture.h).
// In the EXR, pixel (column, row) holds cell (i_min + column, j_max - row)
// (row 0 at +y, one pixel per cell) and NaN where there is no cell. Each file
// appears whole or not at all. `written` receives the paths written.
Status write_map_images(const MapSet& maps, const std::string& out_dir, std::vector<std::string>* written);

// `catra score --images DIR`: for each value map both sets have, on the union
// of their cells, NAME-truth.png, NAME-estimate.png, NAME-difference.png
// (estimate - truth on a blue-red scale symmetric about 0, half the map's
// range each way) and NAME-comparison.png, the three in a row (the paper's
// Figure 10 layout). `out_dir` must exist.
// `labels` name the two sides in the file names and titles: truth and
// estimate for a score, previous and now for a session's progression
// (`catra report --previous`).
struct ComparisonLabels {
  std::string reference = "truth";
  std::string estimate = "estimate";
};
Status write_comparison_images(const MapSet& estimate, const MapSet& truth, const std::string& out_dir,
                               std::vector<std::string>* written, const ComparisonLabels& labels = {});

}  // namespace catra
