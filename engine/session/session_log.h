// The session log (architecture.md: "the source of truth"): one SQLite file
// per session holding the options, seed, prototype, eye and software version,
// a schema version, and one row per response. Each row is committed (WAL,
// synchronous=FULL) before `append` returns, so the next stimulus is never
// shown before the last answer is safe on disk, and a session killed at any
// moment, even by SIGKILL, loses nothing it had answered.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/base/error.h"
#include "engine/core/stimulus.h"

struct sqlite3;

namespace catra {

// Schema versions (docs/session-log.md): 1 the first; 2 adds session.subject.
// A log of an older version is migrated when it is opened to resume
// (SessionLog::open); one of a newer version is refused.
inline constexpr int kSessionLogSchemaVersion = 2;

// What the log records of how a session was set up; enough to rebuild it.
struct SessionRecord {
  std::string options_json;    // SessionOptions as JSON
  std::uint64_t seed = 0;
  std::string prototype_name;
  std::string prototype_toml;  // the whole prototype, as a prototype file
  std::string eye_label;       // the eye file's path, or "built-in default eye"
  std::string eye_toml;        // the eye file's text
  std::string eye_base_dir;    // where its images are resolved
  std::string observer;        // "simulated", ...
  std::string software_version;
  // Who was measured (issue 12): "" none, "hmac-sha256:HEX" (the identifier
  // given, salted and hashed: the default) or "id:TEXT" (as given, only with
  // --keep-subject-id). Nothing else identifying is kept.
  std::string subject;
  int schema_version = kSessionLogSchemaVersion;
};

struct LoggedTrial {
  Trial trial;
  double planner_ms = 0.0;  // wall time the strategy took to choose it (not replayed)
};

class SessionLog {
 public:
  ~SessionLog();
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;

  // Creates a new log; fails if the file exists.
  static Result<std::unique_ptr<SessionLog>> create(const std::string& path, const SessionRecord& record);
  // Opens an existing log for resuming; checks its schema version and
  // migrates an older log to this one.
  static Result<std::unique_ptr<SessionLog>> open(const std::string& path);
  // Opens an existing log to read (`catra export`): nothing is written, an
  // older schema is read as it is (a version-1 log has no subject: "").
  static Result<std::unique_ptr<SessionLog>> open_read_only(const std::string& path);

  const SessionRecord& record() const { return record_; }
  Result<std::vector<LoggedTrial>> trials() const;
  // Appends and commits one trial; its index must be the next one.
  Status append(const Trial& trial, double planner_ms);
  // Marks the session finished (a row in `meta`). Resuming a finished session
  // is allowed: it replays and writes the same maps.json again
  // (docs/session-log.md); `catra export` takes finished sessions only.
  Status mark_finished(const std::string& reason);
  Result<bool> finished() const;
  const std::string& path() const { return path_; }

 private:
  // Waits up to kBusyTimeoutMs for a lock another connection holds, rather
  // than failing at once: anyone may read a live session's log (a monitor, a
  // report, `sqlite3` by hand), and a reader's shared lock at the moment the
  // log is created (before it is in write-ahead-log mode) or checkpointed
  // would otherwise stop the session with "database is locked".
  SessionLog(sqlite3* db, std::string path);
  Status exec(const std::string& sql);
  Error sql_error(const std::string& what) const;
  static Result<std::unique_ptr<SessionLog>> open_existing(const std::string& path, bool read_only);
  Status read_record(bool migrate);
  Status migrate_from(int version);

  sqlite3* db_;
  std::string path_;
  SessionRecord record_;
};

}  // namespace catra
