#include "report/timeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "report/html.h"

namespace catra::report {
namespace {

constexpr double kWidth = 960.0;     // SVG user units
constexpr double kLeft = 110.0;      // task names
constexpr double kRight = 20.0;
constexpr double kRowHeight = 34.0;
constexpr double kTop = 10.0;
constexpr double kAxisHeight = 36.0;
const char* const kYesColour = "#e66101";  // orange
const char* const kNoColour = "#5e3c99";   // purple: the two tell apart for colour-blind readers too

}  // namespace

AnswerWords answer_words(Task task) {
  switch (task) {
    case Task::kPupil: return {"seen", "not seen"};
    case Task::kScan: return {"faded", "clear"};
    case Task::kBrightness: return {"test brighter", "reference brighter"};
    case Task::kContrast: return {"right", "wrong"};
    case Task::kPsf: return {"halo stronger", "halo weaker"};
  }
  return {"yes", "no"};
}

bool answered_yes(const Trial& t) {
  if (t.presented.stimulus.task == Task::kContrast) return t.response.orientation == t.presented.stimulus.orientation;
  return t.response.yes;
}

std::string answer_timeline_svg(const std::vector<LoggedTrial>& trials) {
  std::vector<Task> rows;
  for (Task task : kAllTasks) {
    for (const LoggedTrial& lt : trials) {
      if (lt.trial.presented.stimulus.task == task) {
        rows.push_back(task);
        break;
      }
    }
  }
  double end_min = 0.0;
  for (const LoggedTrial& lt : trials) end_min = std::max(end_min, lt.trial.session_time_s / 60.0);
  // A round end for the axis: whole minutes, at least one.
  const double axis_min = std::max(1.0, std::ceil(end_min));
  const double step_min = axis_min <= 10 ? 1.0 : (axis_min <= 30 ? 5.0 : 10.0);
  const double plot_w = kWidth - kLeft - kRight;
  const double height = kTop + kRowHeight * static_cast<double>(rows.size()) + kAxisHeight;
  const auto x_of = [&](double minutes) { return kLeft + plot_w * minutes / axis_min; };

  std::string svg = "<svg class=\"timeline\" viewBox=\"0 0 " + format_number("%.0f", kWidth) + " " + format_number("%.0f", height) +
                    "\" role=\"img\" aria-label=\"answers over the session's time\">\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double y = kTop + kRowHeight * (static_cast<double>(r) + 0.5);
    svg += "<text x=\"" + format_number("%.1f", kLeft - 8) + "\" y=\"" + format_number("%.1f", y + 4) +
           "\" text-anchor=\"end\" class=\"task\">" + escape(task_name(rows[r])) + "</text>\n";
    svg += "<line x1=\"" + format_number("%.1f", kLeft) + "\" x2=\"" + format_number("%.1f", kWidth - kRight) + "\" y1=\"" + format_number("%.1f", y) +
           "\" y2=\"" + format_number("%.1f", y) + "\" class=\"row\"/>\n";
  }
  for (const LoggedTrial& lt : trials) {
    const Trial& t = lt.trial;
    const auto row = std::find(rows.begin(), rows.end(), t.presented.stimulus.task);
    const double y = kTop + kRowHeight * (static_cast<double>(row - rows.begin()) + 0.5);
    const bool yes = answered_yes(t);
    // "Yes" answers above the line, "no" below, so that runs read at a glance.
    const double dy = yes ? -6.0 : 6.0;
    const double x = x_of(t.session_time_s / 60.0);
    svg += "<circle cx=\"" + format_number("%.1f", x) + "\" cy=\"" + format_number("%.1f", y + dy) + "\" r=\"3\" fill=\"" +
           (yes ? kYesColour : kNoColour) + "\"><title>#" + std::to_string(t.index + 1) + " " +
           task_name(t.presented.stimulus.task) + " at " + format_number("%.1f", t.session_time_s) + " s: " +
           (yes ? answer_words(t.presented.stimulus.task).yes : answer_words(t.presented.stimulus.task).no) +
           // The PSF task's second answer: is the halo wider or narrower.
           (t.presented.stimulus.task == Task::kPsf ? (t.response.yes2 ? ", wider" : ", narrower") : "") +
           "</title></circle>\n";
    if (t.response.realigned) {
      svg += "<line x1=\"" + format_number("%.1f", x) + "\" x2=\"" + format_number("%.1f", x) + "\" y1=\"" + format_number("%.1f", y - 15) +
             "\" y2=\"" + format_number("%.1f", y + 15) + "\" class=\"realigned\"/>\n";
    }
  }
  const double axis_y = kTop + kRowHeight * static_cast<double>(rows.size());
  svg += "<line x1=\"" + format_number("%.1f", kLeft) + "\" x2=\"" + format_number("%.1f", kWidth - kRight) + "\" y1=\"" + format_number("%.1f", axis_y) +
         "\" y2=\"" + format_number("%.1f", axis_y) + "\" class=\"axis\"/>\n";
  for (double m = 0.0; m <= axis_min + 1e-9; m += step_min) {
    svg += "<line x1=\"" + format_number("%.1f", x_of(m)) + "\" x2=\"" + format_number("%.1f", x_of(m)) + "\" y1=\"" + format_number("%.1f", axis_y) +
           "\" y2=\"" + format_number("%.1f", axis_y + 5) + "\" class=\"axis\"/>\n";
    svg += "<text x=\"" + format_number("%.1f", x_of(m)) + "\" y=\"" + format_number("%.1f", axis_y + 18) + "\" text-anchor=\"middle\">" +
           format_number("%.0f", m) + "</text>\n";
  }
  svg += "<text x=\"" + format_number("%.1f", kLeft + plot_w / 2) + "\" y=\"" + format_number("%.1f", axis_y + 33) +
         "\" text-anchor=\"middle\">session time (minutes)</text>\n";
  svg += "</svg>\n";
  return svg;
}

std::string answer_table_html(const std::vector<LoggedTrial>& trials) {
  struct Row {
    int answers = 0;
    int yes = 0;
    int realigned = 0;
    std::vector<double> times_s;
  };
  std::map<Task, Row> rows;
  for (const LoggedTrial& lt : trials) {
    Row& r = rows[lt.trial.presented.stimulus.task];
    ++r.answers;
    r.yes += answered_yes(lt.trial) ? 1 : 0;
    r.realigned += lt.trial.response.realigned ? 1 : 0;
    r.times_s.push_back(lt.trial.response.response_time_s);
  }
  std::string html = "<table class=\"answers\"><tr><th>task</th><th>answers</th><th>of which</th><th>and</th>"
                     "<th>median response time</th><th>realigned</th></tr>\n";
  for (Task task : kAllTasks) {
    auto it = rows.find(task);
    if (it == rows.end()) continue;
    Row& r = it->second;
    std::sort(r.times_s.begin(), r.times_s.end());
    const std::size_t n = r.times_s.size();
    const double median = n % 2 ? r.times_s[n / 2] : 0.5 * (r.times_s[n / 2 - 1] + r.times_s[n / 2]);
    const AnswerWords words = answer_words(task);
    html += "<tr><td>" + escape(task_name(task)) + "</td><td>" + std::to_string(r.answers) + "</td><td>" +
            std::to_string(r.yes) + " " + escape(words.yes) + "</td><td>" + std::to_string(r.answers - r.yes) + " " +
            escape(words.no) + "</td><td>" + format_number("%.2f s", median) + "</td><td>" + std::to_string(r.realigned) +
            "</td></tr>\n";
  }
  html += "</table>\n";
  return html;
}

}  // namespace catra::report
