// `catra truth`: the truth maps of an eye on a prototype (eye-model.md 5).
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/output_paths.h"
#include "engine/maps/map_images.h"
#include "engine/maps/maps_json.h"
#include "engine/optics/prototype.h"
#include "observers/eye.h"
#include "observers/truth_maps.h"

namespace catra {

CommandRun add_truth_command(CLI::App& app) {
  struct Args {
    std::string eye, prototype = "phone", out, images;
    double criterion = 0.2;
    bool quiet = false;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("truth", "Write the truth maps of an eye on a prototype (eye-model.md section 5) "
                                              "as JSON in the maps.json schema, every sd 0");
  cmd->add_option("--eye", args->eye, "Eye file (TOML, eye-model.md section 2; default: the built-in default eye)");
  cmd->add_option("--prototype", args->prototype, "dual_lcd | dlp_mask | phone | a prototype TOML file")->capture_default_str();
  cmd->add_option("--out", args->out, "Output JSON file")->required();
  cmd->add_option("--opacity-criterion", args->criterion, "Attenuation at which a cell counts as opaque, in (0, 1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--images", args->images, "Also write map images (PNG and EXR) into this folder");
  cmd->add_flag("--quiet", args->quiet, "Print nothing but errors");
  cmd->add_flag("--json", args->json, "Print the summary as one JSON object on stdout instead of prose");
  return [args]() {
    Result<Eye> eye = args->eye.empty() ? Result<Eye>(default_eye()) : load_eye_file(args->eye);
    if (!eye.ok()) {
      std::cerr << "catra truth: " << eye.error().message << "\n";
      return kExitBadInput;
    }
    auto proto = load_prototype(args->prototype);
    if (!proto.ok()) {
      std::cerr << "catra truth: " << proto.error().message << "\n";
      return kExitBadInput;
    }
    if (!(args->criterion > 0.0 && args->criterion < 1.0)) {
      std::cerr << "catra truth: --opacity-criterion: must be in (0, 1) (got " << args->criterion << ")\n";
      return kExitBadInput;
    }
    const MapSet truth = truth_maps(eye.value(), proto.value(), args->criterion);
    // The outputs' folders only now that the input is checked (output_paths.h).
    Status folders = make_parent_folders("--out", args->out);
    if (folders.ok() && !args->images.empty()) folders = make_folder("--images", args->images);
    if (!folders.ok()) {
      std::cerr << "catra truth: " << folders.error().message << "\n";
      return kExitFailure;
    }
    if (Status s = write_maps_file(truth, args->out); !s.ok()) {
      std::cerr << "catra truth: " << s.error().message << "\n";
      return kExitFailure;
    }
    if (!args->images.empty()) {
      std::vector<std::string> written;
      if (Status s = write_map_images(truth, args->images, &written); !s.ok()) {
        std::cerr << "catra truth: " << s.error().message << "\n";
        return kExitFailure;
      }
    }
    if (args->json) {
      nlohmann::ordered_json j;
      j["schema"] = "catra.truth-summary/1";
      j["out"] = args->out;
      j["eye"] = truth.eye;
      j["prototype"] = truth.prototype;
      j["cells"] = truth.cells.size();
      j["pupil_radius_mm"] = truth.pupil_radius_mm.mean;
      add_opacity_figures(truth, j);
      if (!args->images.empty()) j["images"] = args->images;
      std::cout << j.dump() << "\n";
    } else if (!args->quiet)
      std::cout << "catra truth: " << truth.cells.size() << " cells, opacity " << truth.summary.opacity_area_mm2
              << " mm^2; wrote " << args->out << "\n";
    return kExitOk;
  };
}

}  // namespace catra
