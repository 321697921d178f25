// SessionOptions as JSON, the form the session log keeps them in.
#pragma once

#include <nlohmann/json.hpp>

#include "engine/base/error.h"
#include "engine/procedures/strategy.h"

namespace catra {

nlohmann::ordered_json options_to_json(const SessionOptions& options);
Result<SessionOptions> options_from_json(const nlohmann::json& json);

}  // namespace catra
