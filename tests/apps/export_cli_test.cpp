// `catra export` (issue 12, docs/export.md): what a study may share. Tidy
// tables whose rows are the sessions' answers and cells, a manifest that
// checks, no path or identifier kept as given, and no partial output.
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/session/folder_lock.h"
#include "tests/test_support.h"

namespace catra {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A CSV file as rows of cells (RFC 4180 quoting); fails the test on a row
// whose width differs from the header's.
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  const std::string text = test::read_text(path);
  std::vector<std::vector<std::string>> rows(1);
  std::string cell;
  bool quoted = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (quoted) {
      if (c == '"' && k + 1 < text.size() && text[k + 1] == '"') { cell += '"'; ++k; }
      else if (c == '"') quoted = false;
      else cell += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      rows.back().push_back(cell);
      cell.clear();
      rows.emplace_back();
    } else {
      cell += c;
    }
  }
  EXPECT_TRUE(rows.back().empty()) << path << " does not end with a line break";
  rows.pop_back();
  for (const auto& r : rows) EXPECT_EQ(r.size(), rows.front().size()) << path;
  return rows;
}

std::size_t column(const std::vector<std::vector<std::string>>& rows, const std::string& name) {
  const auto& h = rows.front();
  const auto it = std::find(h.begin(), h.end(), name);
  if (it == h.end()) {
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  return static_cast<std::size_t>(it - h.begin());
}

// Every file under `dir`, concatenated.
std::string all_text(const std::string& dir) {
  std::string s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) s += test::read_text(e.path().string());
  }
  return s;
}

// The two sessions every test exports are a shared fixture (test_support.h):
// made once by the first test process, then copied into each process's own
// folder, so that a test may change, lock or chmod its copy.
class Export : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::temp_dir("export"));
    // A folder name that identifies the person, an eye given by path, one
    // subject kept as given and one hashed.
    const std::vector<std::pair<std::string, std::string>> sessions = {
        {"alice-smith-2026", "--strategy bayes --prototype phone --subject P-017 --keep-subject-id"},
        {"bob-jones", "--strategy quest --prototype dual_lcd --max-responses 150 --subject P-018 --subject-salt SALT"}};
    std::string spec;
    for (const auto& [name, extra] : sessions) spec += name + ": " + extra + "\n";
    fixture_ = new std::string(test::shared_fixture("export-sessions", spec, [&sessions](const std::string& d) {
      const std::string salt = test::write_text(d + "/salt", "the-site-salt-of-enough-length\n");
      for (const auto& [name, extra] : sessions) {
        std::string options = extra;
        if (const auto at = options.find("SALT"); at != std::string::npos) options.replace(at, 4, test::shell_quote(salt));
        auto r = test::run_catra("screen --quiet --eye " + test::shell_quote(test::eye_path("e2-nuclear")) +
                                 " --seed 5 --out " + test::shell_quote(d + "/" + name) + " " + options);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        if (r.exit_code != 0) return false;
      }
      return true;
    }));
    ASSERT_FALSE(fixture_->empty());
    fs::copy(*fixture_, *dir_, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    salt_ = new std::string(*dir_ + "/salt");
  }
  static std::string session(const std::string& name) { return test::shell_quote(*dir_ + "/" + name); }
  static std::string* dir_;
  static std::string* fixture_;
  static std::string* salt_;
};
std::string* Export::dir_ = nullptr;
std::string* Export::fixture_ = nullptr;
std::string* Export::salt_ = nullptr;

TEST_F(Export, TablesHoldEveryAnswerAndCellAndNothingIdentifying) {
  const std::string out = *dir_ + "/shared";
  auto r = test::run_catra("export " + session("alice-smith-2026") + " " + session("bob-jones") + " --subject-salt " +
                           test::shell_quote(*salt_) + " --out " + test::shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 sessions"), std::string::npos) << r.out;

  const auto sessions = read_csv(out + "/sessions.csv");
  ASSERT_EQ(sessions.size(), 3u);
  const json a = json::parse(test::read_text(*dir_ + "/alice-smith-2026/maps.json"));
  const json b = json::parse(test::read_text(*dir_ + "/bob-jones/maps.json"));
  EXPECT_EQ(sessions[1][column(sessions, "session")], "s001");
  EXPECT_EQ(sessions[2][column(sessions, "strategy")], "quest");
  EXPECT_EQ(sessions[1][column(sessions, "responses")], std::to_string(a["responses"]["total"].get<int>()));
  EXPECT_EQ(sessions[2][column(sessions, "responses")], "150");

  // One trial row per logged answer, in order; the tasks as logged.
  const auto trials = read_csv(out + "/trials.csv");
  const int total = a["responses"]["total"].get<int>() + b["responses"]["total"].get<int>();
  ASSERT_EQ(static_cast<int>(trials.size()) - 1, total);
  std::map<std::string, int> by_task;
  for (std::size_t k = 1; k < trials.size(); ++k) {
    if (trials[k][column(trials, "session")] == "s001") ++by_task[trials[k][column(trials, "task")]];
  }
  for (const char* task : {"pupil", "scan", "brightness"}) {
    EXPECT_EQ(by_task[task], a["responses"][task].get<int>()) << task;
  }
  EXPECT_EQ(trials[1][column(trials, "idx")], "0");
  EXPECT_EQ(trials[1][column(trials, "task")], "pupil");
  EXPECT_NE(trials[1][column(trials, "ring_radius_mm")], "");
  EXPECT_EQ(trials[1][column(trials, "cell_i")], "");  // a ring, not a dot

  // One opacity row per cell and one per measured map; the means are maps.json's.
  const auto cells = read_csv(out + "/cells.csv");
  int opacity_rows = 0, attenuation_rows = 0;
  for (std::size_t k = 1; k < cells.size(); ++k) {
    if (cells[k][0] != "s001") continue;
    opacity_rows += cells[k][column(cells, "map")] == "opacity";
    attenuation_rows += cells[k][column(cells, "map")] == "attenuation";
  }
  EXPECT_EQ(opacity_rows, static_cast<int>(a["cells"].size()));
  EXPECT_EQ(attenuation_rows, static_cast<int>(a["cells"].size()));
  EXPECT_NEAR(std::stod(cells[1][column(cells, "p_opaque")]), a["cells"][0]["p_opaque"].get<double>(), 1e-7);

  // The kept identifier is hashed with the salt, exactly as `screen` hashes
  // it: a subject exported from two sites with one salt groups together.
  const auto rehashed = json::parse(test::read_text(out + "/sessions/s001/maps.json"));
  auto c = test::run_catra("screen --quiet --strategy paper --max-responses 3 --subject P-017 --subject-salt " +
                           test::shell_quote(*salt_) + " --out " + test::shell_quote(*dir_ + "/check"));
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(rehashed["subject"], json::parse(test::read_text(*dir_ + "/check/maps.json"))["subject"]);
  EXPECT_EQ(sessions[1][column(sessions, "subject")], rehashed["subject"].get<std::string>());
  EXPECT_EQ(sessions[2][column(sessions, "subject")], b["subject"].get<std::string>());

  // Nothing identifying: no folder name, no path, no identifier as given.
  const std::string everything = all_text(out);
  for (const std::string& needle : {std::string("alice"), std::string("bob-jones"), std::string("P-017"),
                                    std::string("P-018"), *dir_, *fixture_, test::eye_path("e2-nuclear"),
                                    fs::path(test::eye_path("e2-nuclear")).parent_path().string()}) {
    EXPECT_EQ(everything.find(needle), std::string::npos) << needle;
  }
  EXPECT_FALSE(fs::exists(out + "/sessions/s001/session.sqlite"));

  // The manifest checks, as sha256sum reads it.
  auto check = std::system(("cd " + test::shell_quote(out) + " && sha256sum --quiet -c MANIFEST.sha256").c_str());
  EXPECT_EQ(check, 0);
}

TEST_F(Export, KeepSubjectIdKeepsItAndNothingElseChanges) {
  const std::string out = *dir_ + "/kept";
  auto r = test::run_catra("export --quiet --keep-subject-id " + session("alice-smith-2026") + " --out " +
                           test::shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  const auto maps = json::parse(test::read_text(out + "/sessions/s001/maps.json"));
  EXPECT_EQ(maps["subject"], "id:P-017");
  // Read back and written again, the maps are those of the session, key for key.
  const json original = json::parse(test::read_text(*dir_ + "/alice-smith-2026/maps.json"));
  for (const auto& [key, value] : original.items()) EXPECT_EQ(maps[key], value) << key;
  EXPECT_EQ(maps.size(), original.size());
}

TEST_F(Export, RefusesWhatItCannotExportAndWritesNothing) {
  auto fails = [](const std::string& args, const std::string& needle) {
    auto r = test::run_catra("export " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  };
  const std::string out = *dir_ + "/refused";
  // A folder that is not a session, and an unfinished session (killed
  // before its maps), after a good one: no output at all.
  fs::create_directories(*dir_ + "/empty");
  fails(session("bob-jones") + " " + session("empty") + " --out " + test::shell_quote(out), "no session.sqlite");
  auto partial = test::run_catra("screen --quiet --eye " + test::shell_quote(test::eye_path("e2-nuclear")) +
                                 " --max-responses 20 --out " + session("unfinished"));
  ASSERT_EQ(partial.exit_code, 0) << partial.err;
  fs::remove(*dir_ + "/unfinished/maps.json");
  fails(session("bob-jones") + " " + session("unfinished") + " --out " + test::shell_quote(out), "has not finished");
  // A log not marked finished, though its maps.json is there.
  ASSERT_EQ(test::run_catra("screen --quiet --eye " + test::shell_quote(test::eye_path("e2-nuclear")) +
                            " --max-responses 20 --out " + session("unmarked")).exit_code, 0);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((*dir_ + "/unmarked/session.sqlite").c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, "DELETE FROM meta WHERE key = 'finished';", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  fails(session("unmarked") + " --out " + test::shell_quote(out), "has not finished");
  fails(session("nowhere") + " --out " + test::shell_quote(out), "nowhere");
  // The output may not be a session folder, hold one or lie inside one,
  // however it is spelled; a folder given twice is refused.
  fails(session("bob-jones") + " --out " + session("bob-jones"), "is, holds or lies inside the session folder");
  fails(session("bob-jones") + " --out " + test::shell_quote(*dir_ + "/bob-jones/"), "is, holds or lies inside");
  fails(session("bob-jones") + " --force --out " + test::shell_quote(*dir_), "is, holds or lies inside");
  fails(session("bob-jones") + " --out " + test::shell_quote(*dir_ + "/bob-jones/images/x"), "is, holds or lies inside");
  fails(session("bob-jones") + " " + test::shell_quote(*dir_ + "/./bob-jones/") + " --out " + test::shell_quote(out),
        "given twice");
  // --force replaces an earlier export only.
  test::write_text(*dir_ + "/notes/keep.txt", "a folder of something else\n");
  fails(session("bob-jones") + " --force --out " + test::shell_quote(*dir_ + "/notes"), "not an earlier export");
  EXPECT_TRUE(fs::exists(*dir_ + "/notes/keep.txt"));
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(*dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
  }
  // An existing output is replaced only with --force (a trailing slash is
  // the same folder).
  ASSERT_EQ(test::run_catra("export --quiet " + session("bob-jones") + " --out " + test::shell_quote(out + "/")).exit_code, 0);
  fails(session("bob-jones") + " --out " + test::shell_quote(out), "--force");
  // alice's identifier was kept as given, so exporting it needs the salt
  // (with none named, the machine's ~/.config/catra/subject-salt: there only
  // when some earlier run made it, so the test would depend on the order tests run in).
  auto forced = test::run_catra("export --quiet --force " + session("alice-smith-2026") + " --subject-salt " +
                                test::shell_quote(*salt_) + " --out " + test::shell_quote(out));
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(read_csv(out + "/sessions.csv").size(), 2u);
  for (const auto& e : fs::directory_iterator(*dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".old-"), std::string::npos) << e.path();
  }
  // A session whose maps.json is of another session is refused.
  fs::copy_file(*dir_ + "/alice-smith-2026/maps.json", *dir_ + "/unfinished/maps.json");
  fails(session("unfinished") + " --out " + test::shell_quote(*dir_ + "/mixed"), "not of one session");
}

TEST_F(Export, AnIdentifierKeptAsGivenIsNeverHashedWithANewSalt) {
  // No salt on this machine and none given: refused, not hashed with a salt
  // made up now, whose hashes would match no other site's.
  const std::string home = *dir_ + "/empty-home";
  fs::create_directories(home);
  const std::string cmd = "env -u XDG_CONFIG_HOME HOME=" + test::shell_quote(home) + " " + CATRA_BINARY + " export " +
                          session("alice-smith-2026") + " --out " + test::shell_quote(*dir_ + "/nosalt2") + " 2>" +
                          test::shell_quote(*dir_ + "/nosalt2.err");
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_NE(test::read_text(*dir_ + "/nosalt2.err").find("no salt file"), std::string::npos);
  EXPECT_FALSE(fs::exists(home + "/.config/catra/subject-salt"));
  EXPECT_FALSE(fs::exists(*dir_ + "/nosalt2"));
}

// A folder nobody may write (an archive, another user's): read without its
// lock, the log opened immutable; exported whole. Run as user nobody, as in
// Session.AReadOnlyFolderIsRefusedUntouchedAndResumesOnceWritable.
TEST_F(Export, AReadOnlySessionFolderIsExported) {
  const std::string ro = *dir_ + "/archive";
  fs::copy(*dir_ + "/bob-jones", ro, fs::copy_options::recursive);
  fs::remove(ro + "/.catra.lock");
  using fs::perms;
  const perms file = perms::owner_read | perms::group_read | perms::others_read;
  for (const auto& e : fs::recursive_directory_iterator(ro)) {
    fs::permissions(e.path(), e.is_directory() ? file | perms::owner_exec | perms::group_exec | perms::others_exec : file);
  }
  fs::permissions(ro, file | perms::owner_exec | perms::group_exec | perms::others_exec);
  const std::string writable = *dir_ + "/for-nobody";
  fs::create_directories(writable);
  fs::permissions(writable, perms::all);
  const std::string catra = writable + "/catra";
  fs::copy_file(CATRA_BINARY, catra);
  auto listing = [&ro]() {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(ro)) {
      if (e.is_regular_file()) files[e.path().string()] = test::read_text(e.path().string());
    }
    return files;
  };
  const auto before = listing();
  const std::string as_user = ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
  const int rc = std::system((as_user + test::shell_quote(catra) + " export --quiet " + test::shell_quote(ro) +
                              " --out " + test::shell_quote(writable + "/out") + " 2>" +
                              test::shell_quote(writable + "/err")).c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 0) << test::read_text(writable + "/err");
  EXPECT_EQ(read_csv(writable + "/out/trials.csv").size(), 151u);  // the header and 150 answers
  EXPECT_TRUE(listing() == before) << "the read-only session folder changed";
  fs::permissions(ro, perms::owner_all);
}

TEST_F(Export, ASessionBeingWrittenIsNotRead) {
  // A session in use is refused by name: this process holds its lock, as a
  // running `catra screen` would (engine/session/folder_lock.h).
  const std::string held = *dir_ + "/bob-jones";
  {
    auto lock = FolderLock::acquire(held, "session");
    ASSERT_TRUE(lock.ok()) << lock.error().message;
    auto r = test::run_catra("export " + test::shell_quote(held) + " --out " + test::shell_quote(*dir_ + "/locked"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("in use by process " + std::to_string(::getpid())), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(*dir_ + "/locked"));
  }
  EXPECT_EQ(test::run_catra("export --quiet " + test::shell_quote(held) + " --out " + test::shell_quote(*dir_ + "/locked")).exit_code, 0);
}

}  // namespace
}  // namespace catra
