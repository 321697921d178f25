// The answer timeline of a session report: what was asked, when, and what
// the answer was, as an inline SVG (one row per task, one mark per answer
// at its session time), and the same counted in a table.
#pragma once

#include <string>
#include <vector>

#include "engine/session/session_log.h"

namespace catra::report {

// What a task's answer said, in words: "seen" / "not seen" (pupil), "faded"
// / "clear" (scan), "test brighter" / "reference brighter" (brightness),
// "right" / "wrong" (contrast: the opening named against the one shown),
// "halo stronger" / "halo weaker" (psf).
struct AnswerWords {
  const char* yes;
  const char* no;
};
AnswerWords answer_words(Task task);
// Whether the answer was the task's "yes" (for contrast: the opening was named right).
bool answered_yes(const Trial& t);

// The SVG element (width 100%, scalable): time in minutes along x.
std::string answer_timeline_svg(const std::vector<LoggedTrial>& trials);
// An HTML table: per task, answers, each kind of answer, median response time.
std::string answer_table_html(const std::vector<LoggedTrial>& trials);

}  // namespace catra::report
