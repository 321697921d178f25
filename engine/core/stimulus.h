// What the planner asks for (`Stimulus`), what the display really showed
// (`Presented`), what the person answered (`Response`), and the three together
// (`Trial`): the values that travel one way round the session loop
// (architecture.md, "One session, one direction").
//
// Positions are on the lens plane, in mm, in the device's nominal frame: the
// frame in which cell (i, j) is at (i, j) * pitch (prototypes.md). Luminances
// are relative to the layer's full white, in linear light (eye-model.md 1).
#pragma once

#include <glm/vec2.hpp>

#include "engine/core/task.h"

namespace catra {

// A lattice cell (i, j); its nominal centre is (i, j) * pitch_mm.
struct Cell {
  int i = 0;
  int j = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
  friend auto operator<=>(const Cell&, const Cell&) = default;
};

// contrast: whose threshold a trial measures. The clear lens's C0 (the
// paper's section 3.3, shown through a clear cell) or the cell's own; logged
// with the trial, so that reading an answer back (tell(), a resumed session)
// needs nothing the strategy remembers from planning it. kUnstated: a log
// written before catra recorded it.
enum class ContrastTarget { kUnstated, kCell, kClearLens };

struct Stimulus {
  Task task = Task::kScan;

  // pupil: a ring of beams at this nominal lens radius.
  double ring_radius_mm = 0.0;

  // scan, brightness (the test), contrast, psf (the real stimulus): one dot.
  Cell cell;
  int dot_radius_px = 0;  // a dot of radius k pixels (eye-model.md 4); 0 = one pixel
  double luminance_rel = 1.0;

  // brightness: the reference dot that alternates with the test.
  // psf: the clear cell the model pattern is shown through.
  Cell reference_cell;
  double reference_luminance_rel = 1.0;

  // scan: an automatic scan position that passes by itself after this dwell
  // time when the person does not press (eye-model.md 6).
  double dwell_s = 0.5;
  // scan: a catch trial (strategy bayes, BayesOptions::catch_every), asked
  // to check the person rather than the lens: a dot at a cell believed clear
  // (a "faded" answer is a false positive) or one beyond the pupil's edge,
  // which the iris blocks (a "clear" answer is a false negative). Logged as
  // "catch_trial": true; absent otherwise.
  bool catch_trial = false;

  // contrast: Landolt C at this display contrast, opening at `orientation`
  // (0 .. n_orientations-1).
  double contrast = 0.0;
  int orientation = 0;
  int n_orientations = 4;
  ContrastTarget contrast_target = ContrastTarget::kUnstated;

  // psf: the model pattern beta' g(sigma') + (1 - beta') box (the paper's Eq. 3).
  double model_beta = 0.0;
  double model_sigma_deg = 0.0;
};

// What was shown. `stimulus` holds the values as displayed (the quantised
// luminance, the cell of the pixel really lit); the lens positions are those
// that pixel reaches in the device's nominal frame.
struct Presented {
  Stimulus stimulus;
  glm::dvec2 lens_xy_mm{0.0, 0.0};
  glm::dvec2 reference_lens_xy_mm{0.0, 0.0};
  double beam_radius_mm = 0.0;            // footprint radius of the test dot
  double reference_beam_radius_mm = 0.0;  // and of the reference dot
};

// The answer. Which fields mean something depends on the task:
// pupil: `yes` = seen; scan: `yes` = faded; brightness: `yes` = test brighter;
// psf: `yes` = halo stronger, `yes2` = halo wider; contrast: `orientation`.
struct Response {
  bool yes = false;
  bool yes2 = false;
  int orientation = 0;
  double response_time_s = 0.0;  // what this answer cost the person
  bool realigned = false;        // the person re-centred before answering
};

struct Trial {
  int index = 0;  // 0-based position in the session
  Presented presented;
  Response response;
  double session_time_s = 0.0;  // simulated session time after this answer
};

}  // namespace catra
