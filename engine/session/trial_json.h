// Stimulus, Presented and Response as JSON, the form they take in the session
// log. Round trips are exact: doubles are written with 17 significant digits
// by nlohmann-json.
#pragma once

#include <nlohmann/json.hpp>

#include "engine/base/error.h"
#include "engine/core/stimulus.h"

namespace catra {

nlohmann::ordered_json stimulus_to_json(const Stimulus& s);
nlohmann::ordered_json presented_to_json(const Presented& p);
nlohmann::ordered_json response_to_json(const Response& r);
// A whole trial: index, presented, response, session_time_s.
nlohmann::ordered_json trial_to_json(const Trial& t);
Result<Stimulus> stimulus_from_json(const nlohmann::json& j);
Result<Presented> presented_from_json(const nlohmann::json& j);
Result<Response> response_from_json(const nlohmann::json& j);

// True when two stimuli ask for the same thing (every field equal; a
// contrast target only where both state it).
bool same_stimulus(const Stimulus& a, const Stimulus& b);

}  // namespace catra
