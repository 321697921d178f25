// The session log's schema over time (issue 12): a frozen log of every
// schema version (tests/golden/logs/) opens, is migrated, keeps every answer,
// and resumes to the maps of the same session run today; a newer version
// than this catra knows is refused.
#include "engine/session/session_log.h"

#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace catra {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string query(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string out;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK) {
      while (sqlite3_step(st) == SQLITE_ROW) {
        const unsigned char* t = sqlite3_column_text(st, 0);
        out += (out.empty() ? "" : "\n") + std::string(t ? reinterpret_cast<const char*>(t) : "");
      }
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}

json without_timings(const std::string& maps_path) {
  json j = json::parse(test::read_text(maps_path));
  j.erase("planner_ms");
  return j;
}

TEST(SessionLog, FrozenLogsOfEveryVersionOpenReplayAndResume) {
  const std::string dir = test::temp_dir("session-log-frozen");
  const std::string golden = std::string(CATRA_TEST_DATA) + "/logs/schema-1-phone-paper.sqlite";
  const std::string resumed = dir + "/resumed";
  fs::create_directories(resumed);
  fs::copy_file(golden, resumed + "/session.sqlite");
  const std::string db = resumed + "/session.sqlite";
  const std::string answers_before = query(db, "SELECT idx || ' ' || response_json FROM trials ORDER BY idx");
  ASSERT_EQ(query(db, "SELECT count(*) FROM trials"), "44");

  // Opened directly: migrated to today's version, the record and trials intact.
  {
    auto log = SessionLog::open(db);
    ASSERT_TRUE(log.ok()) << log.error().message;
    EXPECT_EQ(log.value()->record().seed, 5u);
    EXPECT_EQ(log.value()->record().prototype_name, "phone");
    EXPECT_EQ(log.value()->record().subject, "");
    auto trials = log.value()->trials();
    ASSERT_TRUE(trials.ok()) << trials.error().message;
    EXPECT_EQ(trials.value().size(), 44u);
  }
  EXPECT_EQ(query(db, "SELECT value FROM meta WHERE key = 'schema_version'"), std::to_string(kSessionLogSchemaVersion));
  EXPECT_NE(query(db, "SELECT value FROM meta WHERE key = 'migrated_from_1_utc'"), "");
  EXPECT_EQ(query(db, "PRAGMA integrity_check"), "ok");

  // Resumed: every logged answer kept, and the end is today's uninterrupted session.
  auto r = test::run_catra("screen --quiet --resume " + test::shell_quote(resumed));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(query(db, "SELECT idx || ' ' || response_json FROM trials WHERE idx < 44 ORDER BY idx"), answers_before);
  auto fresh = test::run_catra("screen --quiet --eye " + test::shell_quote(test::eye_path("e2-nuclear")) +
                               " --prototype phone --strategy paper --seed 5 --out " + test::shell_quote(dir + "/fresh"));
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  json a = without_timings(resumed + "/maps.json"), b = without_timings(dir + "/fresh/maps.json");
  EXPECT_EQ(a, b);
}

TEST(SessionLog, ALogOfANewerSchemaIsRefusedUntouched) {
  const std::string dir = test::temp_dir("session-log-newer");
  fs::copy_file(std::string(CATRA_TEST_DATA) + "/logs/schema-1-phone-paper.sqlite", dir + "/session.sqlite");
  const std::string db = dir + "/session.sqlite";
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "UPDATE meta SET value = '99' WHERE key = 'schema_version';", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(h);
  auto log = SessionLog::open(db);
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.error().message.find("schema version 99 was written by a newer catra"), std::string::npos)
      << log.error().message;
  EXPECT_EQ(query(db, "SELECT value FROM meta WHERE key = 'schema_version'"), "99");
}

// `catra export` reads a log without changing it: an old schema is read as
// it is (no migration, no subject), every answer there, the file untouched.
TEST(SessionLog, ReadOnlyOpenReadsAnOldLogWithoutMigratingIt) {
  const std::string dir = test::temp_dir("session-log-read-only");
  const std::string db = dir + "/session.sqlite";
  fs::copy_file(std::string(CATRA_TEST_DATA) + "/logs/schema-1-phone-paper.sqlite", db);
  const std::string before = test::read_text(db);
  {
    auto log = SessionLog::open_read_only(db);
    ASSERT_TRUE(log.ok()) << log.error().message;
    EXPECT_EQ(log.value()->record().schema_version, 1);
    EXPECT_EQ(log.value()->record().subject, "");
    EXPECT_EQ(log.value()->record().prototype_name, "phone");
    auto trials = log.value()->trials();
    ASSERT_TRUE(trials.ok());
    EXPECT_EQ(static_cast<int>(trials.value().size()), std::stoi(query(db, "SELECT COUNT(*) FROM trials")));
    EXPECT_FALSE(log.value()->append(trials.value().back().trial, 0.0).ok());  // read-only
  }
  EXPECT_EQ(test::read_text(db), before);
  EXPECT_EQ(query(db, "SELECT value FROM meta WHERE key = 'schema_version'"), "1");
}

// Issue 12: who was measured is kept as a salted hash unless asked; the same
// subject with the same salt hashes the same, so repeatability can group it.
TEST(SessionLog, SubjectsAreKeptAsSaltedHashesUnlessAsked) {
  const std::string dir = test::temp_dir("session-subject");
  const std::string salt = test::write_text(dir + "/salt", "a-study-salt-of-enough-length\n");
  const std::string eye = test::shell_quote(test::eye_path("e2-nuclear"));
  auto run = [&](const std::string& out, const std::string& extra) {
    auto r = test::run_catra("screen --quiet --strategy paper --max-responses 5 --eye " + eye + " --out " +
                             test::shell_quote(dir + "/" + out) + " " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(test::read_text(dir + "/" + out + "/maps.json")).value("subject", "");
  };
  const std::string a = run("a", "--subject P-017 --subject-salt " + test::shell_quote(salt));
  const std::string b = run("b", "--subject P-017 --subject-salt " + test::shell_quote(salt) + " --seed 2");
  const std::string c = run("c", "--subject P-018 --subject-salt " + test::shell_quote(salt));
  const std::string kept = run("d", "--subject P-017 --keep-subject-id");
  EXPECT_EQ(a.rfind("hmac-sha256:", 0), 0u) << a;
  EXPECT_EQ(a.size(), std::string("hmac-sha256:").size() + 64);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(a.find("P-017"), std::string::npos);
  EXPECT_EQ(query(dir + "/a/session.sqlite", "SELECT count(*) FROM session WHERE subject LIKE '%P-017%'"), "0");
  EXPECT_EQ(kept, "id:P-017");
  EXPECT_EQ(run("e", ""), "");  // none given, none kept
  auto refused = test::run_catra("screen --quiet --keep-subject-id --out " + test::shell_quote(dir + "/f"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--subject"), std::string::npos) << refused.err;
}

// Anyone may read a live session's log (a monitor, `sqlite3` by hand, the
// tests that kill a running session). A reader's lock must make the session
// wait a moment, never stop it: before the busy timeout, a reader that opened
// the file in the instant before it was in write-ahead-log mode stopped the
// session with "database is locked" (the CI failure of stop 24).
TEST(SessionLog, AReaderOfALiveLogNeverStopsTheSession) {
  const std::string dir = test::temp_dir("session-log-reader");
  SessionRecord record;
  record.options_json = "{}";
  record.prototype_name = "dual_lcd";
  record.observer = "simulated";
  record.software_version = "test";
  std::atomic<bool> done{false};
  std::atomic<int> path_index{0};
  std::atomic<int> reads{0};
  // The reader opens whatever log is being created, as fast as it can.
  // (Without the busy timeout, 26 of these 60 logs failed to be created here.)
  std::thread reader([&] {
    while (!done) {
      const std::string path = dir + "/" + std::to_string(path_index.load()) + ".sqlite";
      std::error_code ec;
      if (!fs::exists(path, ec)) {
        std::this_thread::yield();
        continue;
      }
      sqlite3* db = nullptr;
      if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
        sqlite3_stmt* st = nullptr;
        if (sqlite3_prepare_v2(db, "SELECT COUNT(*) FROM meta", -1, &st, nullptr) == SQLITE_OK &&
            sqlite3_step(st) == SQLITE_ROW) {
          ++reads;
        }
        sqlite3_finalize(st);
      }
      sqlite3_close(db);
    }
  });
  for (int k = 0; k < 60; ++k) {
    path_index = k;
    auto log = SessionLog::create(dir + "/" + std::to_string(k) + ".sqlite", record);
    EXPECT_TRUE(log.ok()) << "log " << k << ": " << log.error().message;
  }
  done = true;
  reader.join();
  EXPECT_GT(reads.load(), 0);  // the reader did read the logs as they were made
}

// A writer that holds the log for a moment (another connection's write
// transaction) delays an answer's write; it does not lose it.
TEST(SessionLog, AnAnswerWaitsForAnotherWritersTransaction) {
  const std::string dir = test::temp_dir("session-log-wait");
  const std::string db = dir + "/session.sqlite";
  fs::copy_file(std::string(CATRA_TEST_DATA) + "/logs/schema-1-phone-paper.sqlite", db);
  auto log = SessionLog::open(db);
  ASSERT_TRUE(log.ok()) << log.error().message;
  auto trials = log.value()->trials();
  ASSERT_TRUE(trials.ok());
  Trial next = trials.value().back().trial;
  next.index = static_cast<int>(trials.value().size());

  sqlite3* other = nullptr;
  const int opened = sqlite3_open(db.c_str(), &other);
  const int began = opened == SQLITE_OK ? sqlite3_exec(other, "BEGIN IMMEDIATE;", nullptr, nullptr, nullptr) : opened;
  if (began != SQLITE_OK) sqlite3_close(other);
  ASSERT_EQ(opened, SQLITE_OK);
  ASSERT_EQ(began, SQLITE_OK);
  std::thread release([other] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    sqlite3_exec(other, "COMMIT;", nullptr, nullptr, nullptr);
  });
  const Status appended = log.value()->append(next, 0.0);  // while `other` holds the write lock
  release.join();
  sqlite3_close(other);
  EXPECT_TRUE(appended.ok()) << appended.error().message;
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM trials"), std::to_string(next.index + 1));
}

}  // namespace
}  // namespace catra
