#include "engine/procedures/strategy.h"

#include <sstream>

#include "engine/core/config_table.h"
#include "engine/procedures/paper_strategy.h"
#include "engine/procedures/quest_method.h"

namespace catra {

const char* map_kind_name(MapKind kind) {
  switch (kind) {
    case MapKind::kOpacity: return "opacity";
    case MapKind::kAttenuation: return "attenuation";
    case MapKind::kPsf: return "psf";
    case MapKind::kContrast: return "contrast";
  }
  return "?";
}

Result<std::set<MapKind>> parse_map_kinds(const std::string& list) {
  std::set<MapKind> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "opacity") out.insert(MapKind::kOpacity);
    else if (item == "attenuation") out.insert(MapKind::kAttenuation);
    else if (item == "psf") out.insert(MapKind::kPsf);
    else if (item == "contrast") out.insert(MapKind::kContrast);
    else return Error{"--maps: unknown map \"" + item + "\" (known: opacity, attenuation, psf, contrast)"};
  }
  if (out.empty()) return Error{"--maps: give at least one of opacity, attenuation, psf, contrast"};
  return out;
}

std::set<MapKind> measurable_maps(const Prototype& p) {
  std::set<MapKind> out = {MapKind::kOpacity, MapKind::kAttenuation};
  if (p.supports(Task::kPsf)) out.insert(MapKind::kPsf);
  if (p.supports(Task::kContrast)) out.insert(MapKind::kContrast);
  return out;
}

Status SessionOptions::validate(const Prototype& p) const {
  for (MapKind m : maps) {
    if (m == MapKind::kPsf) CATRA_TRY(require_task(p, Task::kPsf));
    if (m == MapKind::kContrast) CATRA_TRY(require_task(p, Task::kContrast));
  }
  if (!(opacity_criterion > 0.0 && opacity_criterion < 1.0)) {
    return Error{"--opacity-criterion: must be in (0, 1) (got " + format_number(opacity_criterion) + ")"};
  }
  if (max_responses && *max_responses < 1) return Error{"--max-responses: must be >= 1"};
  if (scan_points < 0) return Error{"--scan-points: must be >= 0 (0 scans every cell)"};
  if (scan_points > 0 && scan_points < 4) return Error{"--scan-points: must be 0 (every cell) or at least 4"};
  if (!(scan_dwell_s > 0.0)) return Error{"--scan-dwell: must be > 0 seconds"};
  if (contrast_orientations < 2) return Error{"contrast orientations: must be >= 2"};
  return {};
}

std::vector<std::string> strategy_names() { return {"paper", "quest"}; }

Result<std::unique_ptr<Strategy>> make_strategy(const Prototype& prototype, const SessionOptions& options) {
  CATRA_TRY(options.validate(prototype));
  SessionOptions o = options;
  if (o.maps.empty()) o.maps = measurable_maps(prototype);
  if (o.strategy == "paper") return std::unique_ptr<Strategy>(new PaperStrategy(prototype, o));
  if (o.strategy == "quest") {
    return std::unique_ptr<Strategy>(new PaperStrategy(prototype, o, std::make_unique<QuestMethod>(prototype), "quest"));
  }
  if (o.strategy == "bayes") return Error{"--strategy: `bayes` is not built yet (issue 5); available: paper, quest"};
  return Error{"--strategy: unknown strategy `" + o.strategy + "` (available: paper, quest)"};
}

}  // namespace catra
