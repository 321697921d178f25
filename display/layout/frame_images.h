// Frames as pictures (OpenImageIO): one PNG per layer and slice holding the
// code values exactly (8-bit PNG up to 8 bits, 16-bit above), read back the
// same way for the reference-image tests; and a contact sheet for people: for
// each stimulus, every slice's layers cropped round the optical axis,
// magnified without interpolation and labelled.
#pragma once

#include <string>
#include <vector>

#include "display/layout/frames.h"
#include "display/layout/stimulus_layout.h"
#include "engine/base/error.h"

namespace catra {

Status write_layer_png(const LayerImage& layer, int bit_depth, const std::string& path);
Result<LayerImage> read_layer_png(const std::string& path);

// Writes DIR/STEM-sliceK-far.png (and -near.png on a programmable near
// layer) for every slice; returns the paths written.
Result<std::vector<std::string>> write_frame_pngs(const FrameSet& frames, const std::string& dir, const std::string& stem);

// One row of a contact sheet: a stimulus's frames and a caption.
struct SheetRow {
  std::string caption;
  FrameSet frames;
};
Status write_contact_sheet(const StimulusLayout& layout, const std::vector<SheetRow>& rows, const std::string& path);

}  // namespace catra
