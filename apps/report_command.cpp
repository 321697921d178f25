// `catra report DIR`: the session report (report/session_report.h) as one
// self-contained HTML page and its PDF (headless Chromium, report/chromium.h).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <utility>

#include "apps/commands.h"
#include "apps/output_paths.h"
#include "engine/core/atomic_file.h"
#include "engine/core/version.h"
#include "report/chromium.h"
#include "report/session_report.h"

#ifndef CATRA_SOURCE_SCENES_DIR
#define CATRA_SOURCE_SCENES_DIR ""
#endif

namespace catra {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string dir, truth, previous, out, pdf, scene, screenshot;
  bool no_pdf = false;
  bool no_view = false;
  bool quiet = false;
  double fovea_radius_deg = 2.5;
  int threads = 0;
};

// The example night-driving scene: beside an installed binary
// (PREFIX/share/catra/scenes), else in the source tree it was built from.
std::string default_scene() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "catra" / "scenes" / "night-driving.exr";
    if (fs::is_regular_file(installed, ec)) return installed.string();
  }
  const fs::path source = fs::path(CATRA_SOURCE_SCENES_DIR) / "night-driving.exr";
  if (!std::string(CATRA_SOURCE_SCENES_DIR).empty() && fs::is_regular_file(source, ec)) return source.string();
  return "";
}

int run_report(const ReportArgs& a) {
  const auto bad = [](const std::string& why) {
    std::cerr << "catra report: " << why << "\n";
    return kExitBadInput;
  };
  std::error_code ec;
  if (!fs::is_directory(a.dir, ec)) return bad(a.dir + ": no such session folder");
  if (a.no_pdf && !a.pdf.empty()) return bad("--pdf and --no-pdf: give one");
  if (a.no_view && !a.scene.empty()) return bad("--scene and --no-view: give one");
  if (!a.scene.empty() && !fs::is_regular_file(a.scene, ec)) return bad("--scene " + a.scene + ": no such file");
  if (!a.truth.empty() && !fs::is_regular_file(a.truth, ec)) return bad("--truth " + a.truth + ": no such file");
  if (!(a.fovea_radius_deg > 0.0)) return bad("--fovea-radius-deg: must be > 0");
  if (a.threads < 0) return bad("--threads: must be >= 0");
  const std::string html_path = a.out.empty() ? (fs::path(a.dir) / "report.html").string() : a.out;
  const std::string pdf_path = a.no_pdf ? "" : (a.pdf.empty() ? (fs::path(html_path).replace_extension(".pdf")).string() : a.pdf);
  if (!pdf_path.empty() && fs::absolute(pdf_path).lexically_normal() == fs::absolute(html_path).lexically_normal())
    return bad("--pdf " + pdf_path + ": the same file as the HTML (--out)");

  report::ReportRequest request;
  request.session_dir = a.dir;
  request.truth_path = a.truth;
  request.previous_dir = a.previous;
  request.fovea_radius_deg = a.fovea_radius_deg;
  request.threads = a.threads;
  request.report_version = kSoftwareVersion;
  std::vector<std::string> notes;
  if (!a.no_view) {
    request.scene_path = a.scene.empty() ? default_scene() : a.scene;
    if (request.scene_path.empty()) notes.push_back("no example scene found: the view is left out (give --scene FILE)");
  }
  if (!a.quiet) request.progress = [](const std::string& what) { std::cerr << "catra report: " << what << "\n"; };

  std::string pattern = (fs::temp_directory_path() / "catra-report-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    std::cerr << "catra report: cannot make a scratch folder in " << fs::temp_directory_path().string() << "\n";
    return kExitFailure;
  }
  const std::string scratch = pattern;
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(dir, e);
    }
  } cleanup{scratch};

  bool machine_failure = false;
  auto page = report::make_report(request, scratch, &machine_failure);
  if (!page.ok()) {
    if (!machine_failure) return bad(page.error().message);
    std::cerr << "catra report: " << page.error().message << "\n";
    return kExitFailure;
  }
  for (const std::string& n : page->notes) notes.push_back(n);
  // The outputs' folders only now that the page is made: bad input (found
  // while making it, too) leaves no folder behind; a folder that cannot be
  // made is a failure to write, as in catra export.
  for (const auto& [option, path] : {std::pair<std::string, std::string>{"--out", html_path},
                                     {"--pdf", pdf_path}, {"--screenshot", a.screenshot}}) {
    if (path.empty()) continue;
    if (Status s = make_parent_folders(option, path); !s.ok()) {
      std::cerr << "catra report: " << s.error().message << "\n";
      return kExitFailure;
    }
  }
  if (Status s = write_file_atomically(html_path, page->html); !s.ok()) {
    std::cerr << "catra report: " << s.error().message << "\n";
    return kExitFailure;
  }
  if (!pdf_path.empty()) {
    if (!a.quiet) std::cerr << "catra report: printing the PDF (headless Chromium)\n";
    const std::string tmp_pdf = pdf_path + ".partial";
    if (Status s = report::print_pdf(html_path, tmp_pdf, scratch); !s.ok()) {
      fs::remove(tmp_pdf, ec);
      std::cerr << "catra report: the PDF: " << s.error().message << " (the HTML is written: " << html_path << ")\n";
      return kExitFailure;
    }
    fs::rename(tmp_pdf, pdf_path, ec);
    if (ec) {
      std::cerr << "catra report: " << pdf_path << ": cannot be written (" << ec.message() << ")\n";
      return kExitFailure;
    }
  }
  if (!a.screenshot.empty()) {
    // The page's top as a window of 1100 x 1500 CSS pixels shows it (the
    // README's picture of the report, and the report's test).
    const std::string tmp_png = a.screenshot + ".partial.png";
    if (Status s = report::screenshot(html_path, tmp_png, 1100, 1500, scratch); !s.ok()) {
      fs::remove(tmp_png, ec);
      std::cerr << "catra report: --screenshot: " << s.error().message << "\n";
      return kExitFailure;
    }
    fs::rename(tmp_png, a.screenshot, ec);
    if (ec) {
      std::cerr << "catra report: " << a.screenshot << ": cannot be written (" << ec.message() << ")\n";
      return kExitFailure;
    }
  }
  if (!a.quiet) {
    for (const std::string& n : notes) std::cerr << "catra report: note: " << n << "\n";
    std::cout << "catra report: wrote " << html_path << (pdf_path.empty() ? "" : " and " + pdf_path) << "\n";
  }
  return kExitOk;
}

}  // namespace

CommandRun add_report_command(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report", "Write a session's report: one self-contained HTML page (no network needed) and its PDF: the session, "
                "the verdict, the maps with their SDs, the warnings, the answers over time, the view of a night scene, "
                "and with --truth or --previous the comparison");
  cmd->add_option("DIR", a->dir, "A finished session folder (catra screen --out DIR)")->required();
  cmd->add_option("--truth", a->truth, "Truth maps of the session's eye and prototype (catra truth): truth, estimate "
                                       "and difference side by side, with the scores");
  cmd->add_option("--previous", a->previous, "An earlier session of the same eye: what changed since (progression)");
  cmd->add_option("--out", a->out, "The HTML file (default: DIR/report.html)");
  cmd->add_option("--pdf", a->pdf, "The PDF file (default: the HTML's path with .pdf)");
  cmd->add_flag("--no-pdf", a->no_pdf, "Write the HTML only (no Chromium needed)");
  cmd->add_option("--screenshot", a->screenshot, "Also a PNG of the page's top, 1100 x 1500 px, as headless Chromium shows it");
  cmd->add_option("--scene", a->scene, "The scene the person's view is rendered of (default: the example night-driving scene)");
  cmd->add_flag("--no-view", a->no_view, "Leave the person's view out (no render)");
  cmd->add_option("--fovea-radius-deg", a->fovea_radius_deg, "With --truth: as catra score --fovea-radius-deg")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "The renderer's worker threads (0: the machine's cores)")->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "Print nothing but errors");
  return [a]() { return run_report(*a); };
}

}  // namespace catra
