// The report's pieces (report/): HTML escaping, base64 data: URIs against
// RFC 4648's test vectors, the answer words, the timeline's marks.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "report/html.h"
#include "report/timeline.h"

namespace catra::report {
namespace {

TEST(ReportHtml, EscapesWhatHtmlReads) {
  EXPECT_EQ(escape("<a href='x'>\"R&D\"</a>"), "&lt;a href=&#39;x&#39;&gt;&quot;R&amp;D&quot;&lt;/a&gt;");
  EXPECT_EQ(escape("plain 0.5 mm"), "plain 0.5 mm");
}

// RFC 4648, section 10.
TEST(ReportHtml, DataUrisAreBase64AsRfc4648Says) {
  const std::vector<std::pair<std::string, std::string>> vectors = {
      {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"}, {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="},
      {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) EXPECT_EQ(data_uri("text/plain", in), "data:text/plain;base64," + out) << in;
  // Bytes, not text: a NUL and high bytes survive.
  EXPECT_EQ(data_uri("image/png", std::string("\x89PNG\0\xff", 6)), "data:image/png;base64,iVBORwD/");
}

LoggedTrial trial(int index, Task task, bool yes, double time_s, bool realigned = false) {
  LoggedTrial lt;
  lt.trial.index = index;
  lt.trial.presented.stimulus.task = task;
  lt.trial.response.yes = yes;
  lt.trial.response.realigned = realigned;
  lt.trial.response.response_time_s = 0.5 + index;
  lt.trial.session_time_s = time_s;
  return lt;
}

TEST(ReportTimeline, OneMarkPerAnswerOneRowPerTaskAsked) {
  std::vector<LoggedTrial> trials = {trial(0, Task::kPupil, true, 2.0), trial(1, Task::kScan, true, 4.0),
                                     trial(2, Task::kScan, false, 6.0, true), trial(3, Task::kContrast, false, 70.0)};
  trials[3].trial.presented.stimulus.orientation = 2;
  trials[3].trial.response.orientation = 2;  // named right
  const std::string svg = answer_timeline_svg(trials);
  std::size_t circles = 0;
  for (std::size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  EXPECT_EQ(circles, 4u);
  EXPECT_NE(svg.find(">pupil<"), std::string::npos);
  EXPECT_NE(svg.find(">scan<"), std::string::npos);
  EXPECT_NE(svg.find(">contrast<"), std::string::npos);
  EXPECT_EQ(svg.find(">psf<"), std::string::npos);  // never asked: no row
  EXPECT_NE(svg.find("class=\"realigned\""), std::string::npos);
  EXPECT_NE(svg.find("#4 contrast at 70.0 s: right"), std::string::npos);
  EXPECT_NE(svg.find("#3 scan at 6.0 s: clear"), std::string::npos);
  // 70 s: the axis runs to 2 minutes.
  EXPECT_NE(svg.find(">2</text>"), std::string::npos);

  const std::string table = answer_table_html(trials);
  EXPECT_NE(table.find("<td>scan</td><td>2</td><td>1 faded</td><td>1 clear</td><td>2.00 s</td><td>1</td>"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("<td>contrast</td><td>1</td><td>1 right</td><td>0 wrong</td>"), std::string::npos) << table;
}

TEST(ReportTimeline, AnswerWordsNameEachTasksAnswers) {
  EXPECT_STREQ(answer_words(Task::kScan).yes, "faded");
  EXPECT_STREQ(answer_words(Task::kPupil).no, "not seen");
  EXPECT_STREQ(answer_words(Task::kBrightness).yes, "test brighter");
  EXPECT_STREQ(answer_words(Task::kPsf).no, "halo weaker");
  Trial wrong;
  wrong.presented.stimulus.task = Task::kContrast;
  wrong.presented.stimulus.orientation = 1;
  wrong.response.orientation = 3;
  wrong.response.yes = true;  // not what a contrast answer says
  EXPECT_FALSE(answered_yes(wrong));
}

}  // namespace
}  // namespace catra::report
