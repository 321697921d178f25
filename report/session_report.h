// `catra report DIR` (issue 15): one page a clinician looks at, of one
// finished session. Self-contained HTML (styles inline, every picture a
// data: URI, no script, nothing fetched), printable to PDF:
//
//   - who / what / when: eye, subject (as the log keeps it), prototype,
//     strategy, observer, seed, software version, duration, answers per task,
//     why the session ended;
//   - the verdict (present / clear / refer) and the summary in plain words,
//     the warnings;
//   - the maps with their posterior SDs (engine/maps' pictures: pupil
//     outline, colour scales, millimetre axes);
//   - the answer timeline (report/timeline.h);
//   - with a truth file (a simulated session): truth, estimate and
//     difference side by side with the scores (the paper's Figure 10);
//   - with a previous session of the same eye: previous, now and change
//     (progression);
//   - how this eye sees the example night-driving scene (render/, the
//     paper's section 4), through the session's maps.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/base/error.h"

namespace catra::report {

struct ReportRequest {
  std::string session_dir;
  std::string truth_path;    // "": no comparison with the truth
  std::string previous_dir;  // "": no progression
  std::string scene_path;    // "": no view of a scene
  double fovea_radius_deg = 2.5;  // the scores' (catra score --fovea-radius-deg)
  int threads = 0;                // the renderer's; 0: the machine's cores
  std::string report_version;     // the catra that makes the report
  // Called with a line of progress for the person waiting ("rendering the
  // night scene", ...); may be empty.
  std::function<void(const std::string&)> progress;
};

struct ReportPage {
  std::string html;
  std::string title;               // e.g. "catra session report: eye e2-nuclear"
  std::vector<std::string> notes;  // what the page left out and why, for the terminal too
};

// Reads the session (maps.json and its log, which must be finished), the
// truth and the previous session, makes the pictures in `scratch_dir` (an
// existing, empty folder; left for the caller to remove) and the page.
// Errors name the file or folder and the rule; `machine_failure` (when
// given) is set when the inputs were good but drawing, rendering or a file
// operation failed (exit 1 rather than 2).
Result<ReportPage> make_report(const ReportRequest& request, const std::string& scratch_dir,
                               bool* machine_failure = nullptr);

}  // namespace catra::report
