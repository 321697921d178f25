// Photometer readings of one display layer, the input of `catra calibrate`:
// a CSV file with a header line and one row per reading,
//
//   # comment lines (starting with '#') and blank lines are skipped
//   code,luminance_cd_m2[,layer]
//   0,1.29
//   255,702.5
//
// `code` is the code value shown full-screen (a whole number in
// 0 .. 2^bit_depth - 1), `luminance_cd_m2` what the photometer read (> 0:
// the fit is on log luminance), `layer` (optional column) `far` or `near`, so
// that one file can hold both layers of a dual-LCD prototype; rows of the
// other layer are skipped. Columns may come in any order; an unknown column is
// an error. Fields may be quoted as RFC 4180 has it ("code","luminance_cd_m2"),
// and a UTF-8 byte-order mark before the header is skipped: what a
// spreadsheet's "save as CSV" writes. A code may be read more than once. Every error names the file, the
// line and the rule.
#pragma once

#include <string>
#include <vector>

#include "engine/base/error.h"

namespace catra {

enum class DisplayLayer { kFar, kNear };
const char* display_layer_name(DisplayLayer layer);

struct PhotometerReading {
  int code = 0;
  double luminance_cd_m2 = 0.0;
  int line = 0;  // 1-based line in the file, for reports
};

// The readings of `layer`, in file order. An Error unless they cover at least
// 3 distinct codes (a gamma curve has 3 parameters).
Result<std::vector<PhotometerReading>> read_photometer_csv(const std::string& file, int max_code, DisplayLayer layer);
// The same from text; `label` names the source in messages.
Result<std::vector<PhotometerReading>> parse_photometer_csv(const std::string& text, const std::string& label,
                                                            int max_code, DisplayLayer layer);

}  // namespace catra
