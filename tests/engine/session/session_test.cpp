// The session: deterministic for a seed, every response in the SQLite log
// before the next stimulus, and `--resume` after a SIGKILL ending with exactly
// the maps and response count of the uninterrupted session.
#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/session/session_log.h"
#include "tests/test_support.h"

namespace catra {
namespace {

using nlohmann::json;

// maps.json without the wall-clock planner timings, which no seed fixes.
json deterministic_part(const std::string& maps_path) {
  json j = json::parse(test::read_text(maps_path));
  j.erase("planner_ms");
  return j;
}

// The single integer a query returns, or -1 when it cannot be read (yet): a
// live session may still be creating its schema, or hold the write lock for a
// moment. Callers assert on the number.
int count_rows(const std::string& db_path, const char* sql) {
  sqlite3* db = nullptr;
  int n = -1;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 10000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
      n = sqlite3_column_int(st, 0);
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return n;
}

TEST(Session, SameSeedSameMapsOtherSeedOtherAnswers) {
  const std::string dir = test::temp_dir("session-determinism");
  const std::string eye = test::eye_path("e4-psc");
  for (const char* name : {"a", "b"}) {
    auto r = test::run_catra("screen --quiet --eye " + eye + " --seed 3 --out " + dir + "/" + name);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto r = test::run_catra("screen --quiet --eye " + eye + " --seed 4 --out " + dir + "/c");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(deterministic_part(dir + "/a/maps.json"), deterministic_part(dir + "/b/maps.json"));
  EXPECT_NE(deterministic_part(dir + "/a/maps.json")["duration_s"], deterministic_part(dir + "/c/maps.json")["duration_s"]);
}

TEST(Session, LogHoldsEveryResponseAndTheSetup) {
  const std::string dir = test::temp_dir("session-log");
  auto r = test::run_catra("screen --quiet --prototype dual_lcd --eye " + test::eye_path("e2-nuclear") + " --seed 9 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json maps = json::parse(test::read_text(dir + "/maps.json"));
  const std::string db = dir + "/session.sqlite";
  EXPECT_EQ(count_rows(db, "SELECT COUNT(*) FROM trials"), maps["responses"]["total"].get<int>());
  EXPECT_EQ(count_rows(db, "SELECT COUNT(*) FROM trials WHERE task = 'psf'"), maps["responses"]["psf"].get<int>());
  EXPECT_EQ(count_rows(db, "SELECT CAST(value AS INTEGER) FROM meta WHERE key = 'schema_version'"), kSessionLogSchemaVersion);
  EXPECT_EQ(count_rows(db, "SELECT seed FROM session"), 9);
  EXPECT_EQ(count_rows(db, "SELECT COUNT(*) FROM session WHERE prototype_toml LIKE '%layer_gap_mm = 24%' "
                           "AND eye_toml LIKE '%e2-nuclear%' AND options_json LIKE '%\"strategy\":\"bayes\"%' "
                           "AND software_version <> ''"), 1);
  // Session time is the running sum of response times.
  EXPECT_EQ(count_rows(db, "SELECT COUNT(*) FROM trials t JOIN trials p ON p.idx = t.idx - 1 "
                           "WHERE abs(t.session_time_s - p.session_time_s - t.response_time_s) > 1e-9"), 0);
}

TEST(Session, MaxResponsesStopsTheSession) {
  const std::string dir = test::temp_dir("session-max");
  auto r = test::run_catra("screen --eye " + test::eye_path("e2-nuclear") + " --max-responses 37 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("stopped: max-responses"), std::string::npos) << r.out;
  const json maps = json::parse(test::read_text(dir + "/maps.json"));
  EXPECT_EQ(maps["responses"]["total"], 37);
}

// Starts `catra ARGS` as a child process; returns its pid.
pid_t spawn_catra(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string bin = CATRA_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

TEST(Session, ResumeAfterSigkillEndsWithTheUninterruptedMaps) {
  const std::string dir = test::temp_dir("session-resume");
  // Drift, fatigue and realignments: its session would run to ~4000 answers
  // (16 realignments); the first 300, which the limit keeps, hold fatigue,
  // drift and two realignments (answers 171 and 280 at seed 6; until issue 26
  // this was seed 1, realigned at 132 and 283, and until issue 27 seed 21
  // with 600 answers: the same events in half the answers, and every run of
  // the test replays them). The
  // limit is part of the logged options, so the resumed runs stop there too.
  // scripts/crash_matrix.py kills every strategy on every prototype.
  const std::string eye = test::eye_path("e7-spots-tired");
  auto full = test::run_catra("screen --quiet --eye " + eye + " --seed 6 --max-responses 300 --out " + dir + "/full");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const json expected = deterministic_part(dir + "/full/maps.json");
  const int total = expected["responses"]["total"].get<int>();
  ASSERT_GT(total, 250);  // long enough to be killed twice, 100 answers apart

  // Kill a paced run twice at different points, resuming in between.
  const std::string killed = dir + "/killed";
  pid_t pid = spawn_catra(
      {"screen", "--quiet", "--eye", eye, "--seed", "6", "--max-responses", "300", "--out", killed, "--pace-ms", "2"});
  // Kill it once it has logged some answers (however loaded the machine is).
  for (int waited = 0; waited < 400; ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (std::filesystem::exists(killed + "/session.sqlite") &&
        count_rows(killed + "/session.sqlite", "SELECT COUNT(*) FROM trials") >= 100) {
      break;
    }
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const int logged = count_rows(killed + "/session.sqlite", "SELECT COUNT(*) FROM trials");
  EXPECT_GT(logged, 0);
  EXPECT_LT(logged, total);
  EXPECT_FALSE(std::filesystem::exists(killed + "/maps.json"));

  pid = spawn_catra({"screen", "--resume", killed, "--pace-ms", "2"});
  for (int waited = 0; waited < 400; ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (count_rows(killed + "/session.sqlite", "SELECT COUNT(*) FROM trials") >= logged + 100) break;
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  EXPECT_GE(count_rows(killed + "/session.sqlite", "SELECT COUNT(*) FROM trials"), logged);

  auto resumed = test::run_catra("screen --resume " + killed);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("resumed after"), std::string::npos);
  EXPECT_EQ(deterministic_part(killed + "/maps.json"), expected);
  EXPECT_EQ(count_rows(killed + "/session.sqlite", "SELECT COUNT(*) FROM trials"), total);
  EXPECT_GE(count_rows(killed + "/session.sqlite", "SELECT COUNT(*) FROM trials WHERE realigned = 1"), 2);
}

// Issue 12: one writer per session folder. While a session runs, a second
// `--resume` or `--force` into its folder is refused before it reads or
// writes anything, naming the process that has it; once that process is
// gone (killed: the kernel drops its lock), the session resumes.
TEST(Session, ASecondProcessCannotWriteARunningSession) {
  const std::string dir = test::temp_dir("session-lock");
  const std::string out = dir + "/s";
  const std::string eye = test::eye_path("e2-nuclear");
  const pid_t pid = spawn_catra({"screen", "--quiet", "--eye", eye, "--strategy", "paper", "--max-responses", "200",
                                 "--out", out, "--pace-ms", "20"});
  for (int waited = 0; waited < 400; ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (std::filesystem::exists(out + "/session.sqlite") &&
        count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials") >= 5) {
      break;
    }
  }
  const int before = count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials");
  ASSERT_GE(before, 5);
  const std::string holder = "in use by process " + std::to_string(pid);
  auto resume = test::run_catra("screen --resume " + out);
  EXPECT_EQ(resume.exit_code, 2) << resume.err;
  EXPECT_NE(resume.err.find(holder), std::string::npos) << resume.err;
  auto force = test::run_catra("screen --quiet --eye " + eye + " --out " + out + " --force");
  EXPECT_EQ(force.exit_code, 2) << force.err;
  EXPECT_NE(force.err.find(holder), std::string::npos) << force.err;
  // Untouched: the first process still owns a log that only grew.
  EXPECT_GE(count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials"), before);
  EXPECT_EQ(count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM session"), 1);

  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  auto resumed = test::run_catra("screen --quiet --resume " + out);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials"), 200);
}

// Issue 12: a read-only folder (a write-protected stick, an archive, another
// user's folder). Resuming there is refused before anything is read or
// written, with what to do; the log is byte for byte as it was, and the
// session resumes once the folder is writable. Permission bits do not stop
// root (CI runs as root), so the refused run is that of user nobody
// (setpriv), from a copy of catra that nobody can reach.
TEST(Session, AReadOnlyFolderIsRefusedUntouchedAndResumesOnceWritable) {
  namespace fs = std::filesystem;
  const std::string dir = test::temp_dir("session-read-only");
  const std::string out = dir + "/s";
  const pid_t pid = spawn_catra({"screen", "--quiet", "--eye", test::eye_path("e2-nuclear"), "--strategy", "paper",
                                 "--max-responses", "120", "--out", out, "--pace-ms", "20"});
  for (int waited = 0; waited < 400; ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(out + "/session.sqlite") && count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials") >= 10) break;
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const int logged = count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials");
  ASSERT_GE(logged, 10);

  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(out)) before[e.path().filename().string()] = test::read_text(e.path().string());
  auto set_writable = [&](bool writable) {
    using fs::perms;
    const perms file = writable ? perms::owner_read | perms::owner_write | perms::group_read | perms::others_read
                                : perms::owner_read | perms::group_read | perms::others_read;
    for (const auto& e : fs::directory_iterator(out)) fs::permissions(e.path(), file);
    fs::permissions(out, file | perms::owner_exec | perms::group_exec | perms::others_exec);
  };
  set_writable(false);
  const std::string catra = dir + "/catra";
  fs::copy_file(CATRA_BINARY, catra);
  const std::string as_user = ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
  const std::string err = dir + "/resume.err";
  const int rc = std::system((as_user + test::shell_quote(catra) + " screen --resume " + test::shell_quote(out) +
                              " >/dev/null 2>" + test::shell_quote(err)).c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  const std::string message = test::read_text(err);
  EXPECT_NE(message.find("the folder cannot be written"), std::string::npos) << message;
  EXPECT_NE(message.find("the session is untouched"), std::string::npos) << message;
  std::map<std::string, std::string> after;
  for (const auto& e : fs::directory_iterator(out)) after[e.path().filename().string()] = test::read_text(e.path().string());
  EXPECT_EQ(after, before);

  set_writable(true);
  auto resumed = test::run_catra("screen --quiet --resume " + out);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials"), 120);
}

// Issue 12: a full disk mid-session. The file-size limit (ulimit -f, with
// SIGXFSZ ignored, so that a write past it fails with EFBIG as a full disk's
// fails with ENOSPC) stands in for the disk, which a test cannot fill
// without root. The session stops with exit 1 and a message that says what
// to do; the log stays valid (integrity_check), holds what was answered, and
// resumes once there is room to the maps of the uninterrupted session.
TEST(Session, AFullDiskStopsCleanlyAndTheSessionResumes) {
  const std::string dir = test::temp_dir("session-disk-full");
  const std::string eye = test::eye_path("e2-nuclear");
  const std::string args = " --quiet --strategy paper --eye " + test::shell_quote(eye) + " --seed 7 --out ";
  auto full = test::run_catra("screen" + args + test::shell_quote(dir + "/full"));
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const json expected = deterministic_part(dir + "/full/maps.json");

  const std::string out = dir + "/limited";
  const std::string err = dir + "/limited.err";
  const std::string cmd = "sh -c \"trap '' XFSZ; ulimit -f 160; exec " + std::string(CATRA_BINARY) + " screen" + args +
                          test::shell_quote(out) + "\" 2>" + test::shell_quote(err);
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << test::read_text(err);
  const std::string message = test::read_text(err);
  EXPECT_NE(message.find("the disk may be full"), std::string::npos) << message;
  EXPECT_NE(message.find("--resume"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(out + "/maps.json"));
  const int logged = count_rows(out + "/session.sqlite", "SELECT COUNT(*) FROM trials");
  EXPECT_GT(logged, 0);
  EXPECT_LT(logged, expected["responses"]["total"].get<int>());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((out + "/session.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 0))), "ok");
  sqlite3_finalize(st);
  sqlite3_close(db);

  auto resumed = test::run_catra("screen --quiet --resume " + test::shell_quote(out));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(deterministic_part(out + "/maps.json"), expected);
}

TEST(Session, ResumeRefusesALogThatDoesNotReplay) {
  const std::string dir = test::temp_dir("session-tampered");
  auto r = test::run_catra("screen --quiet --eye " + test::eye_path("e2-nuclear") + " --max-responses 40 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(std::string(dir + "/session.sqlite").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE trials SET response_json = replace(response_json, '\"yes\":true', '\"yes\":false') "
                             "WHERE idx = 3; UPDATE trials SET response_json = replace(response_json, '\"yes\":false', "
                             "'\"yes\":true') WHERE idx = 2;", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  auto resumed = test::run_catra("screen --resume " + dir);
  EXPECT_EQ(resumed.exit_code, 2);
  EXPECT_NE(resumed.err.find("answered differently"), std::string::npos) << resumed.err;
  auto missing = test::run_catra("screen --resume " + dir + "/nowhere");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no session log"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace catra
