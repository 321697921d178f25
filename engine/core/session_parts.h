// The two roles that face the session loop from outside the engine: the display
// (turns a Stimulus into what was really shown) and the observer (a simulated
// person or a human at a keypad; the engine cannot tell them apart).
#pragma once

#include "engine/base/error.h"
#include "engine/core/stimulus.h"

namespace catra {

class Display {
 public:
  virtual ~Display() = default;
  virtual Presented present(const Stimulus& stimulus) = 0;
};

class Observer {
 public:
  virtual ~Observer() = default;
  // Answers trial number `trial_index` (0-based). A simulated observer draws
  // everything it needs for this trial from streams keyed by the index, so that
  // replaying a logged session rebuilds its state exactly.
  virtual Response respond(const Presented& presented, int trial_index) = 0;
  // Session time so far, in seconds (the sum of response times).
  virtual double session_time_s() const = 0;
  // Number of realignments so far.
  virtual int realignments() const = 0;
  // Takes a trial from the log of an interrupted session, as if it had just
  // happened, to rebuild the observer's state. A simulated observer answers it
  // again and fails if its answer differs from the logged one (the log does
  // not belong to this eye, seed or build).
  virtual Status replay(const Trial& logged) = 0;
  // A person asked to stop (a safe quit) instead of answering: the runner
  // drops the answer just returned, logs nothing more and stops, leaving the
  // session open for `--resume`. A simulated observer never asks.
  virtual bool quit_requested() const { return false; }
};

}  // namespace catra
