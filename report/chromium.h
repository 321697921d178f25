// Headless Chromium (Debian's `chromium`) as the report's printer: the page
// to PDF (--print-to-pdf) or to a screenshot (the report's test). Run with
// no sandbox (root in CI), a fresh profile in a scratch folder, and every
// host name resolving to nothing, so that a page that tried to fetch
// anything would show it missing rather than reach the network.
#pragma once

#include <string>

#include "engine/base/error.h"

namespace catra::report {

// The Chromium binary: $CATRA_CHROMIUM, else `chromium` on the PATH.
std::string chromium_binary();

// Prints `html_path` to `pdf_path` (A4, the page's own @page margins, no
// header or footer). `work_dir`: an existing folder for the profile and the
// browser's log. Errors say what failed and end with the log's last lines.
Status print_pdf(const std::string& html_path, const std::string& pdf_path, const std::string& work_dir,
                 int timeout_s = 120);
// A PNG of the page as a window of width x height CSS pixels shows it.
Status screenshot(const std::string& html_path, const std::string& png_path, int width_px, int height_px,
                  const std::string& work_dir, int timeout_s = 120);

}  // namespace catra::report
