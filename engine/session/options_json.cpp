#include "engine/session/options_json.h"

namespace catra {

nlohmann::ordered_json options_to_json(const SessionOptions& o) {
  nlohmann::ordered_json j;
  j["strategy"] = o.strategy;
  j["seed"] = o.seed;
  std::vector<std::string> maps;
  for (MapKind m : o.maps) maps.push_back(map_kind_name(m));
  j["maps"] = maps;
  j["opacity_criterion"] = o.opacity_criterion;
  j["max_responses"] = o.max_responses ? nlohmann::ordered_json(*o.max_responses) : nlohmann::ordered_json(nullptr);
  j["screen"] = o.screen;
  j["scan_points"] = o.scan_points;
  j["scan_dwell_s"] = o.scan_dwell_s;
  j["slow_scan_dwell_s"] = o.slow_scan_dwell_s;
  j["contrast_orientations"] = o.contrast_orientations;
  j["max_minutes"] = o.max_minutes ? nlohmann::ordered_json(*o.max_minutes) : nlohmann::ordered_json(nullptr);
  j["bayes_prior"] = bayes_prior_name(o.bayes.prior);
  j["bayes_inference"] = bayes_inference_name(o.bayes.inference);
  const BayesOptions& b = o.bayes;
  j["targets"] = {{"opacity", b.target_misclassified_share}, {"attenuation", b.target_attenuation_sd},
                  {"psf_beta", b.target_beta_sd}, {"psf_log_sigma", b.target_log_sigma_sd},
                  {"contrast", b.target_contrast_sd}};
  if (b.catch_every > 0) j["catch_every"] = b.catch_every;  // absent: none (and in logs before catch trials)
  j["min_opacity_mm2"] = b.min_opacity_mm2;
  return j;
}

Result<SessionOptions> options_from_json(const nlohmann::json& j) try {
  SessionOptions o;
  o.strategy = j.at("strategy").get<std::string>();
  o.seed = j.at("seed").get<std::uint64_t>();
  std::string list;
  for (const auto& m : j.at("maps")) list += (list.empty() ? "" : ",") + m.get<std::string>();
  if (!list.empty()) {
    auto maps = parse_map_kinds(list);
    if (!maps.ok()) return Error{"session log: options: `maps`: " + maps.error().message};
    o.maps = maps.value();
  }
  o.opacity_criterion = j.at("opacity_criterion").get<double>();
  if (!j.at("max_responses").is_null()) o.max_responses = j.at("max_responses").get<int>();
  o.screen = j.at("screen").get<bool>();
  o.scan_points = j.at("scan_points").get<int>();
  o.scan_dwell_s = j.at("scan_dwell_s").get<double>();
  o.slow_scan_dwell_s = j.at("slow_scan_dwell_s").get<double>();
  o.contrast_orientations = j.at("contrast_orientations").get<int>();
  // Logs written before strategy bayes lack these keys: the defaults then.
  if (j.contains("max_minutes") && !j.at("max_minutes").is_null()) o.max_minutes = j.at("max_minutes").get<double>();
  if (j.contains("bayes_prior")) {
    auto prior = parse_bayes_prior(j.at("bayes_prior").get<std::string>());
    if (!prior.ok()) return Error{"session log: options: " + prior.error().message};
    o.bayes.prior = prior.value();
  }
  if (j.contains("bayes_inference")) {
    auto inference = parse_bayes_inference(j.at("bayes_inference").get<std::string>());
    if (!inference.ok()) return Error{"session log: options: " + inference.error().message};
    o.bayes.inference = inference.value();
  }
  if (j.contains("targets")) {
    const auto& t = j.at("targets");
    o.bayes.target_misclassified_share = t.at("opacity").get<double>();
    o.bayes.target_attenuation_sd = t.at("attenuation").get<double>();
    o.bayes.target_beta_sd = t.at("psf_beta").get<double>();
    o.bayes.target_log_sigma_sd = t.at("psf_log_sigma").get<double>();
    o.bayes.target_contrast_sd = t.at("contrast").get<double>();
  }
  o.bayes.catch_every = j.value("catch_every", 0);
  o.bayes.min_opacity_mm2 = j.value("min_opacity_mm2", 0.1);  // logs before issue 26: the default
  // Named as the log's options name them.
  if (Status s = o.bayes.validate([](const std::string& field) { return "session log: options: `" + field + "`"; }); !s.ok()) {
    return s.error();
  }
  return o;
} catch (const nlohmann::json::exception& e) {
  return Error{std::string("session log: malformed options (") + e.what() + ")"};
}

}  // namespace catra
