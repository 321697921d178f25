#include "studies/session_export.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "engine/core/atomic_file.h"
#include "engine/core/digest.h"
#include "engine/core/task.h"
#include "engine/maps/maps_json.h"
#include "engine/session/folder_lock.h"
#include "engine/session/session_log.h"
#include "observers/eye.h"
#include "observers/eye_toml.h"
#include "studies/csv_table.h"

namespace catra {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

namespace {

std::string num(double x) { return CsvTable::num(x); }
std::string integer(long long x) { return std::to_string(x); }
std::string flag(bool b) { return b ? "1" : "0"; }

// One finished session as read, with its lock held while it is read.
struct ReadSession {
  FolderLock lock;
  MapSet maps;
  SessionRecord record;
  std::vector<LoggedTrial> trials;
};

// A folder's path as one spelling: absolute, symbolic links resolved as far
// as it exists, no trailing separator (`--out shared/` is `shared`).
fs::path normal_path(const std::string& p) {
  std::error_code ec;
  fs::path n = fs::weakly_canonical(fs::absolute(p), ec);
  if (ec) n = fs::absolute(p).lexically_normal();
  if (n.filename().empty() && n.has_parent_path()) n = n.parent_path();
  return n;
}

// Whether `inner` is `outer` or lies below it.
bool within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

Result<ReadSession> read_session(const std::string& dir) {
  ReadSession s;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Error{dir + ": no such session folder"};
  // A folder nobody can write needs no lock (no catra can write it either);
  // the lock file could not be made there.
  if (::access(dir.c_str(), W_OK) == 0) {
    auto lock = FolderLock::acquire(dir, "session");
    CATRA_TRY(lock);
    s.lock = std::move(lock).value();
  }
  const std::string log_path = dir + "/session.sqlite";
  if (!fs::is_regular_file(log_path, ec)) return Error{dir + ": not a session folder (no session.sqlite)"};
  auto log = SessionLog::open_read_only(log_path);
  CATRA_TRY(log);
  auto finished = log.value()->finished();
  CATRA_TRY(finished);
  if (!finished.value() || !fs::is_regular_file(dir + "/maps.json", ec)) {
    return Error{dir + ": the session has not finished (no maps.json); finish it with `catra screen --resume " + dir +
                 "` first"};
  }
  auto maps = read_maps_file(dir + "/maps.json");
  CATRA_TRY(maps);
  auto trials = log.value()->trials();
  CATRA_TRY(trials);
  s.maps = std::move(maps).value();
  s.record = log.value()->record();
  s.trials = std::move(trials).value();
  const int logged = static_cast<int>(s.trials.size());
  // maps.json's responses by task (its "total" is their sum).
  int mapped = 0;
  if (s.maps.responses) {
    for (const auto& [task, n] : *s.maps.responses) mapped += task == "total" ? 0 : n;
  }
  if (logged != mapped || s.maps.seed != s.record.seed || s.maps.prototype != s.record.prototype_name) {
    return Error{dir + ": maps.json (" + std::to_string(mapped) + " responses, seed " + std::to_string(s.maps.seed) +
                 ", prototype " + s.maps.prototype + ") and session.sqlite (" + std::to_string(logged) +
                 " responses, seed " + std::to_string(s.record.seed) + ", prototype " + s.record.prototype_name +
                 ") are not of one session"};
  }
  return s;
}

// The subject as it may be shared (session_log.h, SessionRecord::subject).
Result<std::string> shared_subject(const std::string& stored, const ExportRequest& request) {
  if (stored.rfind("id:", 0) != 0 || request.keep_subject_id) return stored;
  if (!request.hash_subject) return Error{"a session keeps its subject identifier as given; a salt is needed to hash it"};
  return request.hash_subject(stored.substr(3));
}

const char* kTrialColumns[] = {"session", "idx", "task", "cell_i", "cell_j", "lens_x_mm", "lens_y_mm",
                               "beam_radius_mm", "ring_radius_mm", "luminance_rel", "dwell_s", "catch_trial",
                               "reference_cell_i", "reference_cell_j", "reference_luminance_rel", "contrast",
                               "orientation_shown", "n_orientations", "model_beta", "model_sigma_deg",
                               "answer_yes", "answer_yes2", "answer_orientation", "response_time_s",
                               "session_time_s", "realigned"};

// One answer as a row; a field that means nothing for its task is empty
// (stimulus.h: which fields each task uses).
std::vector<std::string> trial_row(const std::string& session, const Trial& t) {
  const Stimulus& st = t.presented.stimulus;
  const Response& r = t.response;
  const Task task = st.task;
  const bool dot = task != Task::kPupil;
  const bool reference = task == Task::kBrightness || task == Task::kPsf;
  const bool yes = task != Task::kContrast;
  std::vector<std::string> row = {
      session,
      integer(t.index),
      task_name(task),
      dot ? integer(st.cell.i) : "",
      dot ? integer(st.cell.j) : "",
      dot ? num(t.presented.lens_xy_mm.x) : "",
      dot ? num(t.presented.lens_xy_mm.y) : "",
      num(t.presented.beam_radius_mm),
      task == Task::kPupil ? num(st.ring_radius_mm) : "",
      dot ? num(st.luminance_rel) : "",
      task == Task::kScan ? num(st.dwell_s) : "",
      task == Task::kScan ? flag(st.catch_trial) : "",
      reference ? integer(st.reference_cell.i) : "",
      reference ? integer(st.reference_cell.j) : "",
      task == Task::kBrightness ? num(st.reference_luminance_rel) : "",
      task == Task::kContrast ? num(st.contrast) : "",
      task == Task::kContrast ? integer(st.orientation) : "",
      task == Task::kContrast ? integer(st.n_orientations) : "",
      task == Task::kPsf ? num(st.model_beta) : "",
      task == Task::kPsf ? num(st.model_sigma_deg) : "",
      yes ? flag(r.yes) : "",
      task == Task::kPsf ? flag(r.yes2) : "",
      task == Task::kContrast ? integer(r.orientation) : "",
      num(r.response_time_s),
      num(t.session_time_s),
      flag(r.realigned)};
  return row;
}

void add_cell_rows(const std::string& session, const MapSet& m, CsvTable& cells, int* rows) {
  for (const CellMaps& c : m.cells) {
    auto add = [&](const char* map, const std::string& mean, const std::string& sd) {
      cells.add({session, integer(c.cell.i), integer(c.cell.j), num(c.xy_mm.x), num(c.xy_mm.y), map, mean, sd,
                 num(c.p_opaque)});
      ++*rows;
    };
    // The opacity map is the probability that the cell is opaque.
    add("opacity", num(c.p_opaque), "");
    const std::pair<const char*, const std::optional<Estimate>*> maps[] = {
        {"attenuation", &c.attenuation},
        {"psf_beta", &c.psf_beta},
        {"psf_sigma_deg", &c.psf_sigma_deg},
        {"contrast_threshold", &c.contrast_threshold}};
    for (const auto& [name, e] : maps) {
      if (e->has_value()) add(name, num((*e)->mean), num((*e)->sd));
    }
  }
}

constexpr const char* kReadme = R"(catra export: what a study may share of its sessions (docs/export.md)

sessions.csv    one row per session. session: s001, s002, ... in the order the
                folders were given; subject: "hmac-sha256:HEX" (the identifier,
                salted and hashed where the session was recorded), "id:TEXT"
                (kept as given, only with --keep-subject-id) or empty; eye: the
                eye file's name ("person" for a person); the outcome of the
                screening (cataract_p, cataract_outcome), the opacity's area.
cells.csv       one row per lens cell and map (tidy, "long"): session, i, j,
                x_mm, y_mm (the cell's centre on the lens), map (opacity,
                attenuation, psf_beta, psf_sigma_deg, contrast_threshold), mean,
                sd, p_opaque. The opacity map's mean is p_opaque, its sd empty.
trials.csv      one row per answer, in the order asked: the task, the cell and
                lens position, what was shown, the answer (answer_yes: pupil
                "seen", scan "faded", brightness "test brighter", psf "halo
                stronger"; answer_yes2: psf "halo wider"; answer_orientation:
                contrast), its time and the session time. A field that means
                nothing for the task is empty.
sessions/sNNN/maps.json   the session's maps (catra.maps/1)
sessions/sNNN/setup.json  prototype, options, seed, observer, software version
                          and, for a simulated person, the eye file
MANIFEST.sha256 the SHA-256 of every file: sha256sum -c MANIFEST.sha256

Left out: the session folders' names and every path, the log's creation and
migration times, subject identifiers kept as given (unless --keep-subject-id),
and the SQLite logs themselves.
)";

}  // namespace

Result<ExportSummary> export_sessions(const ExportRequest& request, bool* write_failed) {
  bool ignored_flag = false;
  bool& failed_writing = write_failed ? *write_failed : ignored_flag;
  failed_writing = false;
  if (request.session_dirs.empty()) return Error{"no session folder given"};
  if (request.out_dir.empty()) return Error{"--out: no output folder given"};
  const fs::path out = normal_path(request.out_dir);
  std::error_code ec;
  std::set<fs::path> seen;
  for (const std::string& dir : request.session_dirs) {
    const fs::path d = normal_path(dir);
    if (within(out, d) || within(d, out)) {
      return Error{"--out " + request.out_dir + ": is, holds or lies inside the session folder " + dir};
    }
    if (!seen.insert(d).second) return Error{dir + ": given twice"};
  }
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) return Error{"--out " + request.out_dir + ": exists and is not a folder"};
    if (!fs::is_empty(out, ec)) {
      if (!request.force) return Error{"--out " + request.out_dir + ": exists and is not empty; --force replaces it"};
      // --force replaces an earlier export only, never a folder of anything else.
      if (!fs::exists(out / "MANIFEST.sha256", ec) || fs::exists(out / "session.sqlite", ec)) {
        return Error{"--out " + request.out_dir + ": is not an earlier export (no MANIFEST.sha256); --force replaces "
                     "only those"};
      }
    }
  }
  fs::create_directories(out.parent_path(), ec);
  if (ec) {
    failed_writing = true;
    return Error{"--out " + request.out_dir + ": cannot make its parent folder: " + ec.message()};
  }

  // The scratch folder: beside the output (one file system, so that the
  // rename is atomic), named after this process; removed on any failure.
  const fs::path scratch = out.parent_path() / ("." + out.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(scratch, ec);
  struct Cleanup {
    fs::path path;
    ~Cleanup() {
      std::error_code ignored;
      if (!path.empty()) fs::remove_all(path, ignored);
    }
  } cleanup{scratch};
  fs::create_directories(scratch / "sessions", ec);
  if (ec) {
    failed_writing = true;
    return Error{"--out " + request.out_dir + ": cannot write beside it: " + ec.message()};
  }

  ExportSummary summary;
  CsvTable sessions({"session", "subject", "eye", "observer", "prototype", "strategy", "seed", "software_version",
                     "responses", "realignments", "duration_s", "stop_reason", "cataract_p", "cataract_outcome",
                     "opacity_area_mm2", "pupil_radius_mm", "pupil_radius_sd_mm"});
  CsvTable cells({"session", "i", "j", "x_mm", "y_mm", "map", "mean", "sd", "p_opaque"});
  CsvTable trials(std::vector<std::string>(std::begin(kTrialColumns), std::end(kTrialColumns)));
  std::vector<std::pair<std::string, std::string>> files;  // (relative path, contents)

  for (std::size_t k = 0; k < request.session_dirs.size(); ++k) {
    const std::string& dir = request.session_dirs[k];
    char id[32];
    std::snprintf(id, sizeof id, "s%03zu", k + 1);
    auto read = read_session(dir);
    CATRA_TRY(read);
    ReadSession& s = read.value();
    auto subject = shared_subject(s.record.subject, request);
    if (!subject.ok()) return Error{dir + ": " + subject.error().message};
    s.maps.subject = subject.value();
    const MapSet& m = s.maps;

    sessions.add({id, m.subject, m.eye, s.record.observer, m.prototype, m.strategy, std::to_string(m.seed),
                  s.record.software_version, integer(static_cast<long long>(s.trials.size())), integer(m.realignments),
                  num(m.duration_s), m.stop_reason, num(m.summary.cataract_p), m.summary.cataract_outcome,
                  num(m.summary.opacity_area_mm2), num(m.pupil_radius_mm.mean), num(m.pupil_radius_mm.sd)});
    add_cell_rows(id, m, cells, &summary.cell_rows);
    for (const LoggedTrial& t : s.trials) trials.add(trial_row(id, t.trial));
    summary.trial_rows += static_cast<int>(s.trials.size());

    ordered_json setup;
    setup["session"] = id;
    setup["observer"] = s.record.observer;
    setup["seed"] = s.record.seed;
    setup["software_version"] = s.record.software_version;
    setup["log_schema_version"] = s.record.schema_version;
    const ordered_json options = ordered_json::parse(s.record.options_json, nullptr, false);
    if (!options.is_object()) return Error{dir + ": session.sqlite: the options are not valid JSON"};
    setup["options"] = options;
    setup["prototype"] = s.record.prototype_name;
    setup["prototype_toml"] = s.record.prototype_toml;
    // A simulated person's eye file is the truth the maps are scored against;
    // a person has none. It is written again from the parsed eye, so that no
    // comment of the original goes with it; an eye drawn from image files is
    // left out (an image's path is a path, and the images do not go along).
    if (s.record.observer != "human") {
      auto eye = parse_eye_toml(s.record.eye_toml, "eye", s.record.eye_base_dir);
      bool images = !eye.ok();
      if (eye.ok()) {
        for (const Region& r : eye.value().regions) images = images || !r.image_file.empty();
      }
      if (images) {
        setup["eye_toml"] = nullptr;
        setup["eye_left_out"] = "the eye file draws regions from image files, which an export does not carry";
      } else {
        setup["eye_toml"] = eye_to_toml(eye.value());
      }
    }
    const std::string base = std::string("sessions/") + id + "/";
    files.emplace_back(base + "maps.json", maps_to_json(m).dump(2) + "\n");
    files.emplace_back(base + "setup.json", setup.dump(2) + "\n");
    ++summary.sessions;
  }
  files.emplace_back("sessions.csv", sessions.text());
  files.emplace_back("cells.csv", cells.text());
  files.emplace_back("trials.csv", trials.text());
  files.emplace_back("README.txt", kReadme);

  // From here on every input has been read and checked: a failure is the
  // file system's (exit 1).
  failed_writing = true;
  std::string manifest;
  for (const auto& [rel, contents] : files) {
    fs::create_directories((scratch / rel).parent_path(), ec);
    if (ec) return Error{"--out " + request.out_dir + ": cannot write: " + ec.message()};
    CATRA_TRY(write_file_atomically((scratch / rel).string(), contents));
    manifest += to_hex(sha256(contents)) + "  " + rel + "\n";
    summary.written.push_back(rel);
  }
  CATRA_TRY(write_file_atomically((scratch / "MANIFEST.sha256").string(), manifest));
  summary.written.push_back("MANIFEST.sha256");

  // Into place: an existing output (--force) is moved aside first, then removed.
  const fs::path old = out.parent_path() / ("." + out.filename().string() + ".old-" + std::to_string(::getpid()));
  const bool replacing = fs::exists(out, ec);
  if (replacing) {
    fs::rename(out, old, ec);
    if (ec) return Error{"--out " + request.out_dir + ": cannot replace it: " + ec.message()};
  }
  fs::rename(scratch, out, ec);
  if (ec) {
    std::error_code ignored;
    if (replacing) fs::rename(old, out, ignored);
    return Error{"--out " + request.out_dir + ": cannot write it: " + ec.message()};
  }
  cleanup.path.clear();
  if (replacing) fs::remove_all(old, ec);
  failed_writing = false;
  return summary;
}

}  // namespace catra
