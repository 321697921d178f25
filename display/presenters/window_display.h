// The display on real screens: each stimulus laid out into frames
// (StimulusLayout) and put up in the GLFW windows of a WindowPresenter. With a
// simulated person it shows each stimulus for one cycle of its slices (to
// watch a session); with a person (HumanObserver) the frames stay up while
// the person answers.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "display/presenters/window_presenter.h"
#include "display/layout/stimulus_layout.h"
#include "engine/core/session_parts.h"

namespace catra {

class WindowDisplay final : public Display {
 public:
  WindowDisplay(StimulusLayout layout, std::unique_ptr<WindowPresenter> presenter, bool for_person);
  Presented present(const Stimulus& stimulus) override;

  // The current stimulus's frames, up until a key, its hold time or the timeout.
  Result<KeyEvent> show_current(double timeout_s = 0.0);
  // A text screen (instructions, pause), up until a key.
  Result<KeyEvent> show_text(const std::vector<std::string>& lines);
  const FrameSet& current() const { return current_; }
  const StimulusLayout& layout() const { return layout_; }
  WindowPresenter& presenter() { return *presenter_; }

 private:
  StimulusLayout layout_;
  std::unique_ptr<WindowPresenter> presenter_;
  bool for_person_;
  FrameSet current_;
};

}  // namespace catra
