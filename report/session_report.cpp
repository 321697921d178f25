#include "report/session_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/core/map_set.h"
#include "engine/maps/map_images.h"
#include "engine/maps/maps_json.h"
#include "engine/maps/score.h"
#include "engine/session/session_log.h"
#include "render/aperture.h"
#include "render/scene_io.h"
#include "render/view_renderer.h"
#include "report/html.h"
#include "report/timeline.h"

namespace catra::report {
namespace {

namespace fs = std::filesystem;

struct Session {
  std::string dir;
  MapSet maps;
  SessionRecord record;
  std::vector<LoggedTrial> trials;
};

Result<Session> load_session(const std::string& dir, const char* what) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Error{std::string(what) + " " + dir + ": no such session folder"};
  const std::string log_path = (fs::path(dir) / "session.sqlite").string();
  if (!fs::is_regular_file(log_path, ec)) {
    return Error{std::string(what) + " " + dir + ": not a session folder (no session.sqlite)"};
  }
  auto log = SessionLog::open_read_only(log_path);
  if (!log.ok()) return Error{log_path + ": " + log.error().message};
  auto finished = log.value()->finished();
  if (!finished.ok()) return Error{log_path + ": " + finished.error().message};
  if (!finished.value()) {
    return Error{std::string(what) + " " + dir + ": the session is not finished (catra screen --resume " + dir +
                 " finishes it)"};
  }
  auto maps = read_maps_file((fs::path(dir) / "maps.json").string());
  if (!maps.ok()) return maps.error();
  auto trials = log.value()->trials();
  if (!trials.ok()) return Error{log_path + ": " + trials.error().message};
  Session s;
  s.dir = dir;
  s.maps = std::move(maps).value();
  s.record = log.value()->record();
  s.trials = std::move(trials).value();
  return s;
}

// One picture file as an <img>, with words for who cannot see it.
Result<std::string> img(const std::string& path, const std::string& alt, const char* css_class = "picture") {
  auto bytes = read_bytes(path);
  if (!bytes.ok()) return bytes.error();
  return "<img class=\"" + std::string(css_class) + "\" alt=\"" + escape(alt) + "\" src=\"" +
         data_uri("image/png", bytes.value()) + "\">";
}

std::string row(const std::string& name, const std::string& value) {
  return "<tr><th>" + escape(name) + "</th><td>" + escape(value) + "</td></tr>\n";
}

// The verdict of maps.json; one written before catra kept it is derived
// from p by the same thresholds (map_set.h, cataract_outcome_for).
std::string outcome_of(const MapSet& m) {
  return m.summary.cataract_outcome.empty() ? cataract_outcome_for(m.summary.cataract_p) : m.summary.cataract_outcome;
}

std::string verdict_words(const MapSet& m) {
  const std::string p = format_number("%.2f", m.summary.cataract_p);
  const std::string outcome = outcome_of(m);
  if (outcome == "present")
    return "A cataract is present: the answers say so with at least 95% certainty (p = " + p + ").";
  if (outcome == "clear")
    return "No cataract was found: the answers rule one out with at least 95% certainty (p = " + p + ").";
  return "Undecided: the answers could not tell at 95% certainty (p = " + p +
         "). The person should see a clinician.";
}

std::string responses_text(const MapSet& m) {
  if (!m.responses) return "-";
  std::string text;
  int total = 0;
  for (Task task : kAllTasks) {
    auto it = m.responses->find(task_name(task));
    if (it == m.responses->end() || it->second == 0) continue;
    text += (text.empty() ? "" : ", ") + std::to_string(it->second) + " " + task_name(task);
    total += it->second;
  }
  return std::to_string(total) + " (" + text + ")";
}

std::string summary_table(const MapSet& m) {
  std::string t = "<table class=\"facts\">\n";
  t += row("pupil radius", format_number("%.2f", m.pupil_radius_mm.mean) + " mm (SD " + format_number("%.2f", m.pupil_radius_mm.sd) + ")");
  t += row("opacity area", format_number("%.2f", m.summary.opacity_area_mm2) + " mm² (cells with p_opaque >= 0.5)");
  t += row("opacity centroid", m.summary.opacity_centroid_mm
                                   ? "x " + format_number("%.2f", m.summary.opacity_centroid_mm->x) + " mm, y " +
                                         format_number("%.2f", m.summary.opacity_centroid_mm->y) + " mm"
                                   : "no opaque cell");
  const std::optional<double> a = mean_attenuation_in_opacity(m);
  t += row("mean attenuation in the opacity", a ? format_number("%.2f", *a) + " (0 clear .. 1 dark)" : "-");
  t += row("probability of a cataract", format_number("%.3f", m.summary.cataract_p));
  t += "</table>\n";
  return t;
}

const char* kStyle = R"(
body { font-family: "DejaVu Sans", sans-serif; color: #1a1a1a; margin: 24px auto; max-width: 1000px; line-height: 1.4; }
h1 { font-size: 24px; margin-bottom: 4px; }
h2 { font-size: 18px; border-bottom: 1px solid #bbb; padding-bottom: 2px; margin-top: 28px; }
h3 { font-size: 15px; margin-bottom: 4px; }
.sub { color: #555; margin-top: 0; }
.verdict { font-size: 18px; padding: 10px 14px; border-radius: 6px; margin: 14px 0; }
.verdict.present { background: #fde0dd; border: 1px solid #c51b7d; }
.verdict.clear { background: #e5f5e0; border: 1px solid #31a354; }
.verdict.refer { background: #fff7bc; border: 1px solid #d95f0e; }
table { border-collapse: collapse; margin: 6px 0; font-size: 13px; break-inside: avoid; page-break-inside: avoid; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
table.facts th { background: #f2f2f2; font-weight: normal; width: 240px; }
.picture { max-width: 100%; height: auto; display: block; margin: 6px 0; }
.note { color: #555; font-size: 13px; }
ul.warnings li { margin: 3px 0; }
svg.timeline { width: 100%; height: auto; font-size: 12px; }
svg.timeline .row { stroke: #ddd; }
svg.timeline .axis { stroke: #333; }
svg.timeline .realigned { stroke: #999; stroke-dasharray: 2,2; }
.legend span { display: inline-block; width: 10px; height: 10px; border-radius: 5px; margin: 0 4px 0 12px; }
figure { margin: 8px 0 16px 0; break-inside: avoid; page-break-inside: avoid; }
figcaption { font-size: 13px; color: #444; }
footer { margin-top: 32px; font-size: 12px; color: #666; border-top: 1px solid #ccc; padding-top: 6px; }
@page { size: A4; margin: 14mm; }
@media print { body { margin: 0; max-width: none; } h2 { break-after: avoid; page-break-after: avoid; } }
)";

}  // namespace

Result<ReportPage> make_report(const ReportRequest& request, const std::string& scratch_dir, bool* machine_failure) {
  const auto progress = [&](const std::string& what) {
    if (request.progress) request.progress(what);
  };
  if (machine_failure) *machine_failure = false;
  // The inputs are checked first; what fails after that is the machine's.
  const auto machine = [&](Error e) {
    if (machine_failure) *machine_failure = true;
    return e;
  };
  auto loaded = load_session(request.session_dir, "session");
  if (!loaded.ok()) return loaded.error();
  const Session& s = loaded.value();
  const MapSet& m = s.maps;

  std::optional<MapSet> truth;
  if (!request.truth_path.empty()) {
    auto t = read_maps_file(request.truth_path);
    if (!t.ok()) return t.error();
    truth = std::move(t).value();
  }
  std::optional<Session> previous;
  if (!request.previous_dir.empty()) {
    auto p = load_session(request.previous_dir, "--previous");
    if (!p.ok()) return p.error();
    if (!p->maps.subject.empty() && !m.subject.empty() && p->maps.subject != m.subject) {
      return Error{"--previous " + request.previous_dir + ": a session of another person (subject " + p->maps.subject +
                   ", this one " + m.subject + ")"};
    }
    previous = std::move(p).value();
  }

  ReportPage page;
  page.title = "catra session report: eye " + m.eye;
  std::string body;
  body += "<h1>" + escape(page.title) + "</h1>\n";
  body += "<p class=\"sub\">prototype " + escape(m.prototype) + ", strategy " + escape(m.strategy) + ", observer " +
          escape(s.record.observer) + ", " + format_number("%.1f", m.duration_s / 60.0) + " minutes, " + responses_text(m) +
          " answers</p>\n";
  body += "<div class=\"verdict " + escape(outcome_of(m)) + "\">" + escape(verdict_words(m)) + "</div>\n";

  // Who / what / when.
  body += "<h2>The session</h2>\n<table class=\"facts\">\n";
  body += row("eye", m.eye + " (" + s.record.eye_label + ")");
  body += row("subject", m.subject.empty() ? "not given" : m.subject);
  body += row("prototype", m.prototype + " (lattice pitch " + format_number("%.3f", m.pitch_mm) + " mm, beam radius " +
                               format_number("%.3f", m.beam_radius_mm) + " mm)");
  body += row("strategy", m.strategy);
  body += row("observer", s.record.observer);
  body += row("seed", std::to_string(m.seed));
  body += row("software version", s.record.software_version);
  body += row("duration", format_number("%.1f", m.duration_s) + " s (" + format_number("%.1f", m.duration_s / 60.0) + " min)");
  body += row("answers", responses_text(m));
  body += row("realignments", std::to_string(m.realignments));
  body += row("why it ended", m.stop_reason.empty() ? "-" : m.stop_reason);
  if (m.planner_ms) {
    body += row("planner time per question", format_number("%.1f", m.planner_ms->mean_ms) + " ms mean, " +
                                                 format_number("%.1f", m.planner_ms->p95_ms) + " ms at the 95th percentile");
  }
  if (m.reliability) {
    const Reliability& r = *m.reliability;
    body += row("answers against confident predictions",
                std::to_string(r.contradicted) + " of " + std::to_string(r.confident) + " contradicted (" +
                    format_number("%.1f", r.expected_contradicted) + " expected from lapses)");
  }
  body += "</table>\n";

  body += "<h2>What was found</h2>\n" + summary_table(m);
  body += "<h3>Warnings</h3>\n";
  if (m.summary.warnings.empty()) {
    body += "<p>None.</p>\n";
  } else {
    body += "<ul class=\"warnings\">\n";
    for (const std::string& w : m.summary.warnings) body += "<li>" + escape(w) + "</li>\n";
    body += "</ul>\n";
  }

  // The maps and their uncertainty.
  progress("drawing the maps");
  const std::string maps_dir = (fs::path(scratch_dir) / "maps").string();
  std::error_code mkdir_ec;
  fs::create_directories(maps_dir, mkdir_ec);
  if (Status st = write_map_images(m, maps_dir, nullptr); !st.ok()) return machine(st.error());
  body += "<h2>The maps</h2>\n";
  if (m.cells.empty()) {
    body += "<p>No maps: the session found no pupil to map.</p>\n";
  } else {
    auto overview = img((fs::path(maps_dir) / "overview.png").string(), "the session's maps, each beside its SD");
    if (!overview.ok()) return machine(overview.error());
    body += "<figure>" + overview.value() +
            "<figcaption>Each map over the lens (millimetres, +y up, the pupil outlined in white; grey: no cell), "
            "beside it its posterior SD: how uncertain each cell's value still is.</figcaption></figure>\n";
  }

  // The answers over time.
  body += "<h2>The answers</h2>\n";
  body += "<p class=\"legend\">Each mark is one answer at the session time it was given, above the line for <span "
          "style=\"background:#e66101\"></span>seen / faded / test brighter / right / halo stronger, below it for "
          "<span style=\"background:#5e3c99\"></span>the other answer; a dashed line marks a realignment.</p>\n";
  body += answer_timeline_svg(s.trials);
  body += answer_table_html(s.trials);

  // Against the truth (a simulated session).
  if (truth) {
    progress("comparing with the truth");
    body += "<h2>Compared with the truth</h2>\n";
    body += "<p class=\"note\">Truth: " + escape(request.truth_path) + " (eye " + escape(truth->eye) + ", prototype " +
            escape(truth->prototype) + "). The scores are those of <code>catra score</code> (docs/maps-json.md).</p>\n";
    ScoreOptions options;
    options.fovea_radius_deg = request.fovea_radius_deg;
    if (!same_lattice(*truth, m)) {
      return Error{"--truth " + request.truth_path + ": maps of prototype " + truth->prototype + " (pitch " +
                   format_number("%.6g", truth->pitch_mm) + " mm), not of the session's " + m.prototype +
                   ": write the truth with catra truth --prototype " + m.prototype};
    }
    const nlohmann::ordered_json scores = score_to_json(score_maps(m, *truth, options));
    body += "<table class=\"facts\">\n";
    for (const auto& [key, value] : scores.items()) {
      body += row(key, value.is_null() ? "-" : (value.is_number_float() ? format_number("%.4g", value.get<double>()) : value.dump()));
    }
    body += "</table>\n";
    const std::string truth_dir = (fs::path(scratch_dir) / "truth").string();
    fs::create_directories(truth_dir, mkdir_ec);
    std::vector<std::string> written;
    if (Status st = write_comparison_images(m, *truth, truth_dir, &written); !st.ok()) return machine(st.error());
    for (const std::string& path : written) {
      if (path.size() < 15 || path.compare(path.size() - 15, 15, "-comparison.png") != 0) continue;
      const std::string name = fs::path(path).filename().string();
      auto picture = img(path, "truth, estimate and difference of " + name);
      if (!picture.ok()) return machine(picture.error());
      body += "<figure>" + picture.value() + "</figure>\n";
    }
  }

  // Since the previous session (progression).
  if (previous) {
    progress("comparing with the previous session");
    const MapSet& p = previous->maps;
    body += "<h2>Since the previous session</h2>\n";
    body += "<p class=\"note\">Previous: " + escape(previous->dir) + " (" + escape(previous->record.software_version) +
            ", prototype " + escape(p.prototype) + ", strategy " + escape(p.strategy) + ").</p>\n";
    if (p.eye != m.eye) {
      body += "<p class=\"note\">The previous session names another eye (" + escape(p.eye) + ", this one " +
              escape(m.eye) + "): check that both are of the same eye.</p>\n";
      page.notes.push_back("--previous: the previous session names eye " + p.eye + ", this one " + m.eye);
    }
    const std::optional<double> a_now = mean_attenuation_in_opacity(m), a_then = mean_attenuation_in_opacity(p);
    body += "<table><tr><th></th><th>previous</th><th>now</th><th>change</th></tr>\n";
    const auto delta = [&](const std::string& name, double then, double now, const char* f) {
      body += "<tr><td>" + escape(name) + "</td><td>" + format_number(f, then) + "</td><td>" + format_number(f, now) + "</td><td>" +
              (now - then >= 0 ? "+" : "") + format_number(f, now - then) + "</td></tr>\n";
    };
    delta("opacity area (mm²)", p.summary.opacity_area_mm2, m.summary.opacity_area_mm2, "%.2f");
    if (a_now && a_then) delta("mean attenuation in the opacity", *a_then, *a_now, "%.3f");
    delta("probability of a cataract", p.summary.cataract_p, m.summary.cataract_p, "%.3f");
    delta("pupil radius (mm)", p.pupil_radius_mm.mean, m.pupil_radius_mm.mean, "%.2f");
    body += "<tr><td>verdict</td><td>" + escape(outcome_of(p)) + "</td><td>" + escape(outcome_of(m)) +
            "</td><td></td></tr>\n</table>\n";
    if (!same_lattice(p, m)) {
      body += "<p class=\"note\">The previous session used another lattice (prototype " + escape(p.prototype) +
              "): its maps cannot be compared cell by cell, only the figures above.</p>\n";
      page.notes.push_back("--previous: another lattice (prototype " + p.prototype + "); maps not compared cell by cell");
    } else {
      const std::string prev_dir = (fs::path(scratch_dir) / "previous").string();
      fs::create_directories(prev_dir, mkdir_ec);
      std::vector<std::string> written;
      if (Status st = write_comparison_images(m, p, prev_dir, &written, ComparisonLabels{"previous", "now"}); !st.ok())
        return machine(st.error());
      for (const std::string& path : written) {
        if (path.size() < 15 || path.compare(path.size() - 15, 15, "-comparison.png") != 0) continue;
        auto picture = img(path, "previous, now and change of " + fs::path(path).filename().string());
        if (!picture.ok()) return machine(picture.error());
        body += "<figure>" + picture.value() + "</figure>\n";
      }
    }
  }

  // How this eye sees (the paper's section 4). Without cells there is no
  // lens to see through (no pupil was found): no view rather than a black one.
  if (!request.scene_path.empty() && m.cells.empty()) {
    page.notes.push_back("no maps (no pupil found): the view of the scene is left out");
  } else if (!request.scene_path.empty()) {
    progress("rendering " + fs::path(request.scene_path).filename().string() + " through the maps");
    auto scene = render::load_scene(request.scene_path, "");
    if (!scene.ok()) return scene.error();
    const render::Aperture aperture = render::aperture_from_maps(m, 0.05, "maps " + s.dir + "/maps.json");
    render::RenderOptions options;
    options.threads = request.threads;
    auto view = render::render_view(scene->scene, aperture, options);
    if (!view.ok()) return machine(Error{request.scene_path + ": " + view.error().message});
    const std::string view_path = (fs::path(scratch_dir) / "view.png").string();
    if (Status st = render::write_side_by_side_png({&scene->scene.radiance, &view->image}, 0.0, view_path); !st.ok())
      return machine(st.error());
    auto picture = img(view_path, "the scene, and how this eye sees it", "picture");
    if (!picture.ok()) return machine(picture.error());
    body += "<h2>How this eye sees</h2>\n<figure>" + picture.value() + "<figcaption>Left: " +
            escape(fs::path(request.scene_path).filename().string()) +
            " as a clear eye sees it; right: through this session's maps (catra render: the light each part of the "
            "lens passes, its scatter as a halo, and glare). Focused far, 40 degrees across.</figcaption></figure>\n";
    if (!view->info.scatter_known) {
      body += "<p class=\"note\">Scatter unknown: this session measured attenuation but no PSF (prototype " +
              escape(m.prototype) + "), so the light the cataract takes is taken from the view and none of it "
              "spread as a halo; the real view is likely worse.</p>\n";
    }
  }

  body += "<footer>Made by catra " + escape(request.report_version) + " from " + escape(s.dir) +
          " (maps.json and session.sqlite). The maps are estimates from the person's answers, with the uncertainty "
          "shown; they are not a diagnosis.</footer>\n";

  page.html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escape(page.title) +
              "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n" + body + "</body>\n</html>\n";
  return page;
}

}  // namespace catra::report
