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
#include "apps/quest_spec.h"
#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

namespace catra {

namespace {

using Json = nlohmann::ordered_json;


// Either rule may end the run: the response budget, or the SD targets; the
// minimum count of each outcome guards the SD rule (an early run of one answer
// can make the posterior look narrow).
std::unique_ptr<planner::StoppingRule> stopping_rule(const QuestSpec& s) {
  std::vector<std::unique_ptr<planner::StoppingRule>> any;
  if (s.stop_responses) any.push_back(planner::stop_after_responses(*s.stop_responses));
  std::vector<std::unique_ptr<planner::StoppingRule>> all;
  if (!s.stop_sd.empty()) all.push_back(planner::stop_at_target_sd(s.stop_sd));
  if (s.stop_min_outcomes) all.push_back(planner::stop_after_min_outcomes(*s.stop_min_outcomes));
  if (all.size() == 1) any.push_back(std::move(all.front()));
  if (all.size() > 1) any.push_back(planner::stop_when_all(std::move(all)));
  if (any.empty()) return nullptr;
  if (any.size() == 1) return std::move(any.front());
  return planner::stop_when_any(std::move(any));
}

// Whole numbers print without ".0" so that a grid of integers reads back as
// written.
Json number(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return Json(static_cast<long long>(v));
  return Json(v);
}

Json named(const std::vector<planner::GridDimension>& dims, const std::vector<double>& values) {
  Json o = Json::object();
  for (std::size_t i = 0; i < dims.size(); ++i) o[dims[i].name] = number(values[i]);
  return o;
}

void print_next(int trial, const planner::GridPosterior& q, const planner::StimulusChoice& c) {
  Json line = Json::object();
  line["trial"] = trial;
  line["next"] = named(q.spec().stimuli, c.stimulus);
  line["expected_entropy"] = std::round(c.expected_entropy * 1e6) / 1e6;
  std::cout << line.dump() << std::endl;
}

void print_final(const planner::GridPosterior& q) {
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

int run_quest(const std::string& file, bool quiet) {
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
  auto parsed = parse_quest_spec(j);
  if (!parsed.ok()) {
    std::cerr << "catra quest: " << file << ": " << parsed.error().message << "\n";
    return kExitBadInput;
  }
  const QuestSpec spec = std::move(parsed).value();
  auto function = planner::make_psychometric(spec.function);
  if (!function.ok()) {
    std::cerr << "catra quest: " << file << ": function: " << function.error().message << " (one of "
              << join_names(planner::psychometric_names()) << ")\n";
    return kExitBadInput;
  }
  const planner::PsychometricFunction& f = *function.value();
  if (static_cast<int>(spec.grid.outcomes.size()) != f.outcome_count()) {
    std::cerr << "catra quest: " << file << ": outcomes: " << spec.function << " has " << f.outcome_count()
              << " outcomes (the first is p(first), the second its complement); the spec lists "
              << spec.grid.outcomes.size() << "\n";
    return kExitBadInput;
  }
  auto created = planner::GridPosterior::create(f, spec.grid);
  if (!created.ok()) {
    std::cerr << "catra quest: " << file << ": " << created.error().message << "\n";
    return kExitBadInput;
  }
  planner::GridPosterior& q = created.value();
  const std::unique_ptr<planner::StoppingRule> stop = stopping_rule(spec);
  if (stop) {
    if (Status s = stop->check(q); !s.ok()) {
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
      const planner::StimulusChoice c = q.next();
      if (!quiet) print_next(static_cast<int>(i) + 1, q, c);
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
    const planner::StimulusChoice c = q.next();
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
      std::cerr << "catra quest: unknown outcome \"" << line << "\" (expected " << join_names(spec.grid.outcomes, " or ")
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
  auto quiet = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "quest", "QUEST+ (Watson 2017) on a grid from a JSON spec: replay its \"responses\", or read one outcome a "
               "line from stdin; prints one JSON line per trial and the final estimates");
  cmd->add_option("--spec", *file, "Spec file (JSON: function, stimulus, parameters, outcomes[, responses, prior, "
                                   "marginalise, stop])")
      ->required();
  cmd->add_flag("--quiet", *quiet,
                "Replaying: print only the final estimates (and the stop), not a line per trial; asking, each "
                "question is still printed, as it is what is asked");
  return [file, quiet]() { return run_quest(*file, *quiet); };
}

}  // namespace catra
