// `catra export` (issue 12, docs/export.md): what a study may share of its
// finished sessions, in tidy tables for R, pandas or a spreadsheet.
//
//   OUT/sessions.csv          one row per session: who (the subject's hash),
//                             what (prototype, strategy, observer), the outcome
//   OUT/cells.csv             one row per cell and map: x_mm, y_mm, map, mean, sd, p_opaque
//   OUT/trials.csv            one row per answer: what was shown, the answer, its time
//   OUT/sessions/sNNN/maps.json   the session's maps (session-output.md)
//   OUT/sessions/sNNN/setup.json  prototype, options, seed, software version
//   OUT/README.txt            what each file holds and what was left out
//   OUT/MANIFEST.sha256       the files' SHA-256 (`sha256sum -c MANIFEST.sha256`)
//
// Left out, because they can identify a person or a site: the session
// folders' names and every path (the eye file's, the folder its images
// were found in), the log's creation and migration times, an identifier
// kept as given (hashed unless asked to keep it), and the SQLite log
// itself. Sessions are numbered s001, s002, ... in the order given.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/base/error.h"

namespace catra {

struct ExportRequest {
  std::vector<std::string> session_dirs;
  std::string out_dir;
  // Keep a subject identifier stored as given ("id:TEXT") as it is; else it
  // is replaced by hash_subject(TEXT).
  bool keep_subject_id = false;
  // "hmac-sha256:HEX" of an identifier; called only for a session that kept
  // its identifier as given, so that a salt is needed only then.
  std::function<Result<std::string>(const std::string& id)> hash_subject;
  // Replace an existing, non-empty `out_dir`.
  bool force = false;
};

struct ExportSummary {
  int sessions = 0;
  int cell_rows = 0;
  int trial_rows = 0;
  std::vector<std::string> written;  // every file, relative to out_dir
};

// Writes the export into a scratch folder beside `out_dir` and renames it
// into place once whole: a failure leaves no partial export. Each session
// folder is locked while it is read (FolderLock), so that none is written
// meanwhile; a folder this process cannot write is read without the lock,
// its log opened immutable. Errors name the folder and the rule (an
// unfinished session, a log and maps.json that disagree, an output that is a
// session folder, holds one or is not an earlier export); `write_failed` is
// set when the inputs were good but writing the export failed (exit 1).
Result<ExportSummary> export_sessions(const ExportRequest& request, bool* write_failed = nullptr);

}  // namespace catra
