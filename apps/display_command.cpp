// `catra display`: the frames of one stimulus (or of every kind the prototype
// runs) on a prototype, for checking a build of the hardware: written as PNGs
// of the code values each layer shows in each slice (drawn through the OpenGL
// pipeline offscreen and read back, unless --direct), with a labelled contact
// sheet, and/or shown in the prototype's windows. Prints what the frames
// really show and what the layers resolve there.
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "display/layout/frame_images.h"
#include "display/presenters/offscreen_presenter.h"
#include "display/presenters/window_presenter.h"
#include "display/layout/stimulus_layout.h"
#include "display/layout/stimulus_report.h"
#include "engine/optics/geometry.h"

namespace catra {

namespace {

struct DisplayArgs {
  std::string prototype = "phone";
  std::string stimulus;
  std::string cell, reference_cell;
  int dot_radius_px = -1;
  double luminance = -1.0, reference_luminance = -1.0, ring_radius_mm = -1.0, contrast = -1.0;
  int orientation = -1, orientations = -1;
  double beta = -1.0, sigma_deg = -1.0, dwell_s = -1.0, slice_ms = 250.0, seconds = 0.0;
  std::string out;
  bool window = false, windowed = false, direct = false, quiet = false;
  int far_monitor = 0, near_monitor = 1;
};

int bad_input(const std::string& m) {
  std::cerr << "catra display: " << m << "\n";
  return kExitBadInput;
}

Result<Cell> parse_cell(const std::string& text, const std::string& option) {
  std::istringstream in(text);
  Cell c;
  char comma = 0;
  if (!(in >> c.i >> comma >> c.j) || comma != ',' || !(in >> std::ws).eof()) {
    return Error{option + ": must be I,J (two whole numbers, the lattice cell; got \"" + text + "\")"};
  }
  return c;
}

int run_display(const DisplayArgs& a) {
  auto proto = load_prototype(a.prototype);
  if (!proto.ok()) return bad_input(proto.error().message);
  const Prototype& p = proto.value();
  std::vector<Task> tasks;
  if (a.stimulus == "all") {
    tasks = p.tests;
  } else {
    auto t = task_from_name(a.stimulus);
    if (!t) return bad_input("--stimulus: must be pupil, scan, brightness, contrast, psf or all (got \"" + a.stimulus + "\")");
    if (Status s = require_task(p, *t); !s.ok()) return bad_input("--stimulus: " + s.error().message);
    tasks = {*t};
  }
  if (a.out.empty() && !a.window) return bad_input("nothing to do: give --out DIR (write PNGs) and/or --window (show them)");
  if (!(a.slice_ms > 0.0)) return bad_input("--slice-ms: must be > 0");
  if (!(a.seconds >= 0.0)) return bad_input("--seconds: must be >= 0");
  auto in01 = [&](double v, const char* name) -> Status {
    if (v != -1.0 && !(v >= 0.0 && v <= 1.0)) return Error{std::string(name) + ": must be in [0, 1]"};
    return {};
  };
  for (auto [v, n] : {std::pair{a.luminance, "--luminance"}, std::pair{a.reference_luminance, "--reference-luminance"},
                      std::pair{a.contrast, "--contrast"}, std::pair{a.beta, "--beta"}}) {
    if (Status s = in01(v, n); !s.ok()) return bad_input(s.error().message);
  }
  if (a.orientations != -1 && a.orientations < 2) return bad_input("--orientations: must be >= 2");

  LayoutOptions lo;
  lo.slice_s = a.slice_ms / 1000.0;
  const StimulusLayout layout(p, lo);
  std::unique_ptr<OffscreenPresenter> offscreen;
  if (!a.out.empty() && !a.direct) {
    auto made = OffscreenPresenter::create(p);
    if (!made.ok()) return bad_input("the offscreen presenter: " + made.error().message + " (--direct writes the frames without OpenGL)");
    offscreen = std::move(made).value();
  }
  std::unique_ptr<WindowPresenter> window;
  if (a.window) {
    WindowOptions wo;
    wo.far_monitor = a.far_monitor;
    wo.near_monitor = a.near_monitor;
    wo.windowed = a.windowed;
    auto made = WindowPresenter::open(p, wo);
    if (!made.ok()) return bad_input("--window: " + made.error().message);
    window = std::move(made).value();
  }

  std::vector<SheetRow> rows;
  for (Task task : tasks) {
    Stimulus s = example_stimulus(p, task);
    if (!a.cell.empty()) {
      auto c = parse_cell(a.cell, "--cell");
      if (!c.ok()) return bad_input(c.error().message);
      s.cell = c.value();
    }
    if (!a.reference_cell.empty()) {
      auto c = parse_cell(a.reference_cell, "--reference-cell");
      if (!c.ok()) return bad_input(c.error().message);
      s.reference_cell = c.value();
    }
    if (a.dot_radius_px >= 0) s.dot_radius_px = a.dot_radius_px;
    if (a.luminance >= 0) s.luminance_rel = a.luminance;
    if (a.reference_luminance >= 0) s.reference_luminance_rel = a.reference_luminance;
    if (a.ring_radius_mm >= 0) s.ring_radius_mm = a.ring_radius_mm;
    if (a.contrast >= 0) s.contrast = a.contrast;
    if (a.orientations > 0) s.n_orientations = a.orientations;
    if (a.orientation >= 0) s.orientation = a.orientation % s.n_orientations;
    if (a.beta >= 0) s.model_beta = a.beta;
    if (a.sigma_deg > 0) s.model_sigma_deg = a.sigma_deg;
    if (a.dwell_s > 0) s.dwell_s = a.dwell_s;
    // A stimulus that does not fit the screens is bad input here, not a bug.
    const int span = std::max({std::abs(s.cell.i), std::abs(s.cell.j), std::abs(s.reference_cell.i),
                               std::abs(s.reference_cell.j)}) + s.dot_radius_px;
    if (span >= std::min(p.far_width_px, p.far_height_px) / 2) {
      return bad_input("--cell/--reference-cell: off the far layer (" + std::to_string(p.far_width_px) + " x " +
                       std::to_string(p.far_height_px) + " pixels)");
    }
    if (task == Task::kPupil && s.ring_radius_mm / scan_pitch_mm(p) >= std::min(p.far_width_px, p.far_height_px) / 2 - 1) {
      return bad_input("--ring-radius-mm: the ring runs off the far layer");
    }

    FrameSet frames = layout.frames(s);
    if (offscreen) {
      auto drawn = offscreen->render(frames);
      if (!drawn.ok()) {
        std::cerr << "catra display: the offscreen presenter failed: " << drawn.error().message << "\n";
        return kExitFailure;
      }
      frames.slices = std::move(drawn).value();
    }
    if (!a.quiet) {
      std::cout << p.name << " " << task_name(task) << "\n";
      for (const std::string& line : describe_stimulus(layout, s)) std::cout << "  " << line << "\n";
    }
    if (!a.out.empty()) {
      auto written = write_frame_pngs(frames, a.out, p.name + "-" + task_name(task));
      if (!written.ok()) {
        std::cerr << "catra display: " << written.error().message << "\n";
        return kExitFailure;
      }
      if (!a.quiet) {
        for (const std::string& w : written.value()) std::cout << "  wrote " << w << "\n";
      }
    }
    if (window) {
      if (!a.quiet) {
        std::cout << "  showing" << (a.seconds > 0 ? " for " + std::to_string(a.seconds) + " s" : std::string()) +
                         "; any key goes on (Esc quits)\n"
                  << std::flush;
      }
      FrameSet shown = frames;
      shown.hold_s = 0.0;
      auto key = window->show(shown, a.seconds);
      if (!key.ok()) {
        std::cerr << "catra display: " << key.error().message << "\n";
        return kExitFailure;
      }
      if (key.value().key == Key::kQuit) break;
    }
    std::ostringstream caption;
    caption << task_name(task);
    rows.push_back({caption.str(), std::move(frames)});
  }
  if (!a.out.empty()) {
    const std::string sheet = a.out + "/" + p.name + "-" + (tasks.size() > 1 ? std::string("all") : task_name(tasks[0])) + "-sheet.png";
    if (Status s = write_contact_sheet(layout, rows, sheet); !s.ok()) {
      std::cerr << "catra display: " << s.error().message << "\n";
      return kExitFailure;
    }
    if (!a.quiet) std::cout << "wrote " << sheet << "\n";
  }
  return kExitOk;
}

}  // namespace

CommandRun add_display_command(CLI::App& app) {
  auto a = std::make_shared<DisplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "display", "Draw the frames of one stimulus on a prototype's layers (PNG of the code values per layer and "
                 "slice, through OpenGL offscreen, and a contact sheet; or in the prototype's windows), and say what "
                 "they really show");
  cmd->add_option("--prototype", a->prototype, "dual_lcd | dlp_mask | phone | a prototype TOML file")->capture_default_str();
  cmd->add_option("--stimulus", a->stimulus, "pupil | scan | brightness | contrast | psf | all (every kind the prototype runs)")
      ->required();
  cmd->add_option("--out", a->out, "Write DIR/PROTOTYPE-KIND-sliceK-{far,near}.png and a contact sheet into this folder");
  cmd->add_flag("--window", a->window, "Show the frames in the prototype's windows (full screen; a key goes on)");
  cmd->add_flag("--windowed", a->windowed, "--window: plain windows instead of full screen");
  cmd->add_option("--seconds", a->seconds, "--window: show each stimulus this long (0: until a key)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--far-monitor", a->far_monitor, "--window: monitor of the far layer")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--near-monitor", a->near_monitor, "--window: monitor of the near layer (dual_lcd)")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_flag("--direct", a->direct, "--out: write the frames as laid out, without drawing them through OpenGL");
  cmd->add_option("--cell", a->cell, "Test cell I,J (default: about 1 mm right and 0.5 mm up of the axis)");
  cmd->add_option("--reference-cell", a->reference_cell, "Reference cell I,J (brightness, psf; default: 1.2 mm left)");
  cmd->add_option("--dot-radius-px", a->dot_radius_px, "Dot radius k in pixels (default 0: one pixel)");
  cmd->add_option("--luminance", a->luminance, "Test dot luminance, relative to full white (default 1)");
  cmd->add_option("--reference-luminance", a->reference_luminance, "Reference dot luminance (default 0.7)");
  cmd->add_option("--ring-radius-mm", a->ring_radius_mm, "Pupil ring radius on the lens (default 2)");
  cmd->add_option("--contrast", a->contrast, "Landolt C contrast (default 0.3)");
  cmd->add_option("--orientation", a->orientation, "Landolt C opening k of n (0 right, counter-clockwise; default 1, up)");
  cmd->add_option("--orientations", a->orientations, "Landolt C: number of openings n (default 4)");
  cmd->add_option("--beta", a->beta, "PSF model beta (default 0.5)");
  cmd->add_option("--sigma-deg", a->sigma_deg, "PSF model sigma, degrees (default 2)");
  cmd->add_option("--dwell-s", a->dwell_s, "Scan: dwell of the position (default 0.5)");
  cmd->add_option("--slice-ms", a->slice_ms, "Each slice of an alternating stimulus, ms")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "Print nothing on success");
  return [a]() { return run_display(*a); };
}

}  // namespace catra
