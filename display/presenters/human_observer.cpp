#include "display/presenters/human_observer.h"

#include <cstdio>
#include <ostream>

#include "display/presenters/key_map.h"

namespace catra {

HumanObserver::HumanObserver(WindowDisplay& display, std::ostream& terminal, bool beep)
    : display_(display), terminal_(terminal), beep_(beep) {}

Status HumanObserver::replay(const Trial& logged) {
  // A person's answers are not re-asked: the log is what they said.
  session_time_s_ = logged.session_time_s;
  last_task_ = logged.presented.stimulus.task;
  return {};
}

bool HumanObserver::confirm_quit() {
  const std::vector<std::string> lines = {"Quit the session?", "Every answer so far is kept;",
                                          "catra screen --resume continues it.", "Y: quit     N: go on"};
  terminal_ << "quit? (Y in the window quits, N goes on)\n" << std::flush;
  for (;;) {
    auto ev = display_.show_text(lines);
    if (!ev.ok()) return true;
    if (ev.value().key == Key::kYes || ev.value().key == Key::kQuit) return true;
    if (ev.value().key == Key::kNo || ev.value().key == Key::kEnter || ev.value().key == Key::kSpace) return false;
  }
}

bool HumanObserver::wait_on_text(const std::vector<std::string>& lines) {
  for (;;) {
    auto ev = display_.show_text(lines);
    if (!ev.ok()) {
      terminal_ << "display: " << ev.error().message << "\n";
      return false;
    }
    const Key k = ev.value().key;
    // P both pauses and resumes (key_map.h), so it also leaves a text screen.
    if (k == Key::kEnter || k == Key::kSpace || k == Key::kPause) return true;
    if (k == Key::kQuit && confirm_quit()) return false;
  }
}

std::optional<KeyEvent> HumanObserver::wait_for_key(double& answer_s, bool& passed) {
  passed = false;
  for (;;) {
    auto ev = display_.show_current();
    if (!ev.ok()) {
      terminal_ << "display: " << ev.error().message << "\n";
      return std::nullopt;
    }
    const KeyEvent e = ev.value();
    answer_s += e.time_s;
    if (e.key == Key::kNone) {
      passed = true;
      return e;
    }
    if (e.key == Key::kPause) {
      terminal_ << "paused\n" << std::flush;
      if (!wait_on_text({"PAUSED", "P, ENTER or SPACE goes on.", "ESC or Q quits (answers are kept)."})) {
        return std::nullopt;
      }
      continue;
    }
    if (e.key == Key::kQuit) {
      if (confirm_quit()) return std::nullopt;
      continue;
    }
    return e;
  }
}

Response HumanObserver::respond(const Presented& presented, int trial_index) {
  Response r;
  const Stimulus& s = presented.stimulus;
  if (!last_task_ || *last_task_ != s.task) {
    const std::vector<std::string> lines = instructions(s.task);
    terminal_ << "\n";
    for (const std::string& l : lines) terminal_ << "  " << l << "\n";
    terminal_ << std::flush;
    if (!wait_on_text(lines)) {
      quit_ = true;
      return r;
    }
    last_task_ = s.task;
  }
  // The operator's running count (flushed before the stimulus goes up).
  terminal_ << "  answer " << trial_index + 1 << ": " << task_name(s.task) << "\n" << std::flush;
  if (s.task == Task::kScan && beep_) {
    std::fputc('\a', stderr);
    std::fflush(stderr);
  }
  double answer_s = 0.0;
  bool passed = false;
  // The first (for psf: the halo strength) answer.
  for (;;) {
    const std::optional<KeyEvent> e = wait_for_key(answer_s, passed);
    if (!e) {
      quit_ = true;
      return r;
    }
    if (passed) {
      if (s.task != Task::kScan) continue;  // only a scan position passes by itself
      r.yes = false;
      break;
    }
    if (s.task == Task::kContrast) {
      if (auto o = orientation_for_key(e->key, s.n_orientations)) {
        r.orientation = *o;
        break;
      }
    } else if (s.task == Task::kPsf) {
      if (auto y = psf_stronger_for_key(e->key)) {
        r.yes = *y;
        break;
      }
    } else if (auto y = yes_for_key(s.task, e->key)) {
      r.yes = *y;
      break;
    }
  }
  if (s.task == Task::kPsf) {
    terminal_ << "  halo " << (r.yes ? "stronger" : "weaker") << "; now wider (RIGHT/6) or narrower (LEFT/4)?\n"
              << std::flush;
    for (;;) {
      const std::optional<KeyEvent> e = wait_for_key(answer_s, passed);
      if (!e) {
        quit_ = true;
        return r;
      }
      if (passed) continue;
      if (auto y = psf_wider_for_key(e->key)) {
        r.yes2 = *y;
        break;
      }
    }
  }
  // A passed scan position costs its dwell (eye-model.md 6); an answer, the
  // time from the frames going up to the key, pauses left out.
  r.response_time_s = passed ? s.dwell_s : answer_s;
  session_time_s_ += r.response_time_s;
  return r;
}

}  // namespace catra
