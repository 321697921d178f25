#include "display/presenters/key_map.h"

#include <cmath>

namespace catra {

std::optional<bool> yes_for_key(Task task, Key key) {
  switch (task) {
    case Task::kPupil:
      if (key == Key::kYes || key == Key::kDigit1) return true;
      if (key == Key::kNo || key == Key::kDigit3) return false;
      return std::nullopt;
    case Task::kScan:
      if (key == Key::kSpace || key == Key::kEnter || key == Key::kDigit0) return true;
      return std::nullopt;
    case Task::kBrightness:
      if (key == Key::kDigit1 || key == Key::kLeft) return true;
      if (key == Key::kDigit2 || key == Key::kRight) return false;
      return std::nullopt;
    case Task::kContrast:
    case Task::kPsf:
      return std::nullopt;
  }
  return std::nullopt;
}

std::optional<bool> psf_stronger_for_key(Key key) {
  if (key == Key::kUp || key == Key::kDigit8) return true;
  if (key == Key::kDown || key == Key::kDigit2) return false;
  return std::nullopt;
}

std::optional<bool> psf_wider_for_key(Key key) {
  if (key == Key::kRight || key == Key::kDigit6) return true;
  if (key == Key::kLeft || key == Key::kDigit4) return false;
  return std::nullopt;
}

std::optional<int> orientation_for_key(Key key, int n) {
  double angle_deg = 0.0;
  switch (key) {
    case Key::kRight: case Key::kDigit6: angle_deg = 0.0; break;
    case Key::kDigit9: angle_deg = 45.0; break;
    case Key::kUp: case Key::kDigit8: angle_deg = 90.0; break;
    case Key::kDigit7: angle_deg = 135.0; break;
    case Key::kLeft: case Key::kDigit4: angle_deg = 180.0; break;
    case Key::kDigit1: angle_deg = 225.0; break;
    case Key::kDown: case Key::kDigit2: angle_deg = 270.0; break;
    case Key::kDigit3: angle_deg = 315.0; break;
    default: return std::nullopt;
  }
  if (n < 1) return std::nullopt;
  // The nearest of the n openings; a key exactly between two (a diagonal
  // when only the four main openings exist) means neither.
  const double step = 360.0 / n;
  const double k_real = angle_deg / step;
  const long k = std::lround(k_real);
  if (std::abs(k_real - static_cast<double>(k)) >= 0.5 - 1e-9) return std::nullopt;
  return static_cast<int>(k % n);
}

std::vector<std::string> instructions(Task task) {
  std::vector<std::string> lines;
  switch (task) {
    case Task::kPupil:
      lines = {"PUPIL", "Look at the dot in the middle.", "A ring of dots appears around it.",
               "Y or 1: I see the whole ring", "N or 3: I do not (or only part)"};
      break;
    case Task::kScan:
      lines = {"SCAN", "A dot moves; a beep marks each new place.", "It should look the same all the time.",
               "SPACE, ENTER or 0: it faded or vanished", "(press as soon as it does)"};
      break;
    case Task::kBrightness:
      lines = {"BRIGHTNESS", "Two dots flash in turn, then a dark pause.", "Which is brighter?",
               "1 or LEFT: the first after the pause", "2 or RIGHT: the second"};
      break;
    case Task::kContrast:
      lines = {"LETTER C", "A faint letter C appears.", "Where is its opening?",
               "ARROWS, or keypad 8 2 4 6 (7 9 1 3 diagonals)", "Guess if you are not sure."};
      break;
    case Task::kPsf:
      lines = {"HALO", "Two spots flash in turn, then a dark pause.", "Compare the glow around the SECOND:",
               "UP or 8 stronger, DOWN or 2 weaker,", "then RIGHT or 6 wider, LEFT or 4 narrower"};
      break;
  }
  lines.push_back("P pauses. ESC or Q quits (answers are kept).");
  lines.push_back("ENTER or SPACE to begin.");
  return lines;
}

}  // namespace catra
