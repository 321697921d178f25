// Charts drawn by gnuplot: both images appear (whole), carry the title and
// the legend, the .dat keeps the numbers, and failures come back as Errors
// that name the file.
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "studies/charts.h"
#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;

Chart two_series_chart() {
  Chart c;
  c.title = "Error against responses";
  c.x_label = "responses";
  c.y_label = "RMS threshold error (dB)";
  Series quest;
  quest.label = "quest median";
  quest.x = {10, 20, 40, 80};
  quest.y = {6.5, 4.25, 3, 2.125};
  quest.y_low = {5, 3.5, 2.5, 1.75};
  quest.y_high = {8, 5, 3.5, 2.5};
  Series paper;
  paper.label = "paper";
  paper.x = {10, 20, 40, 80};
  paper.y = {7, 6, 5.5, 0.1};
  paper.points_only = true;
  c.series = {quest, paper};
  c.log_x = true;
  c.y_range = std::make_pair(0.0, 10.0);
  return c;
}

std::set<std::string> files_in(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// Sets an environment variable for one scope, then puts it back.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(Charts, TwoSeriesAndABandWritePngAndSvg) {
  const std::string dir = test::temp_dir("charts-two-series");
  const std::string base = dir + "/speed";
  std::vector<std::string> written;
  const Status s = write_chart(two_series_chart(), base, &written);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(written, (std::vector<std::string>{base + ".png", base + ".svg"}));

  const std::string png = test::read_text(base + ".png");
  ASSERT_GT(png.size(), 8u);
  // PNG signature (ISO/IEC 15948, section 5.2).
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));

  const std::string svg = test::read_text(base + ".svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("Error against responses"), std::string::npos);
  EXPECT_NE(svg.find("quest median"), std::string::npos);
  EXPECT_NE(svg.find("paper"), std::string::npos);
  EXPECT_NE(svg.find("RMS threshold error (dB)"), std::string::npos);

  // Nothing else: no temporary file is left behind.
  EXPECT_EQ(files_in(dir), (std::set<std::string>{"speed.dat", "speed.gp", "speed.png", "speed.svg"}));
}

TEST(Charts, DataFileHoldsTheNumbersOneBlockPerSeries) {
  const std::string dir = test::temp_dir("charts-data");
  const std::string base = dir + "/speed";
  ASSERT_TRUE(write_chart(two_series_chart(), base, nullptr).ok());
  const std::string dat = test::read_text(base + ".dat");
  // Series 0 with its band (x y low high), then two blank lines, then series 1.
  const std::string block0 = "10 6.5 5 8\n20 4.25 3.5 5\n40 3 2.5 3.5\n80 2.125 1.75 2.5\n";
  const std::string block1 = "10 7\n20 6\n40 5.5\n80 0.1\n";
  const std::size_t at0 = dat.find(block0), at1 = dat.find(block1);
  ASSERT_NE(at0, std::string::npos) << dat;
  ASSERT_NE(at1, std::string::npos) << dat;
  EXPECT_NE(dat.find(block0 + "\n\n# index 1: paper"), std::string::npos) << dat;
  EXPECT_NE(dat.find("# index 0: quest median"), std::string::npos);

  const std::string gp = test::read_text(base + ".gp");
  EXPECT_NE(gp.find("set logscale x"), std::string::npos);
  EXPECT_NE(gp.find("set yrange [0:10]"), std::string::npos);
  EXPECT_NE(gp.find("filledcurves"), std::string::npos);
  EXPECT_NE(gp.find("set style fill transparent solid 0.2"), std::string::npos);
  EXPECT_NE(gp.find("set terminal pngcairo size 900,600 font \"DejaVu Sans,11\""), std::string::npos);
  EXPECT_NE(gp.find("set terminal svg size 900,600 dynamic font \"DejaVu Sans,11\""), std::string::npos);
  // The band is drawn before (behind) the lines.
  EXPECT_LT(gp.find("filledcurves"), gp.find("title 'quest median'"));
}

TEST(Charts, DiagonalIsDrawnAndLabelledChance) {
  const std::string dir = test::temp_dir("charts-roc");
  Chart roc;
  roc.title = "ROC";
  roc.x_label = "1 - specificity";
  roc.y_label = "sensitivity";
  roc.diagonal = true;
  roc.x_range = std::make_pair(0.0, 1.0);
  roc.y_range = std::make_pair(0.0, 1.0);
  Series s;
  s.label = "bayes";
  s.x = {0, 0.25, 0.5, 1};
  s.y = {0, 0.75, 0.9, 1};
  roc.series = {s};
  ASSERT_TRUE(write_chart(roc, dir + "/roc", nullptr).ok());
  const std::string svg = test::read_text(dir + "/roc.svg");
  EXPECT_NE(svg.find("chance"), std::string::npos);
  EXPECT_NE(test::read_text(dir + "/roc.gp").find("dt 2"), std::string::npos);
}

TEST(Charts, QuotesBackslashesAndBackquotesInLabelsArePrintedAsWritten) {
  const std::string dir = test::temp_dir("charts-quotes");
  Chart c = two_series_chart();
  c.title = "it's \"quoted\" \\ and `touch " + dir + "/ran`";
  c.series[0].label = "x_1 'a'";
  c.x_label = "mm^2\nsecond line";
  const Status s = write_chart(c, dir + "/q", nullptr);
  ASSERT_TRUE(s.ok()) << s.error().message;
  // The backquoted command was not run, and the text came through literally
  // (gnuplot's SVG writes text content unescaped apart from XML entities).
  EXPECT_FALSE(fs::exists(dir + "/ran"));
  const std::string svg = test::read_text(dir + "/q.svg");
  EXPECT_NE(svg.find("`touch " + dir + "/ran`"), std::string::npos);
  EXPECT_NE(svg.find("x_1 'a'"), std::string::npos);
  EXPECT_NE(svg.find("mm^2 second line"), std::string::npos);
}

TEST(Charts, BadOutputFolderGivesAnErrorNamingTheFile) {
  const std::string base = test::temp_dir("charts-bad") + "/no/such/folder/chart";
  std::vector<std::string> written;
  const Status s = write_chart(two_series_chart(), base, &written);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(base), std::string::npos) << s.error().message;
  EXPECT_TRUE(written.empty());
}

TEST(Charts, MissingGnuplotGivesAnErrorAndNoImage) {
  const std::string dir = test::temp_dir("charts-no-gnuplot");
  std::vector<std::string> written;
  Status s;
  {
    const ScopedEnv path("PATH", dir + "/empty-bin");
    s = write_chart(two_series_chart(), dir + "/c", &written);
  }
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(dir + "/c.png"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("gnuplot"), std::string::npos) << s.error().message;
  EXPECT_TRUE(written.empty());
  EXPECT_EQ(files_in(dir), (std::set<std::string>{"c.dat", "c.gp"}));
}

TEST(Charts, GnuplotFailureIsReportedWithItsMessage) {
  const std::string dir = test::temp_dir("charts-gnuplot-fails");
  Chart c = two_series_chart();
  c.y_range = std::make_pair(1.0, 1.0);  // gnuplot: "Can't plot with an empty y range!"
  std::vector<std::string> written;
  const Status s = write_chart(c, dir + "/c", &written);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(dir + "/c.png"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("empty y range"), std::string::npos) << s.error().message;
  EXPECT_TRUE(written.empty());
  // Neither image, nor a partial one.
  EXPECT_EQ(files_in(dir), (std::set<std::string>{"c.dat", "c.gp"}));
}

TEST(Charts, InconsistentSeriesAreRefusedBeforeAnyFileIsWritten) {
  const std::string dir = test::temp_dir("charts-inconsistent");
  Chart c = two_series_chart();
  c.series[1].y.pop_back();
  Status s = write_chart(c, dir + "/c", nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("series 1 ('paper')"), std::string::npos) << s.error().message;

  c = two_series_chart();
  c.series[0].y_high.clear();
  s = write_chart(c, dir + "/c", nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("band"), std::string::npos) << s.error().message;

  c = two_series_chart();
  c.series[0].x[0] = 0.0;  // log x
  s = write_chart(c, dir + "/c", nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("log x"), std::string::npos) << s.error().message;
  EXPECT_TRUE(files_in(dir).empty());
}

TEST(Charts, EmptySeriesKeepsLaterSeriesAtTheirIndex) {
  const std::string dir = test::temp_dir("charts-empty-series");
  Chart c = two_series_chart();
  Series empty;
  empty.label = "no data yet";
  c.series.insert(c.series.begin(), empty);
  const Status s = write_chart(c, dir + "/c", nullptr);
  ASSERT_TRUE(s.ok()) << s.error().message;
  const std::string dat = test::read_text(dir + "/c.dat");
  EXPECT_NE(dat.find("# index 0: no data yet (x y)\nNaN NaN\n\n\n# index 1: quest median"), std::string::npos)
      << dat;
}

}  // namespace
}  // namespace catra
