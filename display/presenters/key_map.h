// The documented key map of a session with a person (README, "Sessions with a
// person"): a numeric keypad or a keyboard, the same meaning on both.
//
//   everywhere   P or keypad .       pause / resume
//                Esc or Q            quit safely (Y confirms, N goes on); the
//                                    session stays open for --resume
//                Enter or Space      go on from an instructions screen
//   pupil        Y or 1              I see the ring
//                N or 3              I do not see it (or only part of it)
//   scan         Space, Enter or 0   the dot faded (press as soon as it does);
//                                    no key: it looks the same (the position
//                                    passes by itself after its dwell)
//   brightness   1 or Left           the first dot after the dark pause is brighter
//                2 or Right          the second is brighter
//   contrast     arrows, or keypad 6 8 4 2 (right up left down) and 9 7 1 3
//                (the diagonals)     the direction the C opens to
//   psf          Up or 8 / Down or 2 the second halo is stronger / weaker, then
//                Right or 6 / Left or 4  it is wider / narrower
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "display/presenters/key.h"
#include "engine/core/task.h"

namespace catra {

// pupil: seen; scan: faded; brightness: the first (test) brighter.
std::optional<bool> yes_for_key(Task task, Key key);
// psf: the first answer (the model's halo stronger) and the second (wider).
std::optional<bool> psf_stronger_for_key(Key key);
std::optional<bool> psf_wider_for_key(Key key);
// contrast: the orientation (0 .. n-1, angle 360 k / n counter-clockwise from
// the right) a key points to, the nearest of the n; none for other keys.
std::optional<int> orientation_for_key(Key key, int n_orientations);

// The short instructions of a task, a few lines for the screen and the
// operator's terminal.
std::vector<std::string> instructions(Task task);

}  // namespace catra
