// `catra calibrate`: fits a prototype layer's transfer curve to photometer
// readings (display/calibration/calibration.h), prints the fit and every reading's
// residual, and writes a prototype file that carries the fitted curve.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "apps/commands.h"
#include "apps/output_paths.h"
#include "display/calibration/calibration.h"
#include "display/calibration/photometer_readings.h"
#include "engine/core/atomic_file.h"
#include "engine/optics/prototype.h"

namespace catra {

namespace {

std::string formatted(const char* format, double a, double b = 0.0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

void print_parameters(const CalibrationFit& fit, std::ostream& out) {
  const auto& se = fit.gamma_standard_error;
  auto row = [&](const char* name, double value, std::optional<double> error) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-22s %12.6g %12s\n", name, value,
                  error ? formatted("%.3g", *error).c_str() : "n/a");
    out << buf;
  };
  if (fit.model == CalibrationModel::kGamma) {
    out << "model gamma: L(code) = L_max * (b + (1 - b) * (code / " << fit.max_code << ")^gamma)\n";
    char head[160];
    std::snprintf(head, sizeof head, "  %-22s %12s %12s\n", "parameter", "value", "std. error");
    out << head;
    row("max_luminance_cd_m2", fit.gamma.max_luminance_cd_m2,
        se ? std::optional<double>(se->max_luminance_cd_m2) : std::nullopt);
    row("black_level b", fit.gamma.black_level_rel, se ? std::optional<double>(se->black_level_rel) : std::nullopt);
    // 1 / b to first order: its error is se(b) / b^2.
    row("contrast_ratio 1/b", 1.0 / fit.gamma.black_level_rel,
        se ? std::optional<double>(se->black_level_rel / (fit.gamma.black_level_rel * fit.gamma.black_level_rel))
           : std::nullopt);
    row("gamma", fit.gamma.gamma, se ? std::optional<double>(se->gamma) : std::nullopt);
  } else {
    out << "model monotone: L(code) linear between " << fit.knots.size() << " knots\n";
    char head[160];
    std::snprintf(head, sizeof head, "  %6s %16s %14s\n", "code", "luminance_cd_m2", "luminance_rel");
    out << head;
    for (const TransferKnot& k : fit.knots) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "  %6d %16.6g %14.6g\n", k.code, k.luminance_rel * fit.max_luminance_cd_m2,
                    k.luminance_rel);
      out << buf;
    }
    out << "  max_luminance_cd_m2 " << formatted("%.6g", fit.max_luminance_cd_m2) << ", contrast_ratio "
        << formatted("%.6g", 1.0 / fit.black_level_rel) << "\n";
  }
}

void print_residuals(const CalibrationFit& fit, std::ostream& out) {
  out << "residuals (100 * (measured / fitted - 1)):\n";
  char buf[160];
  std::snprintf(buf, sizeof buf, "  %6s %6s %16s %14s %12s\n", "line", "code", "measured_cd_m2", "fitted_cd_m2",
                "residual_%");
  out << buf;
  for (const CalibrationResidual& r : fit.residuals) {
    std::snprintf(buf, sizeof buf, "  %6d %6d %16.6g %14.6g %12.3f\n", r.reading.line, r.reading.code,
                  r.reading.luminance_cd_m2, r.fitted_cd_m2, r.residual_percent);
    out << buf;
  }
  out << "RMS residual " << formatted("%.3f", fit.rms_residual_percent) << " %, max |residual| "
      << formatted("%.3f", fit.max_abs_residual_percent) << " %\n";
}

}  // namespace

CommandRun add_calibrate_command(CLI::App& app) {
  struct Args {
    std::string prototype, measurements, model = "gamma", out, layer = "far";
    int knots = CalibrationOptions{}.max_knots;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Fit a prototype layer's transfer curve to photometer readings (least squares on log luminance, Ceres), "
      "print the fit and the residuals, and write a prototype file that carries the fitted curve");
  cmd->add_option("--prototype", args->prototype, "dual_lcd | dlp_mask | phone | a prototype TOML file")->required();
  cmd->add_option("--measurements", args->measurements,
                  "CSV: header `code,luminance_cd_m2` (optional column `layer` far|near), one row per reading; "
                  "'#' starts a comment line")
      ->required();
  cmd->add_option("--model", args->model,
                  "gamma: L_max, black level and gamma (the prototype keys gamma, contrast_ratio, "
                  "max_luminance_cd_m2); monotone: an increasing piecewise-linear curve (key transfer_curve)")
      ->check(CLI::IsMember({"gamma", "monotone"}))
      ->capture_default_str();
  cmd->add_option("--knots", args->knots, "monotone: at most this many knots, on measured codes, denser towards code 0")
      ->check(CLI::Range(2, 65536))
      ->capture_default_str();
  cmd->add_option("--layer", args->layer,
                  "The layer the readings are of (rows of the other layer are skipped): far replaces the prototype's "
                  "gamma/transfer_curve, contrast_ratio and max_luminance_cd_m2; near (an lcd near layer, read with the "
                  "far layer white behind it) writes its own near_contrast_ratio and near_gamma/near_transfer_curve")
      ->check(CLI::IsMember({"far", "near"}))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "The calibrated prototype file (TOML) to write")->required();
  cmd->add_flag("--quiet", args->quiet, "Print nothing but errors (not the fit, the residuals or the solver's summary)");
  return [args]() {
    auto proto = load_prototype(args->prototype);
    if (!proto.ok()) {
      std::cerr << "catra calibrate: " << proto.error().message << "\n";
      return kExitBadInput;
    }
    const DisplayLayer layer = args->layer == "near" ? DisplayLayer::kNear : DisplayLayer::kFar;
    if (layer == DisplayLayer::kNear && proto->near_layer != NearLayer::kLcd) {
      std::cerr << "catra calibrate: --layer near: prototype `" << proto->name
                << "` has a fixed pinhole mask as its near layer, which shows no code values\n";
      return kExitBadInput;
    }
    const int max_code = (1 << proto->bit_depth) - 1;
    auto readings = read_photometer_csv(args->measurements, max_code, layer);
    if (!readings.ok()) {
      std::cerr << "catra calibrate: " << readings.error().message << "\n";
      return kExitBadInput;
    }
    CalibrationOptions options;
    options.model = args->model == "monotone" ? CalibrationModel::kMonotone : CalibrationModel::kGamma;
    options.max_knots = args->knots;
    auto fit = fit_transfer_curve(readings.value(), max_code, options);
    if (!fit.ok()) {
      std::cerr << "catra calibrate: " << args->measurements << ": " << fit.error().message << "\n";
      return kExitBadInput;
    }
    if (!args->quiet) {
      std::cout << "catra calibrate: prototype " << proto->name << ", " << display_layer_name(layer) << " layer, "
                << readings->size() << " readings from " << args->measurements << "\n";
      print_parameters(fit.value(), std::cout);
      print_residuals(fit.value(), std::cout);
      for (const std::string& note : fit->notes) std::cout << "note: " << note << "\n";
      std::cout << fit->solver_summary << "\n";
    }

    const Prototype calibrated = calibrated_prototype(proto.value(), fit.value(), layer);
    const std::string header = "# " + proto->name + ", " + display_layer_name(layer) + " layer calibrated by `catra calibrate --model " +
                               calibration_model_name(options.model) + "` from " + args->measurements + " (RMS residual " +
                               formatted("%.3f", fit->rms_residual_percent) + " %)\n";
    // The output's folder only now that the input is checked (output_paths.h).
    if (Status s = make_parent_folders("--out", args->out); !s.ok()) {
      std::cerr << "catra calibrate: " << s.error().message << "\n";
      return kExitFailure;
    }
    if (Status s = write_file_atomically(args->out, header + prototype_to_toml(calibrated) + "\n"); !s.ok()) {
      std::cerr << "catra calibrate: " << s.error().message << "\n";
      return kExitFailure;
    }
    if (!args->quiet) std::cout << "wrote " << args->out << "\n";
    return kExitOk;
  };
}

}  // namespace catra
