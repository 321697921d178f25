// A person's session without a person: a scripted fake window presenter
// answers each show() with the next key of a script, and the HumanObserver
// turns the keys into Responses through the documented key map
// (display/presenters/key_map.h). The fake records what it was given to show, so a test
// can tell an instructions screen from a stimulus.
#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "display/presenters/human_observer.h"
#include "display/presenters/key_map.h"
#include "display/presenters/key.h"
#include "display/layout/stimulus_layout.h"
#include "display/layout/text_frames.h"
#include "display/presenters/window_display.h"
#include "engine/core/version.h"
#include "engine/procedures/strategy.h"
#include "engine/session/options_json.h"
#include "engine/session/session_log.h"
#include "engine/session/session_runner.h"
#include "engine/session/trial_json.h"
#include "tests/test_support.h"

namespace catra {
namespace {

// The keys a person presses: each show() of the fake window takes the next
// one. `after_s` is the time from the frames going up to the key.
class KeyScript {
 public:
  KeyScript& press(Key key, double after_s = 0.25) {
    keys_.push_back(KeyEvent{key, after_s});
    return *this;
  }
  // Enter on an instructions screen, after reading it for a while (time that
  // is not part of any answer).
  KeyScript& begin() { return press(Key::kEnter, 3.0); }
  // No key: an automatic scan position passes by itself after its hold time
  // (the fake presenter reports the time the hold took).
  KeyScript& wait_out() { return press(Key::kNone, 0.0); }
  const std::deque<KeyEvent>& keys() const { return keys_; }

 private:
  std::deque<KeyEvent> keys_;
};

// Answers one show(): a key, or nothing when the person has no more keys
// (the fake's show() then fails, as a closed display would).
using Person = std::function<std::optional<KeyEvent>(const FrameSet& shown)>;

class FakeWindow final : public WindowPresenter {
 public:
  FakeWindow(Person person, bool keep_frames) : person_(std::move(person)), keep_frames_(keep_frames) {}

  Result<KeyEvent> show(const FrameSet& frames, double timeout_s) override {
    if (frames.slices.empty()) return Error{"fake window: a FrameSet without slices"};
    last_ = frames.slices.front();
    if (keep_frames_) shown_.push_back(frames);
    ++shows_;
    std::optional<KeyEvent> e = person_(frames);
    if (!e) {
      ran_out_ = true;
      return Error{"fake window: the key script has run out"};
    }
    if (e->key == Key::kNone) {
      // A real presenter returns no key only when the hold time or the
      // timeout passes, in whole display frames.
      const double waited_s = frames.hold_s > 0.0 ? frames.hold_s : timeout_s;
      if (!(waited_s > 0.0)) {
        ADD_FAILURE() << "the script waits out frames that stay up until a key";
        return Error{"fake window: no key on frames without a hold time"};
      }
      e->time_s = std::ceil(waited_s * refresh_hz() - 1e-9) / refresh_hz();
    }
    frames_shown_ = std::max(1L, std::lround(e->time_s * refresh_hz()));
    return *e;
  }
  Result<FrameSlice> read_back() override { return last_; }
  double refresh_hz() const override { return 60.0; }
  long frames_shown() const override { return frames_shown_; }

  const std::vector<FrameSet>& shown() const { return shown_; }
  // Starts a new record of what is shown.
  void forget_shown() {
    shown_.clear();
    ran_out_ = false;
  }
  // Whether a show() found no key left since forget_shown().
  bool ran_out() const { return ran_out_; }
  int shows() const { return shows_; }

 private:
  Person person_;
  bool keep_frames_;
  std::vector<FrameSet> shown_;
  FrameSlice last_;
  long frames_shown_ = 0;
  int shows_ = 0;
  bool ran_out_ = false;
};

// What one show() put up, as a person would name it.
enum class Screen {
  kInstructions,  // the instructions of the task being asked
  kStimulus,      // the stimulus's frames
  kText,          // another text screen (pause, "quit?")
  kUnknown,
};

std::string screen_name(Screen s) {
  switch (s) {
    case Screen::kInstructions: return "instructions";
    case Screen::kStimulus: return "stimulus";
    case Screen::kText: return "text";
    case Screen::kUnknown: return "unknown";
  }
  return "?";
}

// So that a failing comparison names the screens.
void PrintTo(Screen s, std::ostream* os) { *os << screen_name(s); }

int lit_pixels(const LayerImage& layer) {
  int n = 0;
  for (std::uint16_t c : layer.codes) n += c > 0;
  return n;
}

// A text screen is one slice, its text in the layer a person can read: the
// near layer on a dual-LCD prototype (the far layer white behind it), the far
// layer on a pinhole-mask prototype (text_frames.h).
bool is_text_screen(const Prototype& p, const FrameSet& f) {
  if (f.slices.size() != 1) return false;
  const FrameSlice& s = f.slices.front();
  const int white = (1 << p.bit_depth) - 1;
  if (p.near_layer == NearLayer::kLcd) {
    if (!s.near) return false;
    for (std::uint16_t c : s.far.codes) {
      if (c != white) return false;
    }
    const int lit = lit_pixels(*s.near);
    return lit > 100 && lit < static_cast<int>(s.near->codes.size()) / 2;
  }
  const int lit = lit_pixels(s.far);
  return !s.near && lit > 100 && lit < static_cast<int>(s.far.codes.size()) / 2;
}

// A HumanObserver at a fake window on one prototype.
class Rig {
 public:
  // With a script: each answer() takes the keys it is given.
  explicit Rig(const std::string& prototype) : Rig(prototype, Person{}, /*keep_frames=*/true) {}
  // With a person who decides every key (a whole session).
  Rig(const std::string& prototype, Person person, bool keep_frames)
      : proto_(*builtin_prototype(prototype)),
        display_(StimulusLayout(proto_), make_window(std::move(person), keep_frames), /*for_person=*/true),
        observer_(display_, terminal_, /*beep=*/false) {}

  // Presents `s`, lets the observer answer it with `keys`, and records what
  // was shown meanwhile (screens()). Every key of the script must be used.
  Response answer(const Stimulus& s, const KeyScript& keys) {
    script_ = keys.keys();
    window_->forget_shown();
    const Presented presented = display_.present(s);
    const Response r = observer_.respond(presented, trial_index_++);
    EXPECT_TRUE(script_.empty()) << script_.size() << " scripted keys were not used";
    EXPECT_FALSE(window_->ran_out()) << "the observer waited for more keys than the script has";
    screens_.clear();
    for (const FrameSet& f : window_->shown()) screens_.push_back(classify(f, s.task));
    return r;
  }

  // The screens the last answer() put up, in order.
  const std::vector<Screen>& screens() const { return screens_; }
  std::string terminal() const { return terminal_.str(); }
  HumanObserver& observer() { return observer_; }
  WindowDisplay& display() { return display_; }
  const FakeWindow& window() const { return *window_; }
  const Prototype& prototype() const { return proto_; }
  // Whether frames are the current stimulus's.
  bool is_stimulus(const FrameSet& f) const {
    return f.slices == display_.current().slices && f.hold_s == display_.current().hold_s;
  }

 private:
  std::unique_ptr<WindowPresenter> make_window(Person person, bool keep_frames) {
    if (!person) {
      person = [this](const FrameSet&) -> std::optional<KeyEvent> {
        if (script_.empty()) return std::nullopt;
        const KeyEvent e = script_.front();
        script_.pop_front();
        return e;
      };
    }
    auto w = std::make_unique<FakeWindow>(std::move(person), keep_frames);
    window_ = w.get();
    return w;
  }

  Screen classify(const FrameSet& f, Task task) const {
    if (is_stimulus(f)) return Screen::kStimulus;
    const Result<FrameSet> instructions_screen = text_frames(proto_, instructions(task));
    if (instructions_screen.ok() && f.slices == instructions_screen.value().slices) return Screen::kInstructions;
    if (is_text_screen(proto_, f)) return Screen::kText;
    return Screen::kUnknown;
  }

  Prototype proto_;
  FakeWindow* window_ = nullptr;
  std::deque<KeyEvent> script_;
  std::ostringstream terminal_;
  WindowDisplay display_;
  HumanObserver observer_;
  std::vector<Screen> screens_;
  int trial_index_ = 0;
};

// Stimuli of each task that fit every built-in prototype's layers.
Stimulus pupil() {
  Stimulus s;
  s.task = Task::kPupil;
  s.ring_radius_mm = 2.0;
  return s;
}

Stimulus scan(double dwell_s = 0.5) {
  Stimulus s;
  s.task = Task::kScan;
  s.cell = Cell{1, -2};
  s.dwell_s = dwell_s;
  return s;
}

Stimulus brightness() {
  Stimulus s;
  s.task = Task::kBrightness;
  s.cell = Cell{2, 1};
  s.luminance_rel = 0.5;
  s.reference_cell = Cell{-2, 1};
  s.reference_luminance_rel = 0.7;
  return s;
}

Stimulus contrast(int n_orientations) {
  Stimulus s;
  s.task = Task::kContrast;
  s.cell = Cell{1, 1};
  s.contrast = 0.3;
  s.n_orientations = n_orientations;
  s.orientation = 1;
  return s;
}

Stimulus psf() {
  Stimulus s;
  s.task = Task::kPsf;
  s.cell = Cell{2, 0};
  s.reference_cell = Cell{0, 0};
  s.model_beta = 0.3;
  s.model_sigma_deg = 1.0;
  return s;
}

using S = Screen;

// ---------------------------------------------------------------------------
// Instructions

TEST(HumanObserver, InstructionsComeUpWhenATaskBeginsAndWaitForEnterOrSpace) {
  Rig rig("phone");
  // Keys other than Enter/Space on an instructions screen are ignored; the
  // time spent reading is no part of the answer.
  Response r = rig.answer(pupil(), KeyScript()
                                       .press(Key::kDigit1, 1.0)
                                       .press(Key::kYes, 1.0)
                                       .press(Key::kEnter, 3.0)
                                       .press(Key::kYes, 0.75));
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kInstructions, S::kInstructions, S::kStimulus}));
  EXPECT_TRUE(r.yes);
  EXPECT_DOUBLE_EQ(r.response_time_s, 0.75);

  // The same task again: straight to the stimulus.
  r = rig.answer(pupil(), KeyScript().press(Key::kNo, 0.5));
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kStimulus}));
  EXPECT_FALSE(r.yes);

  // A new task: its instructions, dismissed with Space this time.
  r = rig.answer(scan(), KeyScript().press(Key::kSpace, 2.0).press(Key::kSpace, 0.25));
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kStimulus}));
  EXPECT_TRUE(r.yes);
  EXPECT_DOUBLE_EQ(r.response_time_s, 0.25);

  // Back to the pupil: a change of task, so its instructions once more.
  r = rig.answer(pupil(), KeyScript().begin().press(Key::kYes, 0.5));
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kStimulus}));

  // Session time is the sum of the answers' times only.
  EXPECT_DOUBLE_EQ(rig.observer().session_time_s(), 0.75 + 0.5 + 0.25 + 0.5);
  // The operator's terminal shows the same instructions.
  const std::string t = rig.terminal();
  EXPECT_NE(t.find("  PUPIL\n"), std::string::npos) << t;
  EXPECT_NE(t.find("  SCAN\n"), std::string::npos) << t;
  EXPECT_NE(t.find("  ENTER or SPACE to begin.\n"), std::string::npos) << t;
}

TEST(HumanObserver, InstructionsAreTextInTheLayerAPersonReads) {
  // dual_lcd: the near layer (in focus), the far layer white behind it.
  {
    Rig rig("dual_lcd");
    rig.answer(contrast(4), KeyScript().begin().press(Key::kUp));
    ASSERT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kStimulus}));
    const FrameSet& screen = rig.window().shown().front();
    ASSERT_EQ(screen.slices.size(), 1u);
    ASSERT_TRUE(screen.slices[0].near.has_value());
    EXPECT_TRUE(is_text_screen(rig.prototype(), screen));
    EXPECT_GT(lit_pixels(*screen.slices[0].near), 100);
  }
  // phone (a pinhole mask): the far layer, no near layer.
  {
    Rig rig("phone");
    rig.answer(scan(), KeyScript().begin().press(Key::kSpace));
    ASSERT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kStimulus}));
    const FrameSet& screen = rig.window().shown().front();
    ASSERT_EQ(screen.slices.size(), 1u);
    EXPECT_FALSE(screen.slices[0].near.has_value());
    EXPECT_TRUE(is_text_screen(rig.prototype(), screen));
  }
}

// ---------------------------------------------------------------------------
// The answer keys of each task (display/presenters/key_map.h)

TEST(HumanObserver, PupilYOr1IsSeenNOr3IsNot) {
  Rig rig("phone");
  rig.answer(pupil(), KeyScript().begin().press(Key::kYes));
  struct Case {
    Key key;
    bool seen;
  };
  for (const Case c : {Case{Key::kYes, true}, Case{Key::kDigit1, true}, Case{Key::kNo, false},
                       Case{Key::kDigit3, false}}) {
    const Response r = rig.answer(pupil(), KeyScript().press(c.key, 0.5));
    EXPECT_EQ(r.yes, c.seen) << "key " << static_cast<int>(c.key);
    EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kStimulus}));
  }
  // Other keys do not answer: the stimulus stays up, and the answer's time is
  // that of every show that led to it.
  const Response r = rig.answer(pupil(), KeyScript()
                                             .press(Key::kDigit2, 0.5)
                                             .press(Key::kSpace, 0.25)
                                             .press(Key::kLeft, 0.125)
                                             .press(Key::kDigit3, 1.0));
  EXPECT_FALSE(r.yes);
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kStimulus, S::kStimulus, S::kStimulus, S::kStimulus}));
  EXPECT_DOUBLE_EQ(r.response_time_s, 0.5 + 0.25 + 0.125 + 1.0);
}

TEST(HumanObserver, ScanPassesByItselfAsNotFadedAfterItsDwell) {
  Rig rig("phone");
  // 0.61 s is 36.6 display frames at 60 Hz: the presenter's hold ends after
  // 37 frames, but the position costs its dwell (eye-model.md 6).
  const Response passed = rig.answer(scan(0.61), KeyScript().begin().wait_out());
  EXPECT_FALSE(passed.yes);
  EXPECT_EQ(passed.response_time_s, 0.61);
  EXPECT_EQ(rig.window().frames_shown(), 37);
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kStimulus}));
  EXPECT_EQ(rig.window().shown().back().hold_s, 0.61);
}

TEST(HumanObserver, ScanSpaceEnterOr0IsFadedAtTheKeysTime) {
  Rig rig("phone");
  rig.answer(scan(), KeyScript().begin().wait_out());
  for (const Key k : {Key::kSpace, Key::kEnter, Key::kDigit0}) {
    const Response r = rig.answer(scan(0.75), KeyScript().press(k, 0.375));
    EXPECT_TRUE(r.yes) << "key " << static_cast<int>(k);
    EXPECT_DOUBLE_EQ(r.response_time_s, 0.375);
  }
}

TEST(HumanObserver, BrightnessOneOrLeftIsTheFirstBrighter) {
  Rig rig("phone");
  struct Case {
    Key key;
    bool first_brighter;
  };
  bool first = true;
  for (const Case c : {Case{Key::kDigit1, true}, Case{Key::kLeft, true}, Case{Key::kDigit2, false},
                       Case{Key::kRight, false}}) {
    KeyScript keys;
    if (first) keys.begin();
    first = false;
    // Up is no brightness answer: the pair goes on alternating.
    const Response r = rig.answer(brightness(), keys.press(Key::kUp, 0.5).press(c.key, 0.75));
    EXPECT_EQ(r.yes, c.first_brighter) << "key " << static_cast<int>(c.key);
    EXPECT_DOUBLE_EQ(r.response_time_s, 1.25);
    EXPECT_EQ(rig.screens().back(), S::kStimulus);
    EXPECT_EQ(rig.window().shown().back().slices.size(), 3u);  // test, reference, dark gap
  }
}

TEST(HumanObserver, ContrastArrowsAndKeypadGiveTheOpeningOfFour) {
  Rig rig("dual_lcd");
  struct Case {
    Key key;
    int orientation;
  };
  bool first = true;
  for (const Case c : {Case{Key::kRight, 0}, Case{Key::kUp, 1}, Case{Key::kLeft, 2}, Case{Key::kDown, 3},
                       Case{Key::kDigit6, 0}, Case{Key::kDigit8, 1}, Case{Key::kDigit4, 2},
                       Case{Key::kDigit2, 3}}) {
    KeyScript keys;
    if (first) keys.begin();
    first = false;
    const Response r = rig.answer(contrast(4), keys.press(c.key, 0.5));
    EXPECT_EQ(r.orientation, c.orientation) << "key " << static_cast<int>(c.key);
  }
  // A diagonal lies between two of four openings: ignored.
  const Response r = rig.answer(
      contrast(4), KeyScript().press(Key::kDigit9, 0.5).press(Key::kDigit7, 0.25).press(Key::kLeft, 0.75));
  EXPECT_EQ(r.orientation, 2);
  EXPECT_DOUBLE_EQ(r.response_time_s, 1.5);
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kStimulus, S::kStimulus, S::kStimulus}));
}

TEST(HumanObserver, ContrastDiagonalsCountWithEightOpenings) {
  Rig rig("dual_lcd");
  struct Case {
    Key key;
    int orientation;
  };
  bool first = true;
  for (const Case c : {Case{Key::kRight, 0}, Case{Key::kDigit9, 1}, Case{Key::kUp, 2}, Case{Key::kDigit7, 3},
                       Case{Key::kLeft, 4}, Case{Key::kDigit1, 5}, Case{Key::kDown, 6}, Case{Key::kDigit3, 7}}) {
    KeyScript keys;
    if (first) keys.begin();
    first = false;
    const Response r = rig.answer(contrast(8), keys.press(c.key, 0.5));
    EXPECT_EQ(r.orientation, c.orientation) << "key " << static_cast<int>(c.key);
    EXPECT_EQ(rig.screens().back(), S::kStimulus);
  }
}

TEST(HumanObserver, PsfAnswersStrongerThenWider) {
  Rig rig("dual_lcd");
  // Right is no strength answer and Up no width answer: both ignored. The
  // answer's time is the sum over the four shows.
  Response r = rig.answer(psf(), KeyScript()
                                     .begin()
                                     .press(Key::kRight, 0.25)
                                     .press(Key::kUp, 0.5)
                                     .press(Key::kUp, 0.125)
                                     .press(Key::kRight, 0.75));
  EXPECT_TRUE(r.yes);
  EXPECT_TRUE(r.yes2);
  EXPECT_DOUBLE_EQ(r.response_time_s, 0.25 + 0.5 + 0.125 + 0.75);
  EXPECT_EQ(rig.screens(),
            (std::vector<Screen>{S::kInstructions, S::kStimulus, S::kStimulus, S::kStimulus, S::kStimulus}));
  EXPECT_NE(rig.terminal().find("halo stronger; now wider"), std::string::npos) << rig.terminal();

  r = rig.answer(psf(), KeyScript().press(Key::kDown, 0.5).press(Key::kLeft, 0.5));
  EXPECT_FALSE(r.yes);
  EXPECT_FALSE(r.yes2);
  EXPECT_DOUBLE_EQ(r.response_time_s, 1.0);
  EXPECT_NE(rig.terminal().find("halo weaker; now wider"), std::string::npos) << rig.terminal();

  r = rig.answer(psf(), KeyScript().press(Key::kDigit8, 0.5).press(Key::kDigit4, 0.5));
  EXPECT_TRUE(r.yes);
  EXPECT_FALSE(r.yes2);
  r = rig.answer(psf(), KeyScript().press(Key::kDigit2, 0.5).press(Key::kDigit6, 0.5));
  EXPECT_FALSE(r.yes);
  EXPECT_TRUE(r.yes2);
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kStimulus, S::kStimulus}));
}

// ---------------------------------------------------------------------------
// Pause and quit

TEST(HumanObserver, PauseTimeIsNotPartOfTheAnswer) {
  Rig rig("phone");
  // P after 0.5 s; the pause screen stays up 20 s (a key that means nothing
  // there is ignored); then the answer 0.25 s after the stimulus returns.
  const Response r = rig.answer(pupil(), KeyScript()
                                             .begin()
                                             .press(Key::kPause, 0.5)
                                             .press(Key::kDigit5, 4.0)
                                             .press(Key::kEnter, 20.0)
                                             .press(Key::kYes, 0.25));
  EXPECT_TRUE(r.yes);
  EXPECT_DOUBLE_EQ(r.response_time_s, 0.75);
  EXPECT_DOUBLE_EQ(rig.observer().session_time_s(), 0.75);
  EXPECT_EQ(rig.screens(),
            (std::vector<Screen>{S::kInstructions, S::kStimulus, S::kText, S::kText, S::kStimulus}));
  EXPECT_NE(rig.terminal().find("paused\n"), std::string::npos) << rig.terminal();
  EXPECT_FALSE(rig.observer().quit_requested());
}

// The pause screen says "P, ENTER or SPACE goes on." and the key map
// (display/presenters/key_map.h) has P as "pause / resume": P ends the pause.
TEST(HumanObserver, PauseEndsWithPAsTheScreenSays) {
  Rig rig("phone");
  const Response r = rig.answer(pupil(), KeyScript()
                                             .begin()
                                             .press(Key::kPause, 0.5)
                                             .press(Key::kPause, 10.0)
                                             .press(Key::kNo, 0.25));
  EXPECT_FALSE(r.yes);
  EXPECT_DOUBLE_EQ(r.response_time_s, 0.75);
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kStimulus, S::kText, S::kStimulus}));
}

TEST(HumanObserver, QuitConfirmedWithYStopsTheSession) {
  Rig rig("phone");
  rig.answer(pupil(), KeyScript().begin().press(Key::kYes, 0.5));
  ASSERT_FALSE(rig.observer().quit_requested());
  rig.answer(pupil(), KeyScript().press(Key::kQuit, 0.5).press(Key::kYes, 2.0));
  EXPECT_TRUE(rig.observer().quit_requested());
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kStimulus, S::kText}));
  EXPECT_NE(rig.terminal().find("quit?"), std::string::npos) << rig.terminal();
  // A quit is no answer: the session time is that of the answers before it.
  EXPECT_DOUBLE_EQ(rig.observer().session_time_s(), 0.5);
}

TEST(HumanObserver, QuitDeclinedWithNGoesOn) {
  Rig rig("phone");
  const Response r = rig.answer(pupil(), KeyScript()
                                             .begin()
                                             .press(Key::kQuit, 0.5)
                                             .press(Key::kNo, 2.0)
                                             .press(Key::kDigit1, 0.25));
  EXPECT_FALSE(rig.observer().quit_requested());
  EXPECT_TRUE(r.yes);
  // The "quit?" screen's time is left out, as a pause's is.
  EXPECT_DOUBLE_EQ(r.response_time_s, 0.75);
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kStimulus, S::kText, S::kStimulus}));
}

TEST(HumanObserver, QuitFromTheInstructions) {
  Rig rig("dual_lcd");
  rig.answer(psf(), KeyScript().press(Key::kQuit, 1.0).press(Key::kYes, 1.0));
  EXPECT_TRUE(rig.observer().quit_requested());
  EXPECT_EQ(rig.screens(), (std::vector<Screen>{S::kInstructions, S::kText}));
  EXPECT_DOUBLE_EQ(rig.observer().session_time_s(), 0.0);
}

// ---------------------------------------------------------------------------
// A whole session through the SessionRunner

// A person who answers by a fixed rule, so that two sessions with the rule
// agree: Enter on every text screen; the k-th stimulus (counted from
// `first_answer`, one show each on the phone) answered by its task; at
// `quit_at`, Esc and then Y on the "quit?" screen.
class RulePerson {
 public:
  RulePerson(int first_answer, std::optional<int> quit_at) : k_(first_answer), quit_at_(quit_at) {}

  std::optional<KeyEvent> operator()(const Rig& rig, const FrameSet& shown) {
    if (!rig.is_stimulus(shown)) {
      if (quitting_) return KeyEvent{Key::kYes, 1.0};
      return KeyEvent{Key::kEnter, 2.0};
    }
    const int k = k_++;
    if (quit_at_ && k == *quit_at_) {
      quitting_ = true;
      return KeyEvent{Key::kQuit, 0.5};
    }
    const double t = 0.25 + 0.125 * (k % 5);
    switch (shown.task) {
      case Task::kPupil: return KeyEvent{k % 3 == 2 ? Key::kNo : Key::kYes, t};
      case Task::kScan: return KeyEvent{k % 4 == 0 ? Key::kSpace : Key::kNone, t};
      case Task::kBrightness: return KeyEvent{k % 2 ? Key::kLeft : Key::kRight, t};
      case Task::kContrast:
      case Task::kPsf: break;
    }
    ADD_FAILURE() << "the phone asked a " << task_name(shown.task) << " question";
    return std::nullopt;
  }

 private:
  int k_;
  std::optional<int> quit_at_;
  bool quitting_ = false;
};

// A person at a fake window, answering by a rule.
struct PersonSession {
  PersonSession(RulePerson rule)
      : person(std::move(rule)),
        rig("phone", [this](const FrameSet& f) { return person(rig, f); }, /*keep_frames=*/false) {}
  RulePerson person;
  Rig rig;
};

// A whole paper session on the phone: pupil, a short scan, brightness.
SessionOptions phone_options() {
  SessionOptions o;
  o.strategy = "paper";
  o.seed = 5;
  o.maps = measurable_maps(*builtin_prototype("phone"));
  o.scan_points = 10;  // a short scan, so that the brightness test comes soon
  return o;
}

std::unique_ptr<SessionLog> create_log(const std::string& path, const SessionOptions& options) {
  const Prototype p = *builtin_prototype("phone");
  SessionRecord r;
  r.options_json = options_to_json(options).dump();
  r.seed = options.seed;
  r.prototype_name = p.name;
  r.prototype_toml = prototype_to_toml(p);
  r.eye_label = "person";
  r.observer = "human";
  r.software_version = kSoftwareVersion;
  auto log = SessionLog::create(path, r);
  EXPECT_TRUE(log.ok()) << (log.ok() ? "" : log.error().message);
  return log.ok() ? std::move(log).value() : nullptr;
}

std::vector<std::string> logged_trials(const SessionLog& log) {
  std::vector<std::string> out;
  auto trials = log.trials();
  EXPECT_TRUE(trials.ok()) << (trials.ok() ? "" : trials.error().message);
  if (!trials.ok()) return out;
  for (const LoggedTrial& lt : trials.value()) out.push_back(trial_to_json(lt.trial).dump());
  return out;
}

TEST(HumanObserverSession, QuitLeavesTheLogOpenAndResumeAsksWhatTheUninterruptedSessionWould) {
  constexpr int kQuitAt = 18;  // answers logged before the quit, in the middle of the scan
  const std::string dir = test::temp_dir("human-session");
  const SessionOptions options = phone_options();
  const Prototype phone = *builtin_prototype("phone");

  // The uninterrupted session.
  std::vector<std::string> expected;
  {
    auto strategy = make_strategy(phone, options);
    ASSERT_TRUE(strategy.ok()) << strategy.error().message;
    auto log = create_log(dir + "/full.sqlite", options);
    ASSERT_NE(log, nullptr);
    PersonSession person(RulePerson(0, std::nullopt));
    SessionRunner runner(*strategy.value(), person.rig.display(), person.rig.observer(), log.get(), options);
    auto result = runner.run();
    ASSERT_TRUE(result.ok()) << result.error().message;
    EXPECT_EQ(result.value().stop_reason, "finished");
    expected = logged_trials(*log);
    ASSERT_EQ(expected.size(), 36u);
    // The quit comes in the scan; the brightness test only after the resume.
    EXPECT_NE(expected[kQuitAt].find("\"task\":\"scan\""), std::string::npos) << expected[kQuitAt];
    EXPECT_NE(expected.back().find("\"task\":\"brightness\""), std::string::npos) << expected.back();
  }

  // The same person quits when the next question comes up.
  const std::string path = dir + "/quit.sqlite";
  {
    auto strategy = make_strategy(phone, options);
    ASSERT_TRUE(strategy.ok()) << strategy.error().message;
    auto log = create_log(path, options);
    ASSERT_NE(log, nullptr);
    PersonSession person(RulePerson(0, kQuitAt));
    SessionRunner runner(*strategy.value(), person.rig.display(), person.rig.observer(), log.get(), options);
    auto result = runner.run();
    ASSERT_TRUE(result.ok()) << result.error().message;
    EXPECT_EQ(result.value().stop_reason, "quit");
    EXPECT_TRUE(person.rig.observer().quit_requested());
    const std::vector<std::string> logged = logged_trials(*log);
    ASSERT_EQ(logged.size(), static_cast<std::size_t>(kQuitAt));
    EXPECT_EQ(logged, std::vector<std::string>(expected.begin(), expected.begin() + kQuitAt));
    auto finished = log->finished();
    ASSERT_TRUE(finished.ok()) << finished.error().message;
    EXPECT_FALSE(finished.value());
  }

  // Resumed: a new runner and observer, the logged trials replayed; the
  // questions from there on are those of the uninterrupted session.
  {
    auto opened = SessionLog::open(path);
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    std::unique_ptr<SessionLog> log = std::move(opened).value();
    auto trials = log->trials();
    ASSERT_TRUE(trials.ok()) << trials.error().message;
    auto strategy = make_strategy(phone, options);
    ASSERT_TRUE(strategy.ok()) << strategy.error().message;
    PersonSession person(RulePerson(kQuitAt, std::nullopt));
    SessionRunner runner(*strategy.value(), person.rig.display(), person.rig.observer(), log.get(), options);
    Status replayed = runner.replay(trials.value());
    ASSERT_TRUE(replayed.ok()) << replayed.error().message;
    // A person's answers are not asked again: nothing is shown while replaying.
    EXPECT_EQ(person.rig.window().shows(), 0);
    EXPECT_DOUBLE_EQ(person.rig.observer().session_time_s(), trials.value().back().trial.session_time_s);

    auto result = runner.run();
    ASSERT_TRUE(result.ok()) << result.error().message;
    EXPECT_EQ(result.value().stop_reason, "finished");
    EXPECT_EQ(result.value().replayed, kQuitAt);
    const std::vector<std::string> logged = logged_trials(*log);
    ASSERT_EQ(logged.size(), expected.size());
    // The next question after the quit, then everything after it.
    EXPECT_EQ(logged[kQuitAt], expected[kQuitAt]);
    EXPECT_EQ(logged, expected);
    // The resumed person goes on with the scan without its instructions (the
    // log says it was under way), and is told about the brightness test.
    EXPECT_EQ(person.rig.terminal().find("  SCAN\n"), std::string::npos) << person.rig.terminal();
    EXPECT_NE(person.rig.terminal().find("  BRIGHTNESS\n"), std::string::npos) << person.rig.terminal();
    auto finished = log->finished();
    ASSERT_TRUE(finished.ok()) << finished.error().message;
    EXPECT_TRUE(finished.value());
  }
}

}  // namespace
}  // namespace catra
