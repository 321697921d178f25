// `catra quest --spec FILE.json`: a QUEST+ procedure (Watson 2017) on a grid,
// from a JSON spec. With "responses" the spec is replayed: one line per trial
// with the stimulus chosen before that trial's answer, then the estimates.
// Without, the answers are read from stdin, one outcome name a line, until end
// of input or a stopping rule. Every line written to stdout is one JSON object.
//
// Spec keys (dimensions keep the order in which the file lists them):
//   function     a psychometric_names() entry, e.g. "weibull_db"
//   stimulus     {name: value | [values]}           the candidate stimuli
//   parameters   {name: value | [values]}           the parameter grid
//   outcomes     [first, second]                    first = the function's p(first)
//   responses    [outcome names]                    optional: replay these
//   prior        {parameter: [weights]}             optional: others uniform
//   marginalise  [parameter names]                  optional: psi-marginal (Prins 2013)
//   stop         {"responses": N, "sd": {parameter: target}, "min_outcomes": n}
// A list may use the shorthand [a, b, "...", z] (step b - a) or [a, "...", z]
// (step 1) for an arithmetic sequence that must end on z.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

namespace catra {

namespace {

using Json = nlohmann::ordered_json;

// A spec that breaks a rule: the message names the key and the rule; the
// caller prefixes the file.
struct SpecError {
  std::string message;
};

struct QuestSpec {
  std::string function;
  GridSpec grid;
  std::vector<std::string> responses;
  bool has_responses = false;
  std::optional<int> stop_responses;
  std::vector<std::pair<std::string, double>> stop_sd;
  std::optional<int> stop_min_outcomes;
};

// Longest "..." expansion accepted: a typo such as a step of 1e-9 should be an
// error, not an allocation of billions of grid points.
constexpr double kMaxExpandedValues = 1e7;
// How close the last value must be to the sequence (the rule).
constexpr double kRangeTolerance = 1e-9;

std::string join(const std::vector<std::string>& names, const std::string& sep = ", ") {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? sep : "") + names[i];
  return s;
}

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

std::vector<GridDimension> dimensions(const Json& j, const std::string& key) {
  if (!j.is_object() || j.empty()) throw SpecError{key + ": must be an object of name: value or [values]"};
  std::vector<GridDimension> dims;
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

std::optional<std::size_t> find_dimension(const std::vector<GridDimension>& dims, const std::string& name) {
  for (std::size_t i = 0; i < dims.size(); ++i)
    if (dims[i].name == name) return i;
  return std::nullopt;
}

std::string dimension_names(const std::vector<GridDimension>& dims) {
  std::vector<std::string> n;
  for (const auto& d : dims) n.push_back(d.name);
  return join(n);
}

QuestSpec parse_spec(const Json& j) {
  if (!j.is_object()) throw SpecError{"the spec must be a JSON object"};
  static const std::vector<std::string> kKeys = {"function", "stimulus", "parameters", "outcomes",
                                                 "responses", "prior", "marginalise", "stop", "tie_tolerance"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(kKeys.begin(), kKeys.end(), it.key()) == kKeys.end())
      throw SpecError{"unknown key \"" + it.key() + "\" (expected " + join(kKeys) + ")"};
  for (const char* required : {"function", "stimulus", "parameters", "outcomes"})
    if (!j.contains(required)) throw SpecError{std::string(required) + ": missing (required)"};

  QuestSpec s;
  if (!j["function"].is_string()) throw SpecError{"function: must be a string (one of " + join(psychometric_names()) + ")"};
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
                        join(s.grid.outcomes) + ")"};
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

// Either rule may end the run: the response budget, or the SD targets; the
// minimum count of each outcome guards the SD rule (an early run of one answer
// can make the posterior look narrow).
std::unique_ptr<StoppingRule> stopping_rule(const QuestSpec& s) {
  std::vector<std::unique_ptr<StoppingRule>> any;
  if (s.stop_responses) any.push_back(stop_after_responses(*s.stop_responses));
  std::vector<std::unique_ptr<StoppingRule>> all;
  if (!s.stop_sd.empty()) all.push_back(stop_at_target_sd(s.stop_sd));
  if (s.stop_min_outcomes) all.push_back(stop_after_min_outcomes(*s.stop_min_outcomes));
  if (all.size() == 1) any.push_back(std::move(all.front()));
  if (all.size() > 1) any.push_back(stop_when_all(std::move(all)));
  if (any.empty()) return nullptr;
  if (any.size() == 1) return std::move(any.front());
  return stop_when_any(std::move(any));
}

// Whole numbers print without ".0" so that a grid of integers reads back as
// written.
Json number(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return Json(static_cast<long long>(v));
  return Json(v);
}

Json named(const std::vector<GridDimension>& dims, const std::vector<double>& values) {
  Json o = Json::object();
  for (std::size_t i = 0; i < dims.size(); ++i) o[dims[i].name] = number(values[i]);
  return o;
}

void print_next(int trial, const GridPosterior& q, const StimulusChoice& c) {
  Json line = Json::object();
  line["trial"] = trial;
  line["next"] = named(q.spec().stimuli, c.stimulus);
  line["expected_entropy"] = std::round(c.expected_entropy * 1e6) / 1e6;
  std::cout << line.dump() << std::endl;
}

void print_final(const GridPosterior& q) {
  const auto& params = q.spec().parameters;
  std::vector<double> mean, sd;
  for (std::size_t i = 0; i < params.size(); ++i) {
    mean.push_back(q.mean(i));
    sd.push_back(q.sd(i));
  }
  Json est = Json::object();
  est["mode"] = named(params, q.mode());
  est["mean"] = named(params, mean);
  est["sd"] = named(params, sd);
  est["entropy"] = q.entropy();
  Json line = Json::object();
  line["final"] = est;
  std::cout << line.dump() << std::endl;
}

void print_stop(const std::string& why) {
  Json line = Json::object();
  line["stop"] = why;
  std::cout << line.dump() << std::endl;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

int run_quest(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::cerr << "catra quest: " << file << ": cannot open the spec file\n";
    return kExitBadInput;
  }
  std::ostringstream text;
  text << in.rdbuf();
  Json j;
  try {
    j = Json::parse(text.str());
  } catch (const Json::exception& e) {
    std::cerr << "catra quest: " << file << ": not valid JSON: " << e.what() << "\n";
    return kExitBadInput;
  }
  QuestSpec spec;
  try {
    spec = parse_spec(j);
  } catch (const SpecError& e) {
    std::cerr << "catra quest: " << file << ": " << e.message << "\n";
    return kExitBadInput;
  }
  auto function = make_psychometric(spec.function);
  if (!function.ok()) {
    std::cerr << "catra quest: " << file << ": function: " << function.error().message << " (one of "
              << join(psychometric_names()) << ")\n";
    return kExitBadInput;
  }
  const PsychometricFunction& f = *function.value();
  if (static_cast<int>(spec.grid.outcomes.size()) != f.outcome_count()) {
    std::cerr << "catra quest: " << file << ": outcomes: " << spec.function << " has " << f.outcome_count()
              << " outcomes (the first is p(first), the second its complement); the spec lists "
              << spec.grid.outcomes.size() << "\n";
    return kExitBadInput;
  }
  auto created = GridPosterior::create(f, spec.grid);
  if (!created.ok()) {
    std::cerr << "catra quest: " << file << ": " << created.error().message << "\n";
    return kExitBadInput;
  }
  GridPosterior& q = created.value();
  const std::unique_ptr<StoppingRule> stop = stopping_rule(spec);
  if (stop) {
    if (planner::Status s = stop->check(q); !s.ok()) {
      std::cerr << "catra quest: " << file << ": stop: " << s.error().message << "\n";
      return kExitBadInput;
    }
  }
  auto should_stop = [&]() -> std::optional<std::string> { return stop ? stop->should_stop(q) : std::nullopt; };

  if (spec.has_responses) {
    // The replay honours the stopping rule too: it shows where a live run
    // would have ended.
    for (std::size_t i = 0; i < spec.responses.size(); ++i) {
      if (auto why = should_stop()) {
        print_final(q);
        print_stop(*why);
        return kExitOk;
      }
      const StimulusChoice c = q.next();
      print_next(static_cast<int>(i) + 1, q, c);
      if (auto s = q.update(c.stimulus, spec.responses[i]); !s.ok()) {
        std::cerr << "catra quest: " << file << ": responses[" << i << "]: " << s.error().message << "\n";
        return kExitBadInput;
      }
    }
    print_final(q);
    if (auto why = should_stop()) print_stop(*why);
    return kExitOk;
  }

  for (int trial = 1;; ++trial) {
    if (auto why = should_stop()) {
      print_final(q);
      print_stop(*why);
      return kExitOk;
    }
    const StimulusChoice c = q.next();
    print_next(trial, q, c);
    std::string line;
    for (;;) {
      if (!std::getline(std::cin, line)) {
        print_final(q);
        print_stop("end of input");
        return kExitOk;
      }
      line = trim(line);
      if (line.empty()) continue;
      if (std::find(spec.grid.outcomes.begin(), spec.grid.outcomes.end(), line) != spec.grid.outcomes.end()) break;
      std::cerr << "catra quest: unknown outcome \"" << line << "\" (expected " << join(spec.grid.outcomes, " or ")
                << "); answer trial " << trial << " again\n";
    }
    if (auto s = q.update(c.stimulus, line); !s.ok()) {
      std::cerr << "catra quest: trial " << trial << ": " << s.error().message << "\n";
      return kExitFailure;
    }
  }
}

}  // namespace

CommandRun add_quest_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "quest", "QUEST+ (Watson 2017) on a grid from a JSON spec: replay its \"responses\", or read one outcome a "
               "line from stdin; prints one JSON line per trial and the final estimates");
  cmd->add_option("--spec", *file, "Spec file (JSON: function, stimulus, parameters, outcomes[, responses, prior, "
                                   "marginalise, stop])")
      ->required();
  return [file]() { return run_quest(*file); };
}

}  // namespace catra
