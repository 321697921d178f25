// `catra export`: what a study may share of finished sessions (issue 12;
// studies/session_export.h, docs/export.md).
#include <iostream>

#include "apps/commands.h"
#include "apps/subject_id.h"
#include "studies/session_export.h"

namespace catra {

CommandRun add_export_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> sessions;
    std::string out;
    bool keep_subject_id = false;
    std::string subject_salt;
    bool force = false;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write what a study may share of finished sessions: tidy CSV tables (sessions, cells, trials) for R, "
                "pandas or a spreadsheet, each session's maps and setup, no paths, names or dates");
  cmd->add_option("sessions", a->sessions, "Session folders (each a finished `catra screen --out`)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "Output folder (made whole or not at all)")->required();
  cmd->add_flag("--keep-subject-id", a->keep_subject_id,
                "Keep subject identifiers that a session stored as given (--keep-subject-id at `screen`); "
                "without it they are hashed");
  cmd->add_option("--subject-salt", a->subject_salt,
                  "Salt file for hashing identifiers kept as given (default: ~/.config/catra/subject-salt); use the "
                  "one the other sessions were hashed with so that a subject's sessions group together");
  cmd->add_flag("--force", a->force, "Replace an existing --out folder");
  cmd->add_flag("--quiet", a->quiet, "Print nothing on success");
  return [a]() {
    ExportRequest request;
    request.session_dirs = a->sessions;
    request.out_dir = a->out;
    request.keep_subject_id = a->keep_subject_id;
    request.force = a->force;
    request.hash_subject = [a](const std::string& id) -> Result<std::string> {
      auto salt = subject_salt(a->subject_salt, /*make_if_missing=*/false);
      if (!salt.ok()) return Error{"--subject-salt: " + salt.error().message};
      return hashed_subject(salt.value(), id);
    };
    bool write_failed = false;
    auto done = export_sessions(request, &write_failed);
    if (!done.ok()) {
      std::cerr << "catra export: " << done.error().message << "\n";
      return write_failed ? kExitFailure : kExitBadInput;
    }
    if (!a->quiet) {
      const ExportSummary& s = done.value();
      std::cout << "catra export: " << s.sessions << " session" << (s.sessions == 1 ? "" : "s") << ", "
                << s.trial_rows << " answers, " << s.cell_rows << " cell rows\nwrote " << a->out << "/\n";
      for (const std::string& f : s.written) std::cout << "  " << f << "\n";
    }
    return kExitOk;
  };
}

}  // namespace catra
