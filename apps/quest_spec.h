// The spec file of `catra quest` (its keys: quest_command.cpp's header),
// parsed apart from the command so that the fuzzing harness (tests/fuzz/)
// runs the very parser the command does.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "planner/grid_posterior.h"
#include "engine/base/error.h"

namespace catra {

struct QuestSpec {
  std::string function;
  planner::GridSpec grid;
  std::vector<std::string> responses;
  bool has_responses = false;
  std::optional<int> stop_responses;
  std::vector<std::pair<std::string, double>> stop_sd;
  std::optional<int> stop_min_outcomes;
};

// The spec, or an Error whose message names the key and the rule (the caller
// prefixes the file).
Result<QuestSpec> parse_quest_spec(const nlohmann::ordered_json& j);

// Names joined with `sep`, for messages.
std::string join_names(const std::vector<std::string>& names, const std::string& sep = ", ");

}  // namespace catra
