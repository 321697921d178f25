// libFuzzer harness (issue 12): the spec parser of `catra quest` (apps/quest_spec.cpp) and the QUEST+ grid checks.
// Any input must give a value or an Error, never a crash, a hang, a
// sanitizer report or an exception. Seed corpus: corpus/quest_spec/; inputs
// that once failed: regressions/quest_spec/ (replayed by the normal test suite).
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/quest_spec.h"
#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text, nullptr, false);
  if (j.is_discarded()) return 0;
  auto spec = catra::parse_quest_spec(j);
  if (!spec.ok()) return 0;
  // What `catra quest` does next: the function, then the grid, whose
  // checks (outcomes, prior, marginalise) belong to the planner. Grids over
  // 10^5 points are valid but only slow; they are left out.
  auto function = catra::planner::make_psychometric(spec.value().function);
  if (!function.ok()) return 0;
  double points = 1.0;
  for (const auto& d : spec.value().grid.stimuli) points *= static_cast<double>(d.values.size());
  for (const auto& d : spec.value().grid.parameters) points *= static_cast<double>(d.values.size());
  if (points > 1e5) return 0;
  (void)catra::planner::GridPosterior::create(*function.value(), spec.value().grid);
  return 0;
}
