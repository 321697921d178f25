// `catra screen`: one session, fresh or resumed, written to an output folder:
//   DIR/session.sqlite  the log (the source of truth)
//   DIR/maps.json       the maps (session-output.md)
//   DIR/images/         a PNG and an EXR per measured map
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "apps/subject_id.h"
#include "display/layout/direct_display.h"
#include "display/presenters/human_observer.h"
#include "display/presenters/offscreen_display.h"
#include "display/presenters/through_display_observer.h"
#include "display/presenters/window_display.h"
#include "engine/core/atomic_file.h"
#include "engine/core/version.h"
#include "engine/maps/map_images.h"
#include "engine/maps/maps_json.h"
#include "engine/optics/geometry.h"
#include "engine/session/folder_lock.h"
#include "engine/session/options_json.h"
#include "engine/session/session_log.h"
#include "engine/session/session_runner.h"
#include "observers/eye.h"
#include "observers/camera_observer.h"
#include "observers/standard_observer.h"

namespace catra {

namespace {

struct ScreenArgs {
  std::string observer = "simulated";
  std::string eye;
  std::string prototype = "phone";
  std::string strategy = "bayes";
  double max_minutes = 0.0;
  std::string targets;
  std::string bayes_prior = bayes_prior_name(BayesPrior::kSparse);
  std::string bayes_inference = bayes_inference_name(BayesInference::kQuadrature);
  std::uint64_t seed = 1;
  std::string out;
  std::string resume;
  int max_responses = 0;
  bool screen = false;
  std::string maps;
  double criterion = 0.2;
  std::string display;  // empty: the observer's own (none, offscreen for through-display, window for a person)
  int scan_points = 0;
  int catch_every = 0;
  double min_opacity_mm2 = 0.1;
  double scan_dwell_s = 0.5;
  int pace_ms = 0;
  int far_monitor = 0;
  int near_monitor = 1;
  bool windowed = false;
  double slice_ms = 250.0;
  bool force = false;
  bool quiet = false;
  bool json = false;
  std::string subject;
  bool keep_subject_id = false;
  std::string subject_salt;
};

int bad_input(const std::string& message) {
  std::cerr << "catra screen: " << message << "\n";
  return kExitBadInput;
}

// `--json`: the same summary, machine-readable (docs/cli.md, "What every command keeps to").
void print_summary_json(const MapSet& m, const std::string& dir, const std::vector<std::string>& images,
                        const std::string& stop_reason, int replayed) {
  nlohmann::ordered_json j;
  j["schema"] = "catra.screen-summary/1";
  j["dir"] = dir;
  j["eye"] = m.eye;
  j["prototype"] = m.prototype;
  j["strategy"] = m.strategy;
  j["seed"] = m.seed;
  j["ended"] = stop_reason;
  j["stop_reason"] = m.stop_reason;
  j["resumed_after"] = replayed;
  j["pupil_radius_mm"] = {{"mean", m.pupil_radius_mm.mean}, {"sd", m.pupil_radius_mm.sd}};
  add_opacity_figures(m, j);
  j["cataract_p"] = m.summary.cataract_p;
  j["cataract_outcome"] = m.summary.cataract_outcome;
  if (m.summary.covered_share) j["covered_share"] = *m.summary.covered_share;
  if (m.summary.information_bound_answers) j["information_bound_answers"] = *m.summary.information_bound_answers;
  if (m.summary.efficiency) j["efficiency"] = *m.summary.efficiency;
  nlohmann::ordered_json responses = nlohmann::ordered_json::object();
  int total = 0;
  for (Task t : kAllTasks) {
    auto it = m.responses->find(task_name(t));
    const int k = it == m.responses->end() ? 0 : it->second;
    responses[task_name(t)] = k;
    total += k;
  }
  responses["total"] = total;
  j["responses"] = responses;
  j["duration_s"] = m.duration_s;
  j["realignments"] = m.realignments;
  j["warnings"] = m.summary.warnings;
  j["files"] = {{"maps", dir + "/maps.json"}, {"log", dir + "/session.sqlite"}, {"images", images}};
  std::cout << j.dump() << "\n";
}

void print_summary(const MapSet& m, const std::string& dir, const std::vector<std::string>& images,
                   const std::string& stop_reason, bool person) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << "catra screen: eye " << m.eye << ", prototype " << m.prototype << ", strategy " << m.strategy << ", seed "
    << m.seed << (stop_reason == "finished" ? "" : " (stopped: " + stop_reason + ")") << "\n";
  o << "  pupil radius       " << m.pupil_radius_mm.mean << " +- " << m.pupil_radius_mm.sd << " mm\n";
  o << "  opacity area       " << std::setprecision(3) << m.summary.opacity_area_mm2 << " mm^2";
  if (m.summary.opacity_centroid_mm) {
    o << std::setprecision(2) << ", centroid (" << m.summary.opacity_centroid_mm->x << ", "
      << m.summary.opacity_centroid_mm->y << ") mm";
  }
  o << "\n" << std::setprecision(2);
  if (const std::optional<double> mean = mean_attenuation_in_opacity(m)) {
    const double a = *mean;
    o << "  mean attenuation   " << a << " in the opacity (needs " << std::setprecision(0)
      << 100.0 * (1.0 / (1.0 - a) - 1.0) << "% more light)\n" << std::setprecision(2);
  } else {
    o << "  mean attenuation   - (no opacity)\n";
  }
  o << "  cataract present   " << (m.summary.cataract_outcome == "refer" ? "cannot tell: refer" : (m.summary.cataract_decision ? "yes" : "no"))
    << std::setprecision(3) << " (P = " << m.summary.cataract_p << ")\n" << std::setprecision(2);
  if (!m.stop_reason.empty()) o << "  stopped because    " << m.stop_reason << "\n";
  if (m.summary.covered_share) {
    o << "  looked at          " << std::setprecision(0) << 100.0 * *m.summary.covered_share
      << "% of the reachable lens (within the smallest opacity's radius of a probed beam found clear)\n"
      << std::setprecision(2);
  }
  if (m.summary.efficiency && m.summary.information_bound_answers) {
    o << "  efficiency         " << *m.summary.efficiency << " (no design can clear this pupil in under "
      << std::setprecision(0) << *m.summary.information_bound_answers << " answers)\n" << std::setprecision(2);
  }
  if (m.reliability && m.reliability->confident > 0) {
    const Reliability& r = *m.reliability;
    o << "  reliability        " << r.contradicted << " of " << r.confident
      << " answers the model was sure of went the other way (" << std::setprecision(1)
      << r.expected_contradicted << " expected)\n" << std::setprecision(2);
    if (r.catch_fp_shown + r.catch_fn_shown > 0) {
      o << "  catch trials       false positives " << r.catch_fp_failed << " of " << r.catch_fp_shown
        << ", false negatives " << r.catch_fn_failed << " of " << r.catch_fn_shown << "\n";
    }
  }
  int total = 0;
  std::string parts;
  for (Task t : kAllTasks) {
    auto it = m.responses->find(task_name(t));
    const int k = it == m.responses->end() ? 0 : it->second;
    total += k;
    if (k > 0) parts += (parts.empty() ? "" : ", ") + std::string(task_name(t)) + " " + std::to_string(k);
  }
  o << "  responses          " << total << " (" << parts << ")\n";
  o << (person ? "  session time       " : "  simulated time     ") << std::setprecision(1) << m.duration_s / 60.0 << " min";
  if (m.realignments > 0) o << ", " << m.realignments << " realignments";
  o << "\n";
  for (const std::string& w : m.summary.warnings) o << "  warning: " << w << "\n";
  o << "wrote\n  " << dir << "/maps.json\n";
  o << "  " << dir << "/images/ (" << images.size() << " files: each map and its SD as PNG and EXR, overview.png)\n";
  o << "  " << dir << "/session.sqlite (session log)\n";
  std::cout << o.str();
}

// The options whose checks need no prototype, eye or log, checked before the
// session folder is made (nothing is written for bad input). kExitOk: go on.
int check_options(const ScreenArgs& a) {
  if (a.observer != "simulated" && a.observer != "simulated-through-display" && a.observer != "human" &&
      a.observer != "camera") {
    return bad_input("--observer: must be simulated, simulated-through-display, human or camera (got \"" + a.observer + "\")");
  }
  if (!a.display.empty() && a.display != "none" && a.display != "offscreen" && a.display != "window") {
    return bad_input("--display: must be none, offscreen or window (got \"" + a.display + "\")");
  }
  if (!(a.slice_ms > 0.0)) return bad_input("--slice-ms: must be > 0");
  if (a.observer == "camera" && !a.display.empty() && a.display != "none") {
    return bad_input("--observer camera: answers from what the direct display reports (got --display " + a.display + ")");
  }
  return kExitOk;
}

// A session opened for running: from its log (--resume) or new. The members'
// order is their destruction's, reversed: the lock goes before the log closes.
struct OpenSession {
  std::string observer_kind;
  std::string dir;
  Prototype proto;
  Eye eye;
  SessionOptions options;
  std::unique_ptr<SessionLog> log;
  std::vector<LoggedTrial> logged;  // the answers of a resumed session, to replay
  // One writer per session folder, taken before anything in it is read or
  // written and held until the process ends (issue 12).
  FolderLock lock;
};

// --resume DIR: everything comes from the log (the options, the prototype,
// the eye, the observer), read under the folder's lock after clearing what a
// killed writer left. kExitOk: go on.
int resume_session(const ScreenArgs& a, OpenSession& s) {
  s.dir = a.resume;
  if (!std::filesystem::is_directory(s.dir)) return bad_input("--resume " + s.dir + ": no session log here (no such folder)");
  auto locked = FolderLock::acquire(s.dir, "session");
  if (!locked.ok()) return bad_input("--resume " + locked.error().message);
  s.lock = std::move(locked).value();
  // What a writer killed while writing maps.json or an image left behind.
  remove_partial_files(s.dir);
  remove_partial_files(s.dir + "/images");
  auto opened = SessionLog::open(s.dir + "/session.sqlite");
  if (!opened.ok()) return bad_input("--resume: " + opened.error().message);
  s.log = std::move(opened.value());
  const SessionRecord& r = s.log->record();
  auto o = options_from_json(nlohmann::json::parse(r.options_json, nullptr, false));
  if (!o.ok()) return bad_input(o.error().message);
  s.options = o.value();
  auto p = parse_prototype_toml(r.prototype_toml, s.dir + "/session.sqlite (prototype)");
  if (!p.ok()) return bad_input(p.error().message);
  s.proto = p.value();
  auto e = parse_eye_toml(r.eye_toml, r.eye_label, r.eye_base_dir);
  if (!e.ok()) return bad_input(e.error().message);
  s.eye = e.value();
  auto t = s.log->trials();
  if (!t.ok()) return bad_input(t.error().message);
  s.logged = t.value();
  s.observer_kind = r.observer;
  return kExitOk;
}

// A new session's options from the command line, checked against its
// prototype; an Error (bad input) names the option.
Result<SessionOptions> new_session_options(const ScreenArgs& a, const Prototype& proto) {
  SessionOptions options;
  options.strategy = a.strategy;
  options.seed = a.seed;
  if (!a.maps.empty()) {
    auto maps = parse_map_kinds(a.maps);
    if (!maps.ok()) return Error{"--maps: " + maps.error().message};
    options.maps = maps.value();
  } else {
    options.maps = measurable_maps(proto);
  }
  options.opacity_criterion = a.criterion;
  if (a.max_responses > 0) options.max_responses = a.max_responses;
  options.screen = a.screen;
  if (a.max_minutes > 0.0) options.max_minutes = a.max_minutes;
  auto prior = parse_bayes_prior(a.bayes_prior);
  if (!prior.ok()) return Error{"--bayes-prior: " + prior.error().message};
  options.bayes.prior = prior.value();
  auto inference = parse_bayes_inference(a.bayes_inference);
  if (!inference.ok()) return Error{"--bayes-inference: " + inference.error().message};
  options.bayes.inference = inference.value();
  if (!a.targets.empty()) {
    if (Status s = parse_targets(a.targets, options.bayes); !s.ok()) return Error{"--targets: " + s.error().message};
  }
  options.scan_points = a.scan_points;
  options.scan_dwell_s = a.scan_dwell_s;
  options.bayes.catch_every = a.catch_every;
  options.bayes.min_opacity_mm2 = a.min_opacity_mm2;
  CATRA_TRY(options.validate(proto));
  return options;
}

// A new session's folder (--out, or one named after the session), made and
// locked; with --force, an earlier session in it is removed. kExitOk: go on.
int make_session_folder(const ScreenArgs& a, OpenSession& s) {
  s.dir = a.out.empty() ? "catra-out/" + s.eye.name + "-" + s.proto.name + "-" + s.options.strategy + "-seed" +
                              std::to_string(s.options.seed)
                        : a.out;
  {
    // The folder first (an empty one is harmless), then its lock, then
    // whatever it holds.
    std::error_code ec;
    std::filesystem::create_directories(s.dir, ec);
    if (ec) return bad_input("--out " + s.dir + ": cannot create the folder: " + ec.message());
    auto locked = FolderLock::acquire(s.dir, "session");
    if (!locked.ok()) return bad_input("--out " + locked.error().message);
    s.lock = std::move(locked).value();
  }
  if (std::filesystem::exists(s.dir + "/session.sqlite")) {
    if (!a.force) {
      return bad_input("--out " + s.dir + ": already holds a session; continue it with --resume " + s.dir +
                       ", or replace it with --force");
    }
    for (const char* f : {"/session.sqlite", "/session.sqlite-wal", "/session.sqlite-shm", "/maps.json"}) {
      std::filesystem::remove(s.dir + f);
    }
    std::filesystem::remove_all(s.dir + "/images");
  }
  return kExitOk;
}

// A new session's log (session-log.md), holding what a resume needs: the
// options, the prototype and the eye as text, the observer, the subject.
// kExitOk: go on.
int create_session_log(const ScreenArgs& a, OpenSession& s) {
  SessionRecord r;
  r.options_json = options_to_json(s.options).dump();
  r.seed = s.options.seed;
  r.prototype_name = s.proto.name;
  r.prototype_toml = prototype_to_toml(s.proto);
  r.eye_label = s.eye.source_label;
  r.eye_toml = s.eye.source_text;
  r.eye_base_dir = a.eye.empty() ? "." : std::filesystem::absolute(a.eye).parent_path().string();
  // absolute() first: a bare file name has an empty parent, which absolute()
  // refuses (issue 12: `--eye e1.toml` aborted with a filesystem_error).
  r.observer = a.observer;
  r.software_version = kSoftwareVersion;
  if (!a.subject.empty()) {
    if (a.keep_subject_id) {
      r.subject = "id:" + a.subject;
    } else {
      auto salt = subject_salt(a.subject_salt);
      if (!salt.ok()) return bad_input("--subject: " + salt.error().message);
      r.subject = hashed_subject(salt.value(), a.subject);
    }
  }
  auto created = SessionLog::create(s.dir + "/session.sqlite", r);
  if (!created.ok()) {
    // Not the input's fault (the folder was writable a moment ago): a
    // failure, exit 1. Nothing half-made stays behind to block a retry.
    std::cerr << "catra screen: " << created.error().message << "\n";
    for (const char* f : {"/session.sqlite", "/session.sqlite-wal", "/session.sqlite-shm"}) {
      std::error_code ec;
      std::filesystem::remove(s.dir + f, ec);
    }
    return kExitFailure;
  }
  s.log = std::move(created.value());
  return kExitOk;
}

// A new session: the prototype, the eye and the options, all checked before
// anything is written; then its folder and its log. kExitOk: go on.
int start_session(const ScreenArgs& a, OpenSession& s) {
  s.observer_kind = a.observer;
  if (a.observer == "human" && !a.eye.empty()) {
    return bad_input("--eye: a person's session has no eye file (it describes a simulated person)");
  }
  auto p = load_prototype(a.prototype);
  if (!p.ok()) return bad_input(p.error().message);
  s.proto = p.value();
  if (a.eye.empty()) {
    s.eye = default_eye();
  } else {
    auto e = load_eye_file(a.eye);
    if (!e.ok()) return bad_input(e.error().message);
    s.eye = e.value();
  }
  auto options = new_session_options(a, s.proto);
  if (!options.ok()) return bad_input(options.error().message);
  s.options = options.value();
  // Refuse an unknown strategy before anything is written.
  if (auto strategy = make_strategy(s.proto, s.options); !strategy.ok()) return bad_input(strategy.error().message);

  if (a.observer == "human") s.eye.name = "person";
  if (int rc = make_session_folder(a, s); rc != kExitOk) return rc;
  return create_session_log(a, s);
}

// The display kind a session uses: --display, else its observer's own (a
// person's or a through-display session needs one unless told otherwise; a
// resumed session keeps its observer, its display may be chosen again).
std::string display_kind_of(const ScreenArgs& a, const std::string& observer_kind) {
  if (!a.display.empty()) return a.display;
  return observer_kind == "human" ? "window" : observer_kind == "simulated-through-display" ? "offscreen" : "none";
}

// The pairings of observer, display and --json that cannot work, refused as
// bad input. kExitOk: go on.
int check_observer_and_display(const ScreenArgs& a, const std::string& observer_kind, const std::string& display_kind) {
  if (observer_kind == "human" && a.json) {
    return bad_input("--json: not with --observer human (the person's instructions and answers use the terminal)");
  }
  if (observer_kind == "human" && display_kind != "window") {
    return bad_input("--observer human: a person needs --display window (got --display " + display_kind + ")");
  }
  if (observer_kind == "simulated-through-display" && display_kind != "offscreen") {
    return bad_input("--observer simulated-through-display: reads the captured frames of --display offscreen (got --display " +
                     display_kind + ")");
  }
  if (observer_kind == "camera" && display_kind != "none") {
    return bad_input("--observer camera: answers from what the direct display reports (got --display " + display_kind + ")");
  }
  return kExitOk;
}

// The display the stimuli go to, and the concrete one where an observer
// needs it (the through-display observer reads the offscreen captures; a
// person answers at the window).
struct SessionDisplay {
  std::unique_ptr<Display> display;
  OffscreenDisplay* offscreen = nullptr;
  WindowDisplay* window = nullptr;
};

// Opens the display of `display_kind` (none: direct, no frames drawn); an
// Error (bad input) when its presenter cannot start.
Result<SessionDisplay> open_display(const ScreenArgs& a, const Prototype& proto, const std::string& observer_kind,
                                    const std::string& display_kind) {
  LayoutOptions layout_options;
  layout_options.slice_s = a.slice_ms / 1000.0;
  StimulusLayout layout(proto, layout_options);
  SessionDisplay d;
  if (display_kind == "none") {
    d.display = std::make_unique<DirectDisplay>(proto, layout_options);
  } else if (display_kind == "offscreen") {
    auto presenter = OffscreenPresenter::create(proto);
    if (!presenter.ok()) return Error{"--display offscreen: " + presenter.error().message};
    auto offscreen = std::make_unique<OffscreenDisplay>(layout, std::move(presenter).value());
    d.offscreen = offscreen.get();
    d.display = std::move(offscreen);
  } else {
    WindowOptions wo;
    wo.far_monitor = a.far_monitor;
    wo.near_monitor = a.near_monitor;
    wo.windowed = a.windowed;
    auto presenter = WindowPresenter::open(proto, wo);
    if (!presenter.ok()) return Error{"--display window: " + presenter.error().message};
    auto window = std::make_unique<WindowDisplay>(layout, std::move(presenter).value(), observer_kind == "human");
    d.window = window.get();
    d.display = std::move(window);
  }
  return d;
}

// The observer that answers in place of the simulated person, or none (the
// simulated person answers directly): the same person through the captured
// frames, a person at the window, or the camera behind the eye's lens.
std::unique_ptr<Observer> observer_in_place_of(const OpenSession& s, StandardObserver& simulated,
                                               const SessionDisplay& d) {
  if (s.observer_kind == "simulated-through-display") return std::make_unique<ThroughDisplayObserver>(simulated, *d.offscreen);
  if (s.observer_kind == "human") return std::make_unique<HumanObserver>(*d.window, std::cout);
  if (s.observer_kind == "camera") return std::make_unique<CameraObserver>(s.eye, s.proto, s.options.seed);
  return nullptr;
}

// Runs the session to its end, with progress on a terminal only (quiet when
// piped or in CI, and never over a person's instructions).
Result<SessionResult> run_to_end(SessionRunner& runner, const ScreenArgs& a, const std::string& observer_kind) {
  const bool show_progress = !a.quiet && observer_kind != "human" && ::isatty(STDERR_FILENO);
  auto progress = [&](const SessionProgress& p) {
    if (show_progress && p.responses % 25 == 0) {
      std::fprintf(stderr, "\r  %d responses, %.1f simulated min ", p.responses, p.session_time_s / 60.0);
    }
  };
  auto result = runner.run(progress, a.pace_ms);
  if (show_progress) std::fprintf(stderr, "\r%60s\r", "");
  return result;
}

// DIR/maps.json and DIR/images/ (session-log.md, "The session folder"), each
// file whole or not at all; `images` lists the images written.
Status write_session_outputs(const MapSet& maps, const std::string& dir, std::vector<std::string>& images) {
  CATRA_TRY(write_maps_file(maps, dir + "/maps.json"));
  std::error_code ec;
  std::filesystem::create_directories(dir + "/images", ec);
  return write_map_images(maps, dir + "/images", &images);
}

// One session: check the options, open the session (resumed from its log or
// new), open its display and observer, replay what the log holds, run it to
// its end, write the maps and images, and print the summary.
int run_screen(const ScreenArgs& a) {
  if (int rc = check_options(a); rc != kExitOk) return rc;
  OpenSession s;
  if (int rc = a.resume.empty() ? start_session(a, s) : resume_session(a, s); rc != kExitOk) return rc;

  auto strategy = make_strategy(s.proto, s.options);
  if (!strategy.ok()) return bad_input(strategy.error().message);
  const std::string display_kind = display_kind_of(a, s.observer_kind);
  if (int rc = check_observer_and_display(a, s.observer_kind, display_kind); rc != kExitOk) return rc;
  if (s.observer_kind == "human") s.eye.name = "person";
  auto display = open_display(a, s.proto, s.observer_kind, display_kind);
  if (!display.ok()) return bad_input(display.error().message);
  StandardObserver simulated(s.eye, s.proto, s.options.seed);
  const std::unique_ptr<Observer> in_place = observer_in_place_of(s, simulated, display.value());
  Observer& observer = in_place ? *in_place : simulated;
  SessionRunner runner(*strategy.value(), *display.value().display, observer, s.log.get(), s.options);
  if (Status st = runner.replay(s.logged); !st.ok()) return bad_input("--resume: " + st.error().message);

  auto result = run_to_end(runner, a, s.observer_kind);
  if (!result.ok()) {
    std::cerr << "catra screen: " << result.error().message << "\n";
    return kExitFailure;
  }
  MapSet maps = result.value().maps;
  maps.eye = s.eye.name;
  maps.subject = s.log->record().subject;
  std::vector<std::string> images;
  if (Status st = write_session_outputs(maps, s.dir, images); !st.ok()) {
    std::cerr << "catra screen: " << st.error().message << "\n";
    return kExitFailure;
  }
  if (a.json) {
    print_summary_json(maps, s.dir, images, result.value().stop_reason, result.value().replayed);
  } else if (!a.quiet) {
    if (result.value().replayed > 0) {
      std::cout << "resumed after " << result.value().replayed << " logged responses\n";
    }
    print_summary(maps, s.dir, images, result.value().stop_reason, s.observer_kind == "human");
    if (result.value().stop_reason == "quit") {
      std::cout << "the session is open: continue it with\n  catra screen --resume " << s.dir << "\n";
    }
  }
  if (auto* through = dynamic_cast<ThroughDisplayObserver*>(in_place.get()); through && through->mismatches() > 0) {
    std::cerr << "catra screen: the captured frames showed something other than the display reported in "
              << through->mismatches() << " trials\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

CommandRun add_screen_command(CLI::App& app) {
  auto a = std::make_shared<ScreenArgs>();
  CLI::App* cmd = app.add_subcommand("screen", "Run one screening session (simulated person by default) and write its "
                                               "maps, map images and session log");
  cmd->add_option("--observer", a->observer,
                  "simulated (the eye file's person, direct) | simulated-through-display (the same person sees only "
                  "the frames captured offscreen) | human (a person at the keypad, --display window) | camera (a simulated "
                  "camera behind the eye file's lens that answers by measuring its pictures: the paper's section 5.1)")
      ->capture_default_str();
  cmd->add_option("--eye", a->eye, "Eye file of the simulated person (default: the built-in default eye)");
  cmd->add_option("--prototype", a->prototype, "dual_lcd | dlp_mask | phone | a prototype TOML file")->capture_default_str();
  cmd->add_option("--strategy", a->strategy, "bayes (one posterior over the lens, each question chosen by global look-ahead) | paper (the paper's hierarchical method, by adjustment) | quest (the same hierarchy, every measurement QUEST+)")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed: fixes the whole simulated session (0 to 2^64-1)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder (default: catra-out/EYE-PROTOTYPE-STRATEGY-seedN)");
  cmd->add_option("--resume", a->resume, "Continue the interrupted session in this folder; every other option comes from its log (the display options --display, --far-monitor, --near-monitor, --windowed, --slice-ms may be given again)");
  cmd->add_option("--max-responses", a->max_responses, "Stop after this many responses (0: no limit)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-minutes", a->max_minutes, "Stop once the session has taken this many (simulated) minutes (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--screen", a->screen, "Stop as soon as cataract_present is decided (bayes: either way at 95%)");
  cmd->add_option("--targets", a->targets,
                  "bayes: stop once every map meets its target, e.g. opacity=0.05,attenuation=0.05,psf_beta=0.05,"
                  "psf_log_sigma=0.15,contrast=0.02 (opacity: expected misclassified cells per opaque cell; the "
                  "others: posterior SD)");
  // CLI11 refuses a name that is not one of the enum's (an enum-typed option
  // would also take its integers); the run turns the name into the enum.
  std::vector<std::string> priors, inferences;
  for (BayesPrior p : kBayesPriors) priors.emplace_back(bayes_prior_name(p));
  for (BayesInference i : kBayesInferences) inferences.emplace_back(bayes_inference_name(i));
  cmd->add_option("--bayes-prior", a->bayes_prior,
                  "bayes: sparse (clear lens, occasional blobs; a = Phi(f)) | density (the same on the log optical "
                  "density) | stationary")
      ->check(CLI::IsMember(priors))
      ->capture_default_str();
  cmd->add_option("--bayes-inference", a->bayes_inference, "bayes: quadrature (exact projected ADF) | linearised (EKF)")
      ->check(CLI::IsMember(inferences))
      ->capture_default_str();
  cmd->add_option("--catch-every", a->catch_every,
                  "bayes: a catch trial every N answers (a scan at a clear cell, or one beyond the pupil's edge), "
                  "their failures reported as the person's reliability; 0: none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--min-opacity-mm2", a->min_opacity_mm2,
                  "bayes: the smallest opacity (mm^2, at the opacity criterion) a \"clear\" verdict rules out and the "
                  "miss rule looks for, in (0, 10]")
      ->check(CLI::Range(1e-9, 10.0))
      ->capture_default_str();
  cmd->add_option("--maps", a->maps, "Maps to measure: opacity,attenuation,psf,contrast (default: all the prototype can)");
  cmd->add_option("--opacity-criterion", a->criterion, "Attenuation at which a cell counts as opaque, in (0, 1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--display", a->display,
                  "none (direct) | offscreen (frames drawn by OpenGL without a window, EGL) | window (full-screen GLFW "
                  "windows, one per layer). Default: none; offscreen for simulated-through-display; window for human");
  cmd->add_option("--far-monitor", a->far_monitor, "window: monitor index of the far layer")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--near-monitor", a->near_monitor, "window: monitor index of the near layer (dual_lcd)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--windowed", a->windowed, "window: plain windows instead of full screen (checking a build on one monitor)");
  cmd->add_option("--slice-ms", a->slice_ms, "Each slice of an alternating stimulus (test, reference, dark gap), ms")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--scan-points", a->scan_points, "paper: scan an even subset of about N cells and interpolate (0: every cell)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--scan-dwell", a->scan_dwell_s, "Seconds an automatic scan position stays up")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--pace-ms", a->pace_ms, "Wait this many ms before each stimulus (pacing)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--force", a->force, "Replace a session already in --out");
  cmd->add_flag("--quiet", a->quiet, "Print nothing on success");
  cmd->add_flag("--json", a->json,
                "Print the summary as one JSON object on stdout instead of prose (not with --observer human, whose "
                "instructions use the terminal)");
  cmd->add_option("--subject", a->subject,
                  "Who is measured (an identifier of your study's, not a name): kept as its salted HMAC-SHA-256 "
                  "unless --keep-subject-id; sessions of one subject group together in `study repeatability`")
      ->check([](const std::string& s) { return s.empty() ? std::string("must not be empty") : std::string(); });
  cmd->add_flag("--keep-subject-id", a->keep_subject_id, "--subject: keep the identifier as given, not hashed");
  cmd->add_option("--subject-salt", a->subject_salt,
                  "--subject: the salt file (default: ~/.config/catra/subject-salt, made on first use); share it "
                  "between the machines of one study")
      ->check(CLI::ExistingFile);
  cmd->get_option("--keep-subject-id")->needs("--subject");
  cmd->get_option("--subject-salt")->needs("--subject");
  // A resumed session takes everything from its log; a second source would
  // silently disagree with it.
  CLI::Option* resume = cmd->get_option("--resume");
  for (const char* name : {"--eye", "--prototype", "--strategy", "--seed", "--out", "--max-responses", "--screen",
                           "--maps", "--opacity-criterion", "--scan-points", "--scan-dwell", "--force", "--observer",
                           "--max-minutes", "--targets", "--bayes-prior", "--bayes-inference", "--catch-every",
                           "--min-opacity-mm2", "--subject", "--keep-subject-id", "--subject-salt"}) {
    resume->excludes(cmd->get_option(name));
  }
  return [a]() { return run_screen(*a); };
}

}  // namespace catra
