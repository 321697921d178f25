// Charts of study results, drawn by gnuplot (Debian's gnuplot-nox): each
// chart is written as PNG (pngcairo) and SVG, with a title, axis labels with
// units and a legend. The data and the gnuplot script are written beside them
// (`<base>.dat`, `<base>.gp`) so anyone can redraw or restyle a chart.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/base/error.h"

namespace catra {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  // Optional band (e.g. the interquartile range across a cohort), drawn as a
  // translucent area behind the line; empty for none, else same size as x.
  std::vector<double> y_low;
  std::vector<double> y_high;
  bool points_only = false;  // draw markers without a line
};

struct Chart {
  std::string title;
  std::string x_label;  // with units, e.g. "responses" or "simulated session time (min)"
  std::string y_label;
  std::vector<Series> series;
  bool log_x = false;
  std::optional<std::pair<double, double>> x_range;
  std::optional<std::pair<double, double>> y_range;
  bool diagonal = false;  // draw y = x (for ROC charts)
};

// Writes <base>.png and <base>.svg (and <base>.dat, <base>.gp); `written`
// receives the image paths. An Error names the file and gnuplot's complaint.
Status write_chart(const Chart& chart, const std::string& base_path, std::vector<std::string>* written);

}  // namespace catra
