// `catra score`: a session's maps against the truth (session-output.md, "Scoring").
#include <iostream>

#include "apps/commands.h"
#include "apps/output_paths.h"
#include "engine/core/atomic_file.h"
#include "engine/maps/map_images.h"
#include "engine/maps/maps_json.h"
#include "engine/maps/score.h"

namespace catra {

CommandRun add_score_command(CLI::App& app) {
  struct Args {
    std::string maps, truth, out, images;
    ScoreOptions options;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("score", "Score a session's maps.json against truth maps; prints one JSON object");
  cmd->add_option("--maps", args->maps, "maps.json of a session")->required();
  cmd->add_option("--truth", args->truth, "truth JSON written by `catra truth`")->required();
  cmd->add_option("--fovea-radius-deg", args->options.fovea_radius_deg,
                  "Cells whose true PSF sigma reaches this are left out of the PSF and contrast metrics")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Also write the JSON object to this file");
  cmd->add_option("--images", args->images,
                  "Also write truth, estimate and difference pictures of each map into this folder "
                  "(NAME-truth.png, NAME-estimate.png, NAME-difference.png, NAME-comparison.png)");
  cmd->add_flag("--quiet", args->quiet, "Print nothing but errors (with --out, the scores go to the file only)");
  return [args]() {
    auto est = read_maps_file(args->maps);
    if (!est.ok()) {
      std::cerr << "catra score: " << est.error().message << "\n";
      return kExitBadInput;
    }
    auto truth = read_maps_file(args->truth);
    if (!truth.ok()) {
      std::cerr << "catra score: " << truth.error().message << "\n";
      return kExitBadInput;
    }
    // The outputs' folders only now that the input is checked (output_paths.h).
    Status folders = make_parent_folders("--out", args->out);
    if (folders.ok() && !args->images.empty()) folders = make_folder("--images", args->images);
    if (!folders.ok()) {
      std::cerr << "catra score: " << folders.error().message << "\n";
      return kExitFailure;
    }
    if (!args->images.empty()) {
      if (Status s = write_comparison_images(est.value(), truth.value(), args->images, nullptr); !s.ok()) {
        std::cerr << "catra score: " << s.error().message << "\n";
        return kExitFailure;
      }
    }
    const std::string json = score_to_json(score_maps(est.value(), truth.value(), args->options)).dump();
    if (!args->out.empty()) {
      if (Status s = write_file_atomically(args->out, json + "\n"); !s.ok()) {
        std::cerr << "catra score: " << s.error().message << "\n";
        return kExitFailure;
      }
    }
    if (!args->quiet) std::cout << json << "\n";
    return kExitOk;
  };
}

}  // namespace catra
