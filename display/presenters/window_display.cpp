#include "display/presenters/window_display.h"

#include "display/layout/text_frames.h"

namespace catra {

WindowDisplay::WindowDisplay(StimulusLayout layout, std::unique_ptr<WindowPresenter> presenter, bool for_person)
    : layout_(std::move(layout)), presenter_(std::move(presenter)), for_person_(for_person) {
  CATRA_CHECK(presenter_ != nullptr, "a window display needs its presenter");
}

Presented WindowDisplay::present(const Stimulus& stimulus) {
  Presented shown;
  current_ = layout_.frames(stimulus, &shown);
  if (!for_person_) {
    // One cycle of the slices, at least one display frame.
    const double cycle_s = current_.slices.size() > 1 ? current_.slice_s * current_.slices.size()
                                                      : 1.0 / presenter_->refresh_hz();
    FrameSet once = current_;
    once.hold_s = 0.0;
    auto up = presenter_->show(once, cycle_s);
    CATRA_CHECK(up.ok(), up.ok() ? "" : "the window presenter failed: " + up.error().message);
  }
  return shown;
}

Result<KeyEvent> WindowDisplay::show_current(double timeout_s) { return presenter_->show(current_, timeout_s); }

Result<KeyEvent> WindowDisplay::show_text(const std::vector<std::string>& lines) {
  auto frames = text_frames(layout_.prototype(), lines);
  CATRA_TRY(frames);
  return presenter_->show(frames.value());
}

}  // namespace catra
