#include "apps/quest_spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "planner/psychometric.h"

namespace catra {

namespace {

using Json = nlohmann::ordered_json;

// A spec that breaks a rule: the message names the key and the rule; the
// caller prefixes the file.
struct SpecError {
  std::string message;
};




// Longest "..." expansion accepted: a typo such as a step of 1e-9 should be an
// error, not an allocation of billions of grid points.
constexpr double kMaxExpandedValues = 1e7;
// How close the last value must be to the sequence (the rule).
constexpr double kRangeTolerance = 1e-9;


// Grid values computed as a + i * step carry binary noise (0.8 + 3 * 0.2 =
// 1.4000000000000001); 12 significant digits print them as written and keep
// them within far less than the 1e-9 on-grid tolerance.
double tidy(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

bool is_ellipsis(const Json& j) { return j.is_string() && j.get<std::string>() == "..."; }

std::vector<double> expand_values(const Json& j, const std::string& key) {
  if (j.is_number()) return {j.get<double>()};
  if (!j.is_array()) throw SpecError{key + ": must be a number or a list of numbers"};
  if (j.empty()) throw SpecError{key + ": must list at least one value"};
  std::size_t dots = j.size();
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (is_ellipsis(j[i])) {
      if (dots != j.size()) throw SpecError{key + ": \"...\" may appear only once"};
      dots = i;
    } else if (!j[i].is_number()) {
      throw SpecError{key + "[" + std::to_string(i) + "]: must be a number or \"...\""};
    }
  }
  if (dots == j.size()) {
    std::vector<double> v;
    for (const Json& x : j) v.push_back(x.get<double>());
    return v;
  }
  if (!((dots == 1 || dots == 2) && j.size() == dots + 2))
    throw SpecError{key + ": \"...\" must come as [a, \"...\", z] or [a, b, \"...\", z]"};
  const double a = j[0].get<double>();
  const double step = dots == 2 ? j[1].get<double>() - a : 1.0;
  const double z = j[dots + 1].get<double>();
  if (step == 0.0) throw SpecError{key + ": the step b - a of [a, b, \"...\", z] must not be 0"};
  const double steps = (z - a) / step;
  const double n = std::round(steps);
  if (!(n >= static_cast<double>(dots - 1)) || n > kMaxExpandedValues)
    throw SpecError{key + ": [" + j[0].dump() + (dots == 2 ? ", " + j[1].dump() : "") + ", \"...\", " +
                    j[dots + 1].dump() + "] does not run from a towards z in at most 1e7 steps"};
  if (std::abs(a + n * step - z) > kRangeTolerance * std::max(1.0, std::abs(z)))
    throw SpecError{key + ": " + j[dots + 1].dump() + " is not reached from " + j[0].dump() + " in steps of " +
                    Json(tidy(step)).dump() + " (within 1e-9)"};
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n) + 1);
  for (double i = 0; i <= n; i += 1.0) v.push_back(tidy(a + i * step));
  v.back() = z;
  return v;
}

std::vector<planner::GridDimension> dimensions(const Json& j, const std::string& key) {
  if (!j.is_object() || j.empty()) throw SpecError{key + ": must be an object of name: value or [values]"};
  std::vector<planner::GridDimension> dims;
  for (auto it = j.begin(); it != j.end(); ++it)
    dims.push_back({it.key(), expand_values(it.value(), key + "." + it.key())});
  return dims;
}

std::vector<std::string> names(const Json& j, const std::string& key) {
  if (!j.is_array()) throw SpecError{key + ": must be a list of names"};
  std::vector<std::string> v;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_string()) throw SpecError{key + "[" + std::to_string(i) + "]: must be a string"};
    v.push_back(j[i].get<std::string>());
  }
  return v;
}

int positive_int(const Json& j, const std::string& key) {
  if (!j.is_number_integer() || j.get<long long>() < 1 || j.get<long long>() > 1000000000)
    throw SpecError{key + ": must be a whole number >= 1"};
  return j.get<int>();
}

std::optional<std::size_t> find_dimension(const std::vector<planner::GridDimension>& dims, const std::string& name) {
  for (std::size_t i = 0; i < dims.size(); ++i)
    if (dims[i].name == name) return i;
  return std::nullopt;
}

std::string dimension_names(const std::vector<planner::GridDimension>& dims) {
  std::vector<std::string> n;
  for (const auto& d : dims) n.push_back(d.name);
  return join_names(n);
}

QuestSpec parse_spec_or_throw(const Json& j) {
  if (!j.is_object()) throw SpecError{"the spec must be a JSON object"};
  static const std::vector<std::string> kKeys = {"function", "stimulus", "parameters", "outcomes",
                                                 "responses", "prior", "marginalise", "stop", "tie_tolerance"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(kKeys.begin(), kKeys.end(), it.key()) == kKeys.end())
      throw SpecError{"unknown key \"" + it.key() + "\" (expected " + join_names(kKeys) + ")"};
  for (const char* required : {"function", "stimulus", "parameters", "outcomes"})
    if (!j.contains(required)) throw SpecError{std::string(required) + ": missing (required)"};

  QuestSpec s;
  if (!j["function"].is_string()) throw SpecError{"function: must be a string (one of " + join_names(planner::psychometric_names()) + ")"};
  s.function = j["function"].get<std::string>();
  s.grid.stimuli = dimensions(j["stimulus"], "stimulus");
  s.grid.parameters = dimensions(j["parameters"], "parameters");
  s.grid.outcomes = names(j["outcomes"], "outcomes");

  if (j.contains("responses")) {
    s.has_responses = true;
    s.responses = names(j["responses"], "responses");
    for (std::size_t i = 0; i < s.responses.size(); ++i)
      if (std::find(s.grid.outcomes.begin(), s.grid.outcomes.end(), s.responses[i]) == s.grid.outcomes.end())
        throw SpecError{"responses[" + std::to_string(i) + "]: \"" + s.responses[i] + "\" is not an outcome (" +
                        join_names(s.grid.outcomes) + ")"};
  }

  if (j.contains("prior")) {
    const Json& p = j["prior"];
    if (!p.is_object()) throw SpecError{"prior: must be an object of parameter: [weights]"};
    for (const auto& d : s.grid.parameters) s.grid.prior.push_back(std::vector<double>(d.values.size(), 1.0));
    for (auto it = p.begin(); it != p.end(); ++it) {
      const std::string key = "prior." + it.key();
      auto index = find_dimension(s.grid.parameters, it.key());
      if (!index) throw SpecError{key + ": not a parameter (" + dimension_names(s.grid.parameters) + ")"};
      std::vector<double> w = expand_values(it.value(), key);
      if (w.size() != s.grid.parameters[*index].values.size())
        throw SpecError{key + ": " + std::to_string(w.size()) + " weights for " +
                        std::to_string(s.grid.parameters[*index].values.size()) + " values of " + it.key()};
      s.grid.prior[*index] = std::move(w);
    }
  }

  if (j.contains("tie_tolerance")) {
    // Relative distance from the least expected entropy that counts as a tie
    // (default 1e-9; 0 = the exact minimum, as Watson's implementation takes).
    if (!j["tie_tolerance"].is_number() || !(j["tie_tolerance"].get<double>() >= 0.0))
      throw SpecError{"tie_tolerance: must be a number >= 0"};
    s.grid.tie_tolerance = j["tie_tolerance"].get<double>();
  }

  if (j.contains("marginalise")) {
    s.grid.marginalise = names(j["marginalise"], "marginalise");
    for (std::size_t i = 0; i < s.grid.marginalise.size(); ++i)
      if (!find_dimension(s.grid.parameters, s.grid.marginalise[i]))
        throw SpecError{"marginalise[" + std::to_string(i) + "]: \"" + s.grid.marginalise[i] +
                        "\" is not a parameter (" + dimension_names(s.grid.parameters) + ")"};
  }

  if (j.contains("stop")) {
    const Json& st = j["stop"];
    if (!st.is_object()) throw SpecError{"stop: must be an object with responses, sd and/or min_outcomes"};
    for (auto it = st.begin(); it != st.end(); ++it) {
      const std::string key = "stop." + it.key();
      if (it.key() == "responses") {
        s.stop_responses = positive_int(it.value(), key);
      } else if (it.key() == "min_outcomes") {
        s.stop_min_outcomes = positive_int(it.value(), key);
      } else if (it.key() == "sd") {
        if (!it.value().is_object() || it.value().empty())
          throw SpecError{key + ": must be an object of parameter: target SD"};
        for (auto t = it.value().begin(); t != it.value().end(); ++t) {
          if (!find_dimension(s.grid.parameters, t.key()))
            throw SpecError{key + "." + t.key() + ": not a parameter (" + dimension_names(s.grid.parameters) + ")"};
          if (!t.value().is_number() || !(t.value().get<double>() > 0.0))
            throw SpecError{key + "." + t.key() + ": must be a number > 0"};
          s.stop_sd.emplace_back(t.key(), t.value().get<double>());
        }
      } else {
        throw SpecError{"stop: unknown key \"" + it.key() + "\" (expected responses, sd, min_outcomes)"};
      }
    }
  }
  return s;
}

}  // namespace

std::string join_names(const std::vector<std::string>& names, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? sep : "") + names[i];
  return s;
}


Result<QuestSpec> parse_quest_spec(const Json& j) {
  try {
    return parse_spec_or_throw(j);
  } catch (const SpecError& e) {
    return Error{e.message};
  }
}

}  // namespace catra
