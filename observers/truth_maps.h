// The truth maps of an eye on a prototype (eye-model.md section 5): what a
// perfect session would report. `catra truth` writes them; `catra score`
// compares a session with them.
#pragma once

#include "engine/core/map_set.h"
#include "engine/optics/prototype.h"
#include "observers/eye.h"

namespace catra {

// Every cell whose beam crosses this eye's lens inside its pupil, with all the
// map of section 5, whatever the prototype can measure. `sd` is 0 everywhere.
MapSet truth_maps(const Eye& eye, const Prototype& prototype, double opacity_criterion = 0.2);

// The summary figures of section 5 from a set of cells whose p_opaque is 0 or 1.
MapSummary summarise_opaque_cells(const std::vector<CellMaps>& cells, double pitch_mm);

}  // namespace catra
