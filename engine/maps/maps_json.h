// maps.json (session-output.md, "DIR/maps.json"): the schema `catra.maps/1`,
// written and read back. `catra truth` writes the same schema with every sd 0.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "engine/base/error.h"
#include "engine/core/map_set.h"

namespace catra {

inline constexpr const char* kMapsSchema = "catra.maps/1";

nlohmann::ordered_json maps_to_json(const MapSet& maps);
// Reads a map set; `label` names the file in messages (key and rule).
Result<MapSet> maps_from_json(const nlohmann::json& json, const std::string& label);
Result<MapSet> read_maps_file(const std::string& path);
// The opacity figures of the `--json` summaries (catra screen, catra truth):
// opacity_area_mm2, opacity_centroid_mm ([x, y] or null) and
// mean_attenuation_in_opacity (or null), added to `out` in that order.
void add_opacity_figures(const MapSet& maps, nlohmann::ordered_json& out);
// Writes maps.json atomically, two-space indented.
Status write_maps_file(const MapSet& maps, const std::string& path);

}  // namespace catra
