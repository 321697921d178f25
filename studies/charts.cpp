#include "studies/charts.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "engine/core/atomic_file.h"

extern char** environ;

namespace catra {

namespace {

// The terminals, exactly: 900 x 600 px is legible on a laptop screen and in a
// two-column report; DejaVu Sans ships with fonts-dejavu-core, so the text
// metrics (and the key's width) do not depend on what else is installed.
constexpr const char* kPngTerminal = "set terminal pngcairo size 900,600 font \"DejaVu Sans,11\"";
constexpr const char* kSvgTerminal = "set terminal svg size 900,600 dynamic font \"DejaVu Sans,11\"";

// Shortest text that reads back to the same double (std::to_chars), so the
// .dat holds the numbers exactly and 0.1 stays "0.1". gnuplot cannot place a
// non-finite point: NaN (and +-inf, written as NaN) is its "undefined" value,
// which leaves a gap in the line.
std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A gnuplot string literal. Single quotes, because inside double quotes
// gnuplot expands backslash escapes and runs `backquoted` text as a shell
// command (gnuplot 5.4 manual, "Substitution of system commands in
// backquotes": "anywhere ... except inside strings delimited by single
// quotes"); inside single quotes the only special character is the quote
// itself, written twice ("Quote Marks").
// Control characters (a newline would end the command) become spaces.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

// A label on one line, for the comments of the .dat.
std::string one_line(const std::string& text) {
  std::string out = text;
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  return out;
}

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// The chart's own consistency, checked before any file is touched.
Status validate(const Chart& chart, const std::string& png_path) {
  bool any_point = false;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const std::string which = png_path + ": series " + std::to_string(i) + " ('" + s.label + "')";
    if (s.y.size() != s.x.size()) {
      return Error{which + ": y has " + std::to_string(s.y.size()) + " values, x " + std::to_string(s.x.size())};
    }
    const bool band = !s.y_low.empty() || !s.y_high.empty();
    if (band && (s.y_low.size() != s.x.size() || s.y_high.size() != s.x.size())) {
      return Error{which + ": the band needs y_low and y_high with one value per x (" + std::to_string(s.x.size()) +
                   "), got " + std::to_string(s.y_low.size()) + " and " + std::to_string(s.y_high.size())};
    }
    for (std::size_t j = 0; j < s.x.size(); ++j) {
      if (chart.log_x && std::isfinite(s.x[j]) && s.x[j] <= 0.0) {
        return Error{which + ": x = " + number(s.x[j]) + " cannot be placed on a log x axis (need x > 0)"};
      }
      any_point = any_point || (std::isfinite(s.x[j]) && std::isfinite(s.y[j]));
    }
  }
  if (!any_point && !chart.diagonal) return Error{png_path + ": nothing to plot (no series has a finite point)"};
  const auto check_range = [&](const std::optional<std::pair<double, double>>& range, const char* name,
                               bool log) -> Status {
    if (!range) return {};
    if (!std::isfinite(range->first) || !std::isfinite(range->second)) {
      return Error{png_path + ": " + name + " [" + number(range->first) + ", " + number(range->second) +
                   "] must be finite"};
    }
    if (log && (range->first <= 0.0 || range->second <= 0.0)) {
      return Error{png_path + ": " + name + " [" + number(range->first) + ", " + number(range->second) +
                   "] must be positive on a log axis"};
    }
    return {};
  };
  CATRA_TRY(check_range(chart.x_range, "x_range", chart.log_x));
  CATRA_TRY(check_range(chart.y_range, "y_range", false));
  return {};
}

// One block per series, separated by two blank lines so that gnuplot's
// `index i` selects series i (gnuplot 5.4 manual, "index"). An empty series
// gets one undefined row, because a block of comments alone would not count
// as a block and every later index would shift.
std::string data_text(const Chart& chart, const std::string& base_name) {
  std::ostringstream out;
  out << "# " << base_name << ".dat: data of the chart '" << one_line(chart.title) << "', written by catra\n"
      << "# (studies/charts.cpp). One block per series (gnuplot index 0, 1, ...), columns x y [low high];\n"
      << "# NaN marks an undefined value.\n";
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const bool band = !s.y_low.empty();
    if (i > 0) out << "\n\n";
    out << "# index " << i << ": " << one_line(s.label) << (band ? " (x y low high)" : " (x y)") << "\n";
    if (s.x.empty()) out << (band ? "NaN NaN NaN NaN\n" : "NaN NaN\n");
    for (std::size_t j = 0; j < s.x.size(); ++j) {
      out << number(s.x[j]) << ' ' << number(s.y[j]);
      if (band) out << ' ' << number(s.y_low[j]) << ' ' << number(s.y_high[j]);
      out << '\n';
    }
  }
  return out.str();
}

// On a log axis gnuplot labels only the powers of ten, so a chart over
// 10..80 responses reads "10" and "100" and nothing between. Over up to three
// decades the 2 and 5 multiples are labelled too (the 1-2-5 series); ticks
// outside the drawn range are dropped by gnuplot.
std::string log_ticks(const Chart& chart) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  const auto take = [&](double x) {
    if (std::isfinite(x) && x > 0.0) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  };
  if (chart.x_range) {
    take(chart.x_range->first);
    take(chart.x_range->second);
  } else {
    for (const Series& s : chart.series) {
      for (double x : s.x) take(x);
    }
  }
  if (!(hi > 0.0) || hi / lo > 1000.0) return "";
  std::string ticks;
  for (int e = static_cast<int>(std::floor(std::log10(lo))); e <= static_cast<int>(std::ceil(std::log10(hi))); ++e) {
    for (double m : {2.0, 5.0}) {
      const std::string v = number(m * std::pow(10.0, e));
      ticks += (ticks.empty() ? "" : ", ") + quoted(v) + " " + v;
    }
  }
  return "set xtics add (" + ticks + ")\n";
}

// The script names its files by variables with the final names as defaults,
// so that `gnuplot <base>.gp` in the chart's folder redraws the chart, while
// catra passes the temporary names it renames into place afterwards.
std::string script_text(const Chart& chart, const std::string& base_name) {
  std::ostringstream gp;
  gp << "# " << base_name << ".gp: written by catra (studies/charts.cpp). Redraw from this folder with\n"
     << "#   gnuplot " << base_name << ".gp\n"
     << "# or choose the files: gnuplot -e \"png_path='other.png'\" " << base_name << ".gp\n"
     << "if (!exists(\"data_path\")) data_path = " << quoted(base_name + ".dat") << "\n"
     << "if (!exists(\"png_path\")) png_path = " << quoted(base_name + ".png") << "\n"
     << "if (!exists(\"svg_path\")) svg_path = " << quoted(base_name + ".svg") << "\n"
     << "set encoding utf8\n"
     // noenhanced: labels are plain text, so "x_1" or "mm^2" print as written
     // instead of as enhanced-text subscripts and superscripts.
     << "set title " << quoted(chart.title) << " noenhanced\n"
     << "set xlabel " << quoted(chart.x_label) << " noenhanced\n"
     << "set ylabel " << quoted(chart.y_label) << " noenhanced\n"
     // Below the plot, so the key never covers data, whichever corner it is in.
     << "set key below horizontal height 1\n"
     << "set grid\n"
     // A margin around autoscaled data, so that markers on the extreme values
     // are not cut in half by the border (ignored where a range is given).
     << "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n";
  if (chart.log_x) {
    gp << "set logscale x 10\n";
    gp << log_ticks(chart);
  }
  if (chart.x_range) gp << "set xrange [" << number(chart.x_range->first) << ":" << number(chart.x_range->second) << "]\n";
  if (chart.y_range) gp << "set yrange [" << number(chart.y_range->first) << ":" << number(chart.y_range->second) << "]\n";
  gp << "set style fill transparent solid 0.2 noborder\n";

  // Bands first, so that every line and marker is drawn over every band; a
  // band takes its series' colour (lc i + 1) and stays out of the key.
  std::vector<std::string> clauses;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    if (chart.series[i].y_low.empty()) continue;
    clauses.push_back("data_path index " + std::to_string(i) + " using 1:3:4 with filledcurves lc " +
                      std::to_string(i + 1) + " notitle");
  }
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    clauses.push_back("data_path index " + std::to_string(i) + " using 1:2 with " +
                      (s.points_only ? "points" : "linespoints lw 2") + " lc " + std::to_string(i + 1) +
                      " pt 7 ps 1.2 title " + quoted(s.label) + " noenhanced");
  }
  if (chart.diagonal) clauses.push_back("x with lines dt 2 lw 1.5 lc rgb 'gray40' title 'chance'");

  gp << kPngTerminal << "\n"
     << "set output png_path\n"
     << "plot ";
  for (std::size_t i = 0; i < clauses.size(); ++i) gp << (i ? ", \\\n     " : "") << clauses[i];
  gp << "\n" << kSvgTerminal << "\n"
     << "set output svg_path\n"
     << "replot\n"
     << "unset output\n";
  return gp.str();
}

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// Runs gnuplot without a shell (so no path needs shell quoting), its stdin
// and stdout on /dev/null, its stderr collected for the Error.
Status run_gnuplot(const std::string& script_path, const std::string& assignments, const std::string& png_path) {
  int err_pipe[2];
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    return Error{png_path + ": cannot run gnuplot: pipe: " + std::strerror(errno)};
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::string arg0 = "gnuplot", arg1 = "-e", arg2 = assignments, arg3 = script_path;
  char* argv[] = {arg0.data(), arg1.data(), arg2.data(), arg3.data(), nullptr};
  pid_t pid = -1;
  const int spawn_error = ::posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(err_pipe[1]);
  if (spawn_error != 0) {
    ::close(err_pipe[0]);
    return Error{png_path + ": cannot run gnuplot: " + std::strerror(spawn_error) +
                 " (install Debian's gnuplot-nox, which has the pngcairo and svg terminals)"};
  }
  std::string messages;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(err_pipe[0], buf, sizeof buf);
    if (n > 0) {
      messages.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(err_pipe[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                              : "signal " + std::to_string(WTERMSIG(status));
    return Error{png_path + ": gnuplot " + script_path + " failed (" + how + "): " + trimmed(messages)};
  }
  return {};
}

bool non_empty_file(const std::string& path) {
  std::error_code ec;
  return std::filesystem::file_size(path, ec) > 0 && !ec;
}

}  // namespace

Status write_chart(const Chart& chart, const std::string& base_path, std::vector<std::string>* written) {
  const std::string data_path = base_path + ".dat", script_path = base_path + ".gp";
  const std::string png_path = base_path + ".png", svg_path = base_path + ".svg";
  const std::string base_name = file_name(base_path);
  CATRA_TRY(validate(chart, png_path));
  CATRA_TRY(write_file_atomically(data_path, data_text(chart, base_name)));
  CATRA_TRY(write_file_atomically(script_path, script_text(chart, base_name)));

  // One gnuplot run draws both images under temporary names; each is renamed
  // into place only once gnuplot has succeeded, so either image is whole or
  // absent (a failed run leaves any earlier image as it was).
  bool svg_in_place = false;
  const Status s = write_path_atomically(png_path, [&](const std::string& png_tmp) -> Status {
    const Status inner = write_path_atomically(svg_path, [&](const std::string& svg_tmp) -> Status {
      const std::string assignments =
          "data_path=" + quoted(data_path) + "; png_path=" + quoted(png_tmp) + "; svg_path=" + quoted(svg_tmp);
      CATRA_TRY(run_gnuplot(script_path, assignments, png_path));
      if (!non_empty_file(png_tmp) || !non_empty_file(svg_tmp)) {
        return Error{png_path + ": gnuplot " + script_path + " exited normally but wrote no image"};
      }
      return {};
    });
    svg_in_place = inner.ok();
    return inner;
  });
  if (written) {
    if (s.ok()) written->push_back(png_path);
    if (svg_in_place) written->push_back(svg_path);
  }
  return s;
}

}  // namespace catra
