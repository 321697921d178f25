// `catra score`: a session's maps against the truth (session-output.md, "Scoring").
#include <iostream>

#include "apps/commands.h"
#include "engine/maps/maps_json.h"
#include "engine/maps/score.h"

namespace catra {

CommandRun add_score_command(CLI::App& app) {
  struct Args {
    std::string maps, truth;
    ScoreOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("score", "Score a session's maps.json against truth maps; prints one JSON object");
  cmd->add_option("--maps", args->maps, "maps.json of a session")->required();
  cmd->add_option("--truth", args->truth, "truth JSON written by `catra truth`")->required();
  cmd->add_option("--fovea-radius-deg", args->options.fovea_radius_deg,
                  "Cells whose true PSF sigma reaches this are left out of the PSF and contrast metrics")
      ->capture_default_str();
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
    std::cout << score_to_json(score_maps(est.value(), truth.value(), args->options)).dump() << "\n";
    return kExitOk;
  };
}

}  // namespace catra
