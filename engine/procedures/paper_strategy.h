// Strategy `paper`: the hierarchical method of the paper (section 3, Figure 4),
// the baseline every other strategy is compared with.
//
//  1. Pupil: widen a ring until it disappears (PupilSearch).
//  2. Scan: an automatic raster over the cells inside the pupil, one answer
//     per position (a pass costs the dwell time, a press a response time).
//     Every cell by default; `scan_points = N` scans an even sub-lattice of
//     about N cells and interpolates linearly between them (the paper's user
//     study, Figure 9b, with 24 points).
//  3. If anything faded, the scan slows down over the faded positions and
//     their neighbours, and the person marks where the dot fades (Figure 4c).
//  4. Brightness matching by adjustment at each marked cell against the clear
//     cell farthest from the marks (Figure 4d), among the cells whose beam
//     stays inside the pupil with a margin of two SDs of its measured radius.
//  5. On a prototype with a programmable near layer: PSF matching by
//     adjusting beta and sigma at each marked cell (Figure 4f), and the
//     contrast test (Figure 4e) where the halo is wider than the fovea; the
//     contrast threshold of the clear lens is measured once through the
//     reference cell.
//
// Where this reads the paper, and where it goes beyond it:
//  - Cells whose beam footprint crosses the measured pupil edge are not
//    scanned (the iris would fade the dot there whatever the lens); they take
//    the values of their nearest scanned neighbours.
//  - The brightness match divides out what the device knows of the two
//    beams: the share of each footprint inside the measured pupil, and the
//    Stiles-Crawford effect at the population rho = 0.05 / mm^2. The paper
//    compares the raw beams; without this the Stiles-Crawford fall-off at a
//    reference near the pupil edge would hide a central cataract entirely.
//  - A cell is opaque when it was marked in the slowed scan and its matched
//    attenuation reaches the opacity criterion (a marked cell not yet matched
//    counts as opaque).
//  - With `screen`, the session ends after the slowed scan: the marks decide
//    cataract_present, and nothing is matched.
//  - The pupil radius is reported in the device's nominal lens frame (the
//    only one it knows); for an eye with the default c and f_e it is the
//    eye's own.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <vector>

#include "engine/core/map_set.h"
#include "engine/optics/prototype.h"
#include "engine/procedures/adjustment_method.h"
#include "engine/procedures/strategy.h"

namespace catra {

class PaperStrategy final : public Strategy {
 public:
  // SD of the attenuation of a cell the scan passed as clear: the fading
  // threshold spans about this much attenuation.
  static constexpr double kUnmarkedAttenuationSd = 0.12;

  // `method` runs each measurement: the paper's adjustment by default; strategy
  // `quest` is this hierarchy with QUEST+ measurements (`name` = "quest").
  PaperStrategy(Prototype prototype, SessionOptions options,
                std::unique_ptr<MeasurementMethod> method = adjustment_method(), std::string name = "paper");

  std::optional<Stimulus> next() override;
  void tell(const Trial& trial) override;
  MapSet maps() const override;

 private:
  enum class Phase { kPupil, kScan, kSlowScan, kBrightness, kPsf, kContrastReference, kContrastCells, kDone };

  struct CellResult {
    std::optional<Estimate> attenuation;
    std::optional<Estimate> beta;
    std::optional<Estimate> sigma_deg;
    std::optional<Estimate> contrast;
    bool halo_wider_than_fovea = false;
  };

  void start_scan();
  void after_scan();
  void after_slow_scan();
  void advance();  // moves to the next phase with work left
  void start_brightness(std::size_t k);
  void start_psf(std::size_t k);
  bool wants(MapKind kind) const { return options_.maps.count(kind) > 0; }
  // What the device knows of a beam: share inside the measured pupil times the
  // population Stiles-Crawford factor.
  double known_transmission(Cell cell) const;
  double radius_of(Cell cell) const;
  Estimate attenuation_from_match(Cell test, double log_ratio, double log_ratio_se) const;

  Prototype prototype_;
  SessionOptions options_;
  double pitch_mm_;
  double beam_radius_mm_;

  std::unique_ptr<MeasurementMethod> method_;
  std::string name_;
  Phase phase_ = Phase::kPupil;
  std::unique_ptr<PupilMeasure> pupil_;
  int stride_ = 1;                       // scan sub-lattice spacing, in cells
  std::vector<Cell> scan_cells_;         // in raster order
  std::size_t scan_pos_ = 0;
  std::set<Cell> faded_;                 // first, automatic pass
  std::vector<Cell> slow_cells_;
  std::set<Cell> marked_;                // the slowed pass
  std::vector<Cell> marked_order_;
  std::optional<Cell> reference_;
  bool reference_is_clear_ = true;

  std::size_t work_pos_ = 0;             // index into marked_order_ / wide_cells_
  std::unique_ptr<MatchMeasure> brightness_;
  std::unique_ptr<PsfMeasure> psf_;
  std::unique_ptr<ContrastMeasure> contrast_;
  std::optional<Estimate> contrast_reference_;
  std::vector<Cell> wide_cells_;
  std::map<Cell, CellResult> results_;
  int trials_told_ = 0;
};

}  // namespace catra
