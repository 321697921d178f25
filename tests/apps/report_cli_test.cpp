// `catra report` through the binary (issue 15): the page of a session with
// its truth and a previous session holds every section, needs no network
// (every picture inline, nothing fetched, no script), prints to a PDF whose
// pages pdftoppm renders, and the quick-start session's page looks as the
// README shows it (a headless-Chromium screenshot against
// docs/images/report-quickstart.png). It makes the folders of its outputs;
// bad input exits 2 writing nothing, not even those.
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::run_catra;
const auto q = test::shell_quote;

// A short dual-LCD session of eye e2 (every map, so every section).
std::string session(const std::string& dir, const std::string& name, int seed) {
  const std::string out = dir + "/" + name;
  auto r = run_catra("screen --eye " + q(test::eye_path("e2-nuclear")) + " --prototype dual_lcd --seed " +
                     std::to_string(seed) + " --max-responses 150 --out " + q(out) + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

TEST(ReportCli, ThePageHoldsEverySectionNeedsNoNetworkAndPrints) {
  const std::string dir = test::temp_dir("cli-report");
  // A folder name with what a URL reads otherwise: a fragment, an escape, a space.
  const std::string now = session(dir, "now #1 50%", 7);
  const std::string before = session(dir, "before", 8);
  auto t = run_catra("truth --eye " + q(test::eye_path("e2-nuclear")) + " --prototype dual_lcd --out " +
                     q(dir + "/truth.json") + " --quiet");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  auto r = run_catra("report " + q(now) + " --truth " + q(dir + "/truth.json") + " --previous " + q(before));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "report.html")) << r.out;
  const std::string html = test::read_text(now + "/report.html");
  for (const char* section : {"The session", "What was found", "Warnings", "The maps", "The answers",
                              "Compared with the truth", "Since the previous session", "How this eye sees"}) {
    EXPECT_TRUE(contains(html, std::string(">") + section + "<")) << section;
  }
  for (const char* fact : {"dual_lcd", "bayes", "software version", "opacity_dice", "<svg class=\"timeline\""})
    EXPECT_TRUE(contains(html, fact)) << fact;
  // Self-contained: no script, no stylesheet or frame from elsewhere, every
  // image inline; nothing names a network address.
  EXPECT_FALSE(contains(html, "<script"));
  EXPECT_FALSE(contains(html, "<link"));
  EXPECT_FALSE(contains(html, "<iframe"));
  EXPECT_FALSE(contains(html, "http://"));
  EXPECT_FALSE(contains(html, "https://"));
  EXPECT_FALSE(contains(html, "url("));
  const std::regex src("src=\"([^\"]{0,22})");
  int images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ((*it)[1].str(), "data:image/png;base64,");
    ++images;
  }
  // The overview, five truth comparisons, five of the previous session, the view.
  EXPECT_EQ(images, 12);

  // The PDF: a real one, whose pages pdftoppm draws, the first not blank.
  const std::string pdf = now + "/report.pdf";
  ASSERT_TRUE(fs::exists(pdf));
  EXPECT_EQ(test::read_text(pdf).substr(0, 5), "%PDF-");
  ASSERT_EQ(std::system(("pdftoppm -r 30 -png " + q(pdf) + " " + q(dir + "/page")).c_str()), 0);
  int pages = 0;
  for (const auto& e : fs::directory_iterator(dir)) pages += e.path().filename().string().rfind("page-", 0) == 0;
  EXPECT_GE(pages, 3);
  OIIO::ImageBuf first(dir + "/page-01.png");
  if (!first.read(0, 0, true)) first = OIIO::ImageBuf(dir + "/page-1.png");
  ASSERT_TRUE(first.read(0, 0, true)) << first.geterror();
  const auto stats = OIIO::ImageBufAlgo::computePixelStats(first);
  EXPECT_GT(stats.stddev[0], 0.05) << "the first page is blank";
  fs::remove_all(dir);
}

// The quick-start session (./scripts/screen.sh: phone, the default eye and
// seed, strategy bayes): its page's top as Chromium shows it is the README's
// picture, within what fonts and the version string change.
TEST(ReportCli, TheQuickStartPageLooksAsTheReadmeShowsIt) {
  const std::string dir = test::temp_dir("cli-report-quickstart");
  auto s = run_catra("screen --prototype phone --out " + q(dir + "/quickstart") + " --quiet");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  auto r = run_catra("report " + q(dir + "/quickstart") + " --no-pdf --screenshot " + q(dir + "/shot.png") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out + r.err, "");
  OIIO::ImageBuf shot(dir + "/shot.png");
  OIIO::ImageBuf reference(std::string(CATRA_DOCS_DIR) + "/images/report-quickstart.png");
  ASSERT_TRUE(shot.read(0, 0, true)) << shot.geterror();
  ASSERT_TRUE(reference.read(0, 0, true)) << reference.geterror();
  ASSERT_EQ(shot.spec().width, reference.spec().width);
  ASSERT_EQ(shot.spec().height, reference.spec().height);
  const auto cmp = OIIO::ImageBufAlgo::compare(shot, reference, 0.25f, 0.25f);
  // Text that differs (the version) moves few pixels; a broken page, most.
  EXPECT_LT(cmp.meanerror, 0.01) << "mean error " << cmp.meanerror << "; " << cmp.nfail << " pixels differ by > 0.25";
  EXPECT_LT(cmp.nfail, 0.01 * shot.spec().width * shot.spec().height);
  fs::remove_all(dir);
}

// The outputs' folders are made as catra screen and catra export make theirs
// (issue: "small things a newcomer meets"): a new nested folder for --out and
// another for --pdf.
TEST(ReportCli, MakesTheFoldersOfItsOutputs) {
  const std::string dir = test::temp_dir("cli-report-folders");
  const std::string now = session(dir, "now", 5);
  const std::string html = dir + "/new/folder/x.html";
  const std::string pdf = dir + "/other/new folder/x.pdf";
  auto r = run_catra("report " + q(now) + " --no-view --out " + q(html) + " --pdf " + q(pdf) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(test::read_text(html), ">The session<"));
  EXPECT_EQ(test::read_text(pdf).substr(0, 5), "%PDF-");
  fs::remove_all(dir);
}

TEST(ReportCli, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = test::temp_dir("cli-report-bad");
  const auto refused = [&](const std::string& args, const std::string& why) {
    auto r = run_catra("report " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_TRUE(contains(r.err, why)) << args << ": " << r.err;
  };
  refused(q(dir + "/nope"), "no such session folder");
  fs::create_directories(dir + "/empty");
  refused(q(dir + "/empty"), "not a session folder (no session.sqlite)");
  const std::string now = session(dir, "now", 3);
  auto t = run_catra("truth --eye " + q(test::eye_path("e2-nuclear")) + " --prototype phone --out " +
                     q(dir + "/truth-phone.json") + " --quiet");
  ASSERT_EQ(t.exit_code, 0);
  refused(q(now) + " --truth " + q(dir + "/truth-phone.json") + " --no-pdf", "catra truth --prototype dual_lcd");
  // Refused while the page is made: the folder of --out is not made either.
  refused(q(now) + " --truth " + q(dir + "/truth-phone.json") + " --no-pdf --out " + q(dir + "/new/r.html"),
          "catra truth --prototype dual_lcd");
  EXPECT_FALSE(fs::exists(dir + "/new"));
  refused(q(now) + " --truth " + q(dir + "/missing.json"), "--truth");
  refused(q(now) + " --previous " + q(dir + "/empty"), "--previous");
  refused(q(now) + " --pdf x.pdf --no-pdf", "--pdf and --no-pdf");
  refused(q(now) + " --out " + q(dir + "/r.html") + " --pdf " + q(dir + "/r.html"), "the same file as the HTML");
  refused(q(now) + " --scene " + q(dir + "/none.exr"), "--scene");
  EXPECT_FALSE(fs::exists(now + "/report.html"));
  EXPECT_FALSE(fs::exists(now + "/report.pdf"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace catra
