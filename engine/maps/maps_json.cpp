#include "engine/maps/maps_json.h"

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "engine/core/atomic_file.h"

namespace catra {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

ordered_json estimate_json(const Estimate& e) { return ordered_json{{"mean", e.mean}, {"sd", e.sd}}; }

}  // namespace

ordered_json maps_to_json(const MapSet& m) {
  ordered_json j;
  j["schema"] = kMapsSchema;
  j["prototype"] = m.prototype;
  j["strategy"] = m.strategy;
  j["seed"] = m.seed;
  j["eye"] = m.eye;
  if (!m.subject.empty()) j["subject"] = m.subject;  // only when the session named one
  j["opacity_criterion"] = m.opacity_criterion;
  j["pupil_radius_mm"] = estimate_json(m.pupil_radius_mm);
  j["grid"] = ordered_json{{"pitch_mm", m.pitch_mm}, {"beam_radius_mm", m.beam_radius_mm}};
  ordered_json cells = ordered_json::array();
  for (const CellMaps& c : m.cells) {
    ordered_json cj;
    cj["x_mm"] = c.xy_mm.x;
    cj["y_mm"] = c.xy_mm.y;
    cj["p_opaque"] = c.p_opaque;
    if (c.attenuation) cj["attenuation"] = estimate_json(*c.attenuation);
    if (c.psf_beta) cj["psf_beta"] = estimate_json(*c.psf_beta);
    if (c.psf_sigma_deg) cj["psf_sigma_deg"] = estimate_json(*c.psf_sigma_deg);
    if (c.contrast_threshold) cj["contrast_threshold"] = estimate_json(*c.contrast_threshold);
    cells.push_back(std::move(cj));
  }
  j["cells"] = std::move(cells);
  ordered_json s;
  s["opacity_area_mm2"] = m.summary.opacity_area_mm2;
  s["opacity_centroid_mm"] = m.summary.opacity_centroid_mm
                                 ? ordered_json::array({m.summary.opacity_centroid_mm->x, m.summary.opacity_centroid_mm->y})
                                 : ordered_json(nullptr);
  s["cataract_present"] = ordered_json{{"p", m.summary.cataract_p}, {"decision", m.summary.cataract_decision}};
  if (!m.summary.cataract_outcome.empty()) s["cataract_present"]["outcome"] = m.summary.cataract_outcome;
  if (m.summary.covered_share) s["covered_share"] = *m.summary.covered_share;
  if (m.summary.information_bound_answers) s["information_bound_answers"] = *m.summary.information_bound_answers;
  if (m.summary.efficiency) s["efficiency"] = *m.summary.efficiency;
  s["warnings"] = m.summary.warnings;
  j["summary"] = std::move(s);
  if (!m.stop_reason.empty()) j["stop_reason"] = m.stop_reason;
  if (m.responses) {
    ordered_json r;
    int total = 0;
    for (const auto& [task, n] : *m.responses) total += n;
    r["total"] = total;
    for (const char* task : {"pupil", "scan", "brightness", "psf", "contrast"}) {
      auto it = m.responses->find(task);
      r[task] = it == m.responses->end() ? 0 : it->second;
    }
    j["responses"] = std::move(r);
    j["realignments"] = m.realignments;
    j["duration_s"] = m.duration_s;
  }
  if (m.reliability) {
    const Reliability& r = *m.reliability;
    j["reliability"] = ordered_json{{"confident", r.confident},
                                    {"contradicted", r.contradicted},
                                    {"expected_contradicted", r.expected_contradicted},
                                    {"scan_confident_clear", r.scan_confident_clear},
                                    {"scan_false_faded", r.scan_false_faded},
                                    {"scan_confident_faded", r.scan_confident_faded},
                                    {"scan_false_clear", r.scan_false_clear},
                                    {"catch_fp_shown", r.catch_fp_shown},
                                    {"catch_fp_failed", r.catch_fp_failed},
                                    {"catch_fn_shown", r.catch_fn_shown},
                                    {"catch_fn_failed", r.catch_fn_failed}};
  }
  if (m.planner_ms) {
    j["planner_ms"] = ordered_json{{"mean", m.planner_ms->mean_ms}, {"p95", m.planner_ms->p95_ms}, {"max", m.planner_ms->max_ms}};
  }
  return j;
}

namespace {

struct Reader {
  const std::string& label;
  Error error(const std::string& key, const std::string& rule) const {
    return Error{label + ": key `" + key + "`: " + rule};
  }
  Result<double> number(const json& j, const char* key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) return error(path + key, "is required");
    if (!j[key].is_number()) return error(path + key, "must be a number");
    return j[key].get<double>();
  }
  Result<std::optional<Estimate>> estimate(const json& j, const char* key, const std::string& path) const {
    if (!j.contains(key)) return std::optional<Estimate>{};
    const json& e = j[key];
    const std::string p = path + key + ".";
    auto mean = number(e, "mean", p);
    CATRA_TRY(mean);
    auto sd = number(e, "sd", p);
    CATRA_TRY(sd);
    if (sd.value() < 0.0) return error(p + "sd", "must be >= 0");
    return std::optional<Estimate>{Estimate{mean.value(), sd.value()}};
  }
};

}  // namespace

Result<MapSet> maps_from_json(const json& j, const std::string& label) try {
  Reader rd{label};
  MapSet m;
  if (!j.is_object()) return Error{label + ": not a JSON object"};
  if (!j.contains("schema") || j["schema"] != kMapsSchema) {
    return rd.error("schema", std::string("must be \"") + kMapsSchema + "\"");
  }
  auto str = [&](const char* key, std::string& out) {
    if (j.contains(key) && j[key].is_string()) out = j[key].get<std::string>();
  };
  str("prototype", m.prototype);
  str("strategy", m.strategy);
  str("eye", m.eye);
  str("subject", m.subject);
  if (j.contains("seed") && j["seed"].is_number_unsigned()) m.seed = j["seed"].get<std::uint64_t>();
  if (j.contains("opacity_criterion")) {
    auto c = rd.number(j, "opacity_criterion", "");
    CATRA_TRY(c);
    m.opacity_criterion = c.value();
  }
  auto pupil = rd.estimate(j, "pupil_radius_mm", "");
  CATRA_TRY(pupil);
  if (!pupil.value()) return rd.error("pupil_radius_mm", "is required");
  m.pupil_radius_mm = *pupil.value();
  if (!j.contains("grid")) return rd.error("grid", "is required");
  auto pitch = rd.number(j["grid"], "pitch_mm", "grid.");
  CATRA_TRY(pitch);
  if (!(pitch.value() > 0.0)) return rd.error("grid.pitch_mm", "must be > 0");
  m.pitch_mm = pitch.value();
  auto beam = rd.number(j["grid"], "beam_radius_mm", "grid.");
  CATRA_TRY(beam);
  m.beam_radius_mm = beam.value();

  if (!j.contains("cells") || !j["cells"].is_array()) return rd.error("cells", "must be an array");
  for (std::size_t k = 0; k < j["cells"].size(); ++k) {
    const json& cj = j["cells"][k];
    const std::string path = "cells[" + std::to_string(k) + "].";
    CellMaps c;
    auto x = rd.number(cj, "x_mm", path);
    CATRA_TRY(x);
    auto y = rd.number(cj, "y_mm", path);
    CATRA_TRY(y);
    c.xy_mm = {x.value(), y.value()};
    c.cell = Cell{static_cast<int>(std::lround(x.value() / m.pitch_mm)), static_cast<int>(std::lround(y.value() / m.pitch_mm))};
    auto p = rd.number(cj, "p_opaque", path);
    CATRA_TRY(p);
    if (p.value() < 0.0 || p.value() > 1.0) return rd.error(path + "p_opaque", "must be in [0, 1]");
    c.p_opaque = p.value();
    auto a = rd.estimate(cj, "attenuation", path);
    CATRA_TRY(a);
    c.attenuation = a.value();
    auto b = rd.estimate(cj, "psf_beta", path);
    CATRA_TRY(b);
    c.psf_beta = b.value();
    auto s = rd.estimate(cj, "psf_sigma_deg", path);
    CATRA_TRY(s);
    c.psf_sigma_deg = s.value();
    auto ct = rd.estimate(cj, "contrast_threshold", path);
    CATRA_TRY(ct);
    c.contrast_threshold = ct.value();
    m.cells.push_back(c);
  }

  if (j.contains("stop_reason") && j["stop_reason"].is_string()) m.stop_reason = j["stop_reason"].get<std::string>();
  if (j.contains("summary") && j["summary"].is_object()) {
    const json& s = j["summary"];
    if (s.contains("opacity_area_mm2") && s["opacity_area_mm2"].is_number()) m.summary.opacity_area_mm2 = s["opacity_area_mm2"].get<double>();
    if (s.contains("opacity_centroid_mm") && s["opacity_centroid_mm"].is_array() && s["opacity_centroid_mm"].size() == 2) {
      m.summary.opacity_centroid_mm = glm::dvec2(s["opacity_centroid_mm"][0].get<double>(), s["opacity_centroid_mm"][1].get<double>());
    }
    if (s.contains("cataract_present") && s["cataract_present"].is_object()) {
      m.summary.cataract_p = s["cataract_present"].value("p", 0.0);
      m.summary.cataract_decision = s["cataract_present"].value("decision", false);
      m.summary.cataract_outcome = s["cataract_present"].value("outcome", std::string());
    }
    for (auto [key, field] : {std::pair{"covered_share", &m.summary.covered_share},
                              std::pair{"information_bound_answers", &m.summary.information_bound_answers},
                              std::pair{"efficiency", &m.summary.efficiency}}) {
      if (s.contains(key) && s[key].is_number()) *field = s[key].get<double>();
    }
    if (s.contains("warnings") && s["warnings"].is_array()) {
      for (const json& w : s["warnings"]) {
        if (w.is_string()) m.summary.warnings.push_back(w.get<std::string>());
      }
    }
  }
  if (j.contains("responses") && j["responses"].is_object()) {
    std::map<std::string, int> r;
    for (const auto& [k, v] : j["responses"].items()) {
      if (k != "total" && v.is_number_integer()) r[k] = v.get<int>();
    }
    m.responses = r;
  }
  if (j.contains("realignments") && j["realignments"].is_number_integer()) m.realignments = j["realignments"].get<int>();
  if (j.contains("duration_s") && j["duration_s"].is_number()) m.duration_s = j["duration_s"].get<double>();
  if (j.contains("reliability") && j["reliability"].is_object()) {
    const json& r = j["reliability"];
    Reliability out;
    out.confident = r.value("confident", 0);
    out.contradicted = r.value("contradicted", 0);
    out.expected_contradicted = r.value("expected_contradicted", 0.0);
    out.scan_confident_clear = r.value("scan_confident_clear", 0);
    out.scan_false_faded = r.value("scan_false_faded", 0);
    out.scan_confident_faded = r.value("scan_confident_faded", 0);
    out.scan_false_clear = r.value("scan_false_clear", 0);
    out.catch_fp_shown = r.value("catch_fp_shown", 0);
    out.catch_fp_failed = r.value("catch_fp_failed", 0);
    out.catch_fn_shown = r.value("catch_fn_shown", 0);
    out.catch_fn_failed = r.value("catch_fn_failed", 0);
    m.reliability = out;
  }
  if (j.contains("planner_ms") && j["planner_ms"].is_object()) {
    const json& t = j["planner_ms"];
    m.planner_ms = PlannerTiming{t.value("mean", 0.0), t.value("p95", 0.0), t.value("max", 0.0)};
  }
  return m;
} catch (const json::exception& e) {
  // A value of the wrong type somewhere the checks above do not look.
  return Error{label + ": not a valid catra.maps/1 file (" + e.what() + ")"};
}

Result<MapSet> read_maps_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot be read (missing or not readable)"};
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Error{path + ": not valid JSON"};
  return maps_from_json(j, path);
}

Status write_maps_file(const MapSet& maps, const std::string& path) {
  return write_file_atomically(path, maps_to_json(maps).dump(2) + "\n");
}

void add_opacity_figures(const MapSet& maps, nlohmann::ordered_json& out) {
  out["opacity_area_mm2"] = maps.summary.opacity_area_mm2;
  if (maps.summary.opacity_centroid_mm)
    out["opacity_centroid_mm"] = {maps.summary.opacity_centroid_mm->x, maps.summary.opacity_centroid_mm->y};
  else
    out["opacity_centroid_mm"] = nullptr;
  const std::optional<double> a = mean_attenuation_in_opacity(maps);
  out["mean_attenuation_in_opacity"] = a ? nlohmann::ordered_json(*a) : nlohmann::ordered_json(nullptr);
}

}  // namespace catra
