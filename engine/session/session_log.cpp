#include "engine/session/session_log.h"

#include <sqlite3.h>
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/session/trial_json.h"

namespace catra {

namespace {

// A prepared statement that finalises itself.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() { return stmt_; }
  void bind(int k, const std::string& v) { sqlite3_bind_text(stmt_, k, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT); }
  void bind(int k, double v) { sqlite3_bind_double(stmt_, k, v); }
  void bind(int k, std::int64_t v) { sqlite3_bind_int64(stmt_, k, v); }
  std::string text(int col) {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

constexpr const char* kCreateSql = R"sql(
PRAGMA journal_mode = WAL;
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE session (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  options_json TEXT NOT NULL,
  seed INTEGER NOT NULL,
  prototype_name TEXT NOT NULL,
  prototype_toml TEXT NOT NULL,
  eye_label TEXT NOT NULL,
  eye_toml TEXT NOT NULL,
  eye_base_dir TEXT NOT NULL,
  observer TEXT NOT NULL,
  software_version TEXT NOT NULL,
  subject TEXT NOT NULL DEFAULT '');
CREATE TABLE trials (
  idx INTEGER PRIMARY KEY,
  task TEXT NOT NULL,
  presented_json TEXT NOT NULL,
  response_json TEXT NOT NULL,
  response_time_s REAL NOT NULL,
  session_time_s REAL NOT NULL,
  realigned INTEGER NOT NULL,
  planner_ms REAL NOT NULL);
)sql";

}  // namespace

// Long enough for any reader's transaction, short enough that a log another
// process really holds fails while the person is still there to hear why.
constexpr int kBusyTimeoutMs = 5000;

SessionLog::SessionLog(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);
}

SessionLog::~SessionLog() { sqlite3_close(db_); }

// What a failed write means for the person's answers: a full disk, a file
// size limit or a read-only folder stops the session with every answer up to
// the last one kept (each is committed before the next stimulus), and the
// session continues with --resume once the cause is gone.
static std::string storage_hint(int code) {
  switch (code & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
      return " (no room or no permission to write: the disk may be full or the folder read-only; every answer "
             "logged so far is kept, and `catra screen --resume` continues the session once it can write again)";
    default:
      return "";
  }
}

Error SessionLog::sql_error(const std::string& what) const {
  return Error{path_ + ": session log " + what + ": " + sqlite3_errmsg(db_) + storage_hint(sqlite3_extended_errcode(db_))};
}

Status SessionLog::exec(const std::string& sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
    Error e{path_ + ": session log: " + (msg ? msg : "error") + storage_hint(sqlite3_extended_errcode(db_))};
    sqlite3_free(msg);
    return e;
  }
  return {};
}

Result<std::unique_ptr<SessionLog>> SessionLog::create(const std::string& path, const SessionRecord& r) {
  if (std::filesystem::exists(path)) return Error{path + ": a session log already exists here (use --resume to continue it)"};
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    Error e{path + ": cannot create the session log: " + sqlite3_errmsg(db) + storage_hint(sqlite3_extended_errcode(db))};
    sqlite3_close(db);
    return e;
  }
  std::unique_ptr<SessionLog> log(new SessionLog(db, path));
  CATRA_TRY(log->exec("PRAGMA synchronous = FULL;"));
  // A short write-ahead log (64 pages, 256 KB, not SQLite's 4 MB): a nearly full
  // disk still takes a session, and the log file holds the answers sooner.
  CATRA_TRY(log->exec("PRAGMA wal_autocheckpoint = 64;"));
  CATRA_TRY(log->exec(kCreateSql));
  CATRA_TRY(log->exec("BEGIN;"));
  {
    Statement m(db, "INSERT INTO meta(key, value) VALUES ('schema_version', ?1), ('software_version', ?2), ('created_utc', strftime('%Y-%m-%dT%H:%M:%SZ','now'));");
    if (!m.ok()) return log->sql_error("prepare");
    m.bind(1, std::to_string(kSessionLogSchemaVersion));
    m.bind(2, r.software_version);
    if (sqlite3_step(m.get()) != SQLITE_DONE) return log->sql_error("write");
    Statement s(db, "INSERT INTO session VALUES (1, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10);");
    if (!s.ok()) return log->sql_error("prepare");
    s.bind(1, r.options_json);
    s.bind(2, static_cast<std::int64_t>(r.seed));
    s.bind(3, r.prototype_name);
    s.bind(4, r.prototype_toml);
    s.bind(5, r.eye_label);
    s.bind(6, r.eye_toml);
    s.bind(7, r.eye_base_dir);
    s.bind(8, r.observer);
    s.bind(9, r.software_version);
    s.bind(10, r.subject);
    if (sqlite3_step(s.get()) != SQLITE_DONE) return log->sql_error("write");
  }
  CATRA_TRY(log->exec("COMMIT;"));
  log->record_ = r;
  return log;
}

Result<std::unique_ptr<SessionLog>> SessionLog::open_existing(const std::string& path, bool read_only) {
  if (!std::filesystem::is_regular_file(path)) return Error{path + ": no session log here"};
  // Read-only: a URI with mode=ro; in a folder this process cannot write,
  // also immutable=1, since a write-ahead-log database cannot otherwise be
  // opened there (SQLite needs to make its -shm file beside it). Immutable
  // reads ignore a -wal file: the answers of a log not closed cleanly may be
  // missing, which `catra export` catches (its response count must match
  // maps.json) and refuses rather than exporting less.
  std::string name = path;
  int flags = SQLITE_OPEN_READWRITE;
  if (read_only) {
    const std::string dir = std::filesystem::absolute(path).parent_path().string();
    name = "file:";
    for (char c : std::filesystem::absolute(path).string()) {
      if (c == '%' || c == '?' || c == '#' || c == ' ') {
        char hex[4];
        std::snprintf(hex, sizeof hex, "%%%02X", static_cast<unsigned char>(c));
        name += hex;
      } else {
        name += c;
      }
    }
    name += ::access(dir.c_str(), W_OK) == 0 ? "?mode=ro" : "?mode=ro&immutable=1";
    flags = SQLITE_OPEN_READONLY | SQLITE_OPEN_URI;
  }
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(name.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    Error e{path + ": cannot open the session log: " + sqlite3_errmsg(db)};
    sqlite3_close(db);
    return e;
  }
  std::unique_ptr<SessionLog> log(new SessionLog(db, path));
  if (!read_only) {
    CATRA_TRY(log->exec("PRAGMA synchronous = FULL;"));
    // A short write-ahead log (64 pages, 256 KB, not SQLite's 4 MB): a nearly
    // full disk still takes a session, and the log file holds the answers sooner.
    CATRA_TRY(log->exec("PRAGMA wal_autocheckpoint = 64;"));
  }
  CATRA_TRY(log->read_record(/*migrate=*/!read_only));
  return log;
}

Result<std::unique_ptr<SessionLog>> SessionLog::open(const std::string& path) { return open_existing(path, false); }

Result<std::unique_ptr<SessionLog>> SessionLog::open_read_only(const std::string& path) {
  return open_existing(path, true);
}

Status SessionLog::read_record(bool migrate) {
  {
    Statement m(db_, "SELECT value FROM meta WHERE key = 'schema_version';");
    if (!m.ok() || sqlite3_step(m.get()) != SQLITE_ROW) return Error{path_ + ": not a catra session log (no schema version)"};
    const std::string v = m.text(0);
    int version = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), version);
    if (ec != std::errc() || end != v.data() + v.size() || version < 1) return Error{path_ + ": session log schema version `" + v + "` is not a version"};
    if (version > kSessionLogSchemaVersion) {
      return Error{path_ + ": session log schema version " + v + " was written by a newer catra (this one reads 1 to " +
                   std::to_string(kSessionLogSchemaVersion) + ")"};
    }
    if (version < kSessionLogSchemaVersion && migrate) CATRA_TRY(migrate_from(version));
    if (!migrate) record_.schema_version = version;
  }
  // Unmigrated, a version-1 log has no subject column.
  const char* subject_column = record_.schema_version >= 2 ? "subject" : "''";
  const std::string sql = std::string("SELECT options_json, seed, prototype_name, prototype_toml, eye_label, eye_toml, "
                                      "eye_base_dir, observer, software_version, ") +
                          subject_column + " FROM session WHERE id = 1;";
  Statement s(db_, sql.c_str());
  if (!s.ok() || sqlite3_step(s.get()) != SQLITE_ROW) return Error{path_ + ": session log has no session record"};
  record_.options_json = s.text(0);
  record_.seed = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 1));
  record_.prototype_name = s.text(2);
  record_.prototype_toml = s.text(3);
  record_.eye_label = s.text(4);
  record_.eye_toml = s.text(5);
  record_.eye_base_dir = s.text(6);
  record_.observer = s.text(7);
  record_.software_version = s.text(8);
  record_.subject = s.text(9);
  return {};
}

// Each step in one transaction: a log is at one version or the next, never
// in between, whatever stops the process (the steps are SQLite DDL, which
// is transactional). The log records when it was migrated and from what.
Status SessionLog::migrate_from(int version) {
  CATRA_TRY(exec("BEGIN IMMEDIATE;"));
  auto step = [&]() -> Status {
    if (version < 2) CATRA_TRY(exec("ALTER TABLE session ADD COLUMN subject TEXT NOT NULL DEFAULT '';"));
    Statement m(db_, "UPDATE meta SET value = ?1 WHERE key = 'schema_version';");
    if (!m.ok()) return sql_error("prepare");
    m.bind(1, std::to_string(kSessionLogSchemaVersion));
    if (sqlite3_step(m.get()) != SQLITE_DONE) return sql_error("migrate");
    Statement note(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES (?1, strftime('%Y-%m-%dT%H:%M:%SZ','now'));");
    if (!note.ok()) return sql_error("prepare");
    note.bind(1, "migrated_from_" + std::to_string(version) + "_utc");
    if (sqlite3_step(note.get()) != SQLITE_DONE) return sql_error("migrate");
    return {};
  }();
  if (!step.ok()) {
    (void)exec("ROLLBACK;");
    return Error{step.error().message + " (migrating from schema version " + std::to_string(version) + ")"};
  }
  return exec("COMMIT;");
}

Result<std::vector<LoggedTrial>> SessionLog::trials() const {
  std::vector<LoggedTrial> out;
  Statement s(db_, "SELECT idx, presented_json, response_json, session_time_s, planner_ms FROM trials ORDER BY idx;");
  if (!s.ok()) return sql_error("read");
  while (sqlite3_step(s.get()) == SQLITE_ROW) {
    LoggedTrial lt;
    lt.trial.index = sqlite3_column_int(s.get(), 0);
    if (lt.trial.index != static_cast<int>(out.size())) return Error{path_ + ": session log has a gap in its trials"};
    auto pj = nlohmann::json::parse(s.text(1), nullptr, false);
    auto rj = nlohmann::json::parse(s.text(2), nullptr, false);
    auto p = presented_from_json(pj);
    CATRA_TRY(p);
    auto r = response_from_json(rj);
    CATRA_TRY(r);
    lt.trial.presented = p.value();
    lt.trial.response = r.value();
    lt.trial.session_time_s = sqlite3_column_double(s.get(), 3);
    lt.planner_ms = sqlite3_column_double(s.get(), 4);
    out.push_back(lt);
  }
  return out;
}

Status SessionLog::append(const Trial& t, double planner_ms) {
  Statement s(db_, "INSERT INTO trials VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8);");
  if (!s.ok()) return sql_error("prepare");
  s.bind(1, static_cast<std::int64_t>(t.index));
  s.bind(2, std::string(task_name(t.presented.stimulus.task)));
  s.bind(3, presented_to_json(t.presented).dump());
  s.bind(4, response_to_json(t.response).dump());
  s.bind(5, t.response.response_time_s);
  s.bind(6, t.session_time_s);
  s.bind(7, static_cast<std::int64_t>(t.response.realigned));
  s.bind(8, planner_ms);
  // Autocommit: the row is durable (synchronous=FULL) when step returns.
  if (sqlite3_step(s.get()) != SQLITE_DONE) return sql_error("write");
  return {};
}

Status SessionLog::mark_finished(const std::string& reason) {
  Statement s(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES ('finished', ?1);");
  if (!s.ok()) return sql_error("prepare");
  s.bind(1, reason);
  if (sqlite3_step(s.get()) != SQLITE_DONE) return sql_error("write");
  return {};
}

Result<bool> SessionLog::finished() const {
  Statement s(db_, "SELECT value FROM meta WHERE key = 'finished';");
  if (!s.ok()) return sql_error("read");
  return sqlite3_step(s.get()) == SQLITE_ROW;
}

}  // namespace catra
