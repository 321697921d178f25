// A person at the device's keypad (display/presenters/key_map.h): the frames stay up in
// the windows until an answer key; short instructions come up whenever the
// task changes (on the screen and the operator's terminal); a beep (the
// terminal's bell) marks each new scan position, as in the paper; P pauses
// (the time paused is not the person's response time), Esc or Q quits safely
// after a Y. The engine cannot tell this observer from a simulated one: the
// log is the same, and `catra screen --resume` continues a person's session.
#pragma once

#include <iosfwd>
#include <optional>

#include "display/presenters/window_display.h"
#include "engine/core/session_parts.h"

namespace catra {

class HumanObserver final : public Observer {
 public:
  // `terminal` is the operator's (instructions and prompts); `beep` rings the
  // terminal's bell on each new scan position.
  HumanObserver(WindowDisplay& display, std::ostream& terminal, bool beep = true);
  Response respond(const Presented& presented, int trial_index) override;
  double session_time_s() const override { return session_time_s_; }
  int realignments() const override { return 0; }
  Status replay(const Trial& logged) override;
  bool quit_requested() const override { return quit_; }

 private:
  // Waits on a screen of text for Enter/Space (true), or a confirmed quit (false).
  bool wait_on_text(const std::vector<std::string>& lines);
  // After Esc/Q: true if the person confirms with Y.
  bool confirm_quit();
  // Shows the stimulus until one key this task's step accepts; the time spent
  // paused is left out of `answer_s`.
  std::optional<KeyEvent> wait_for_key(double& answer_s, bool& passed);

  WindowDisplay& display_;
  std::ostream& terminal_;
  bool beep_;
  std::optional<Task> last_task_;
  double session_time_s_ = 0.0;
  bool quit_ = false;
};

}  // namespace catra
