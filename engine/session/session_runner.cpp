#include "engine/session/session_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "engine/session/trial_json.h"

namespace catra {

SessionRunner::SessionRunner(Strategy& strategy, Display& display, Observer& observer, SessionLog* log,
                             const SessionOptions& options)
    : strategy_(strategy), display_(display), observer_(observer), log_(log), options_(options) {}

Status SessionRunner::replay(const std::vector<LoggedTrial>& logged) {
  for (const LoggedTrial& lt : logged) {
    const std::optional<Stimulus> asked = strategy_.next();
    if (!asked) return Error{(log_ ? log_->path() : std::string("session")) + ": trial " + std::to_string(lt.trial.index) + " is logged, but the strategy had finished before it"};
    const Presented shown = display_.present(*asked);
    if (!same_stimulus(shown.stimulus, lt.trial.presented.stimulus)) {
      return Error{(log_ ? log_->path() : std::string("session")) + ": trial " + std::to_string(lt.trial.index) +
                   " does not match what the strategy asks now (was the log written by another catra version?)"};
    }
    CATRA_TRY(observer_.replay(lt.trial));
    strategy_.tell(lt.trial);
    trials_.push_back(lt.trial);
    planner_ms_.push_back(lt.planner_ms);
    ++replayed_;
  }
  return {};
}

Result<SessionResult> SessionRunner::run(const std::function<void(const SessionProgress&)>& on_progress, int pace_ms) {
  SessionResult result;
  result.stop_reason = "finished";
  for (;;) {
    if (options_.max_responses && static_cast<int>(trials_.size()) >= *options_.max_responses) {
      result.stop_reason = "max-responses";
      break;
    }
    if (options_.max_minutes && !trials_.empty() && trials_.back().session_time_s >= *options_.max_minutes * 60.0) {
      result.stop_reason = "max-minutes";
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<Stimulus> asked = strategy_.next();
    const double planner_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!asked) break;
    if (pace_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(pace_ms));
    Trial trial;
    trial.index = static_cast<int>(trials_.size());
    trial.presented = display_.present(*asked);
    trial.response = observer_.respond(trial.presented, trial.index);
    if (observer_.quit_requested()) {
      // Everything answered so far is in the log; the session stays open.
      result.stop_reason = "quit";
      break;
    }
    trial.session_time_s = observer_.session_time_s();
    // Durable before anything else happens (architecture.md).
    if (log_) CATRA_TRY(log_->append(trial, planner_ms));
    strategy_.tell(trial);
    trials_.push_back(trial);
    planner_ms_.push_back(planner_ms);
    if (on_progress) on_progress(SessionProgress{static_cast<int>(trials_.size()), trial.session_time_s});
  }
  if (log_ && result.stop_reason != "quit") CATRA_TRY(log_->mark_finished(result.stop_reason));
  result.maps = finish_maps(strategy_.maps());
  // The strategy's own reason when it stopped itself; the budget's otherwise.
  if (result.stop_reason != "finished" || result.maps.stop_reason.empty()) result.maps.stop_reason = result.stop_reason;
  result.replayed = replayed_;
  return result;
}

MapSet SessionRunner::finish_maps(MapSet m) const {
  std::map<std::string, int> responses;
  for (Task t : kAllTasks) responses[task_name(t)] = 0;
  int realigned = 0;
  for (const Trial& t : trials_) {
    ++responses[task_name(t.presented.stimulus.task)];
    realigned += t.response.realigned;
  }
  m.responses = responses;
  m.seed = options_.seed;  // the session's; the strategy only ever had a seed derived from it
  if (m.summary.cataract_outcome.empty()) m.summary.cataract_outcome = cataract_outcome_for(m.summary.cataract_p);
  m.realignments = realigned;
  m.duration_s = trials_.empty() ? 0.0 : trials_.back().session_time_s;
  if (!planner_ms_.empty()) {
    std::vector<double> v = planner_ms_;
    std::sort(v.begin(), v.end());
    PlannerTiming p;
    double sum = 0.0;
    for (double x : v) sum += x;
    p.mean_ms = sum / v.size();
    p.p95_ms = v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * v.size())) - 1)];
    p.max_ms = v.back();
    m.planner_ms = p;
  }
  return m;
}

}  // namespace catra
