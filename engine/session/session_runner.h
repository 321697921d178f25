// The session loop (architecture.md, "One session, one direction"):
//   Strategy.next() -> Display.present() -> Observer.respond()
//   -> SessionLog.append() (durable) -> Strategy.tell()
// until the strategy finishes or a stopping rule (the response budget) ends it.
// A resumed session first replays its logged trials through the strategy and
// the observer, then goes on exactly as the uninterrupted session would have.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/core/map_set.h"
#include "engine/core/session_parts.h"
#include "engine/procedures/strategy.h"
#include "engine/session/session_log.h"

namespace catra {

struct SessionProgress {
  int responses = 0;
  double session_time_s = 0.0;
};

struct SessionResult {
  MapSet maps;
  std::string stop_reason;  // "finished" | "max-responses" | "max-minutes" | "quit" (the person stopped; resumable)
  int replayed = 0;         // trials taken from the log on resume
};

class SessionRunner {
 public:
  // `log` may be null: a study's sessions keep their trials in memory only.
  SessionRunner(Strategy& strategy, Display& display, Observer& observer, SessionLog* log,
                const SessionOptions& options);

  // Feeds the trials of an interrupted session back in; fails if they do not
  // reproduce (the strategy would have asked something else, or the observer
  // answers differently).
  Status replay(const std::vector<LoggedTrial>& trials);

  // Runs to the end. `on_progress` is called after every answer; `pace_ms`
  // waits that long before each stimulus (a real presenter's pacing; also how
  // tests catch a session mid-way).
  Result<SessionResult> run(const std::function<void(const SessionProgress&)>& on_progress = {}, int pace_ms = 0);

  // The maps as they stand after the trials so far, with response counts and
  // duration (what `run` returns at the end; studies score it at checkpoints).
  MapSet current_maps() const { return finish_maps(strategy_.maps()); }

 private:
  MapSet finish_maps(MapSet maps) const;

  Strategy& strategy_;
  Display& display_;
  Observer& observer_;
  SessionLog* log_;
  SessionOptions options_;
  std::vector<Trial> trials_;
  std::vector<double> planner_ms_;
  int replayed_ = 0;
};

}  // namespace catra
