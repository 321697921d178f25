#include "engine/session/trial_json.h"

namespace catra {

using nlohmann::json;
using nlohmann::ordered_json;

ordered_json stimulus_to_json(const Stimulus& s) {
  ordered_json j;
  j["task"] = task_name(s.task);
  switch (s.task) {
    case Task::kPupil:
      j["ring_radius_mm"] = s.ring_radius_mm;
      break;
    case Task::kScan:
      j["cell"] = {s.cell.i, s.cell.j};
      j["dot_radius_px"] = s.dot_radius_px;
      j["luminance_rel"] = s.luminance_rel;
      j["dwell_s"] = s.dwell_s;
      if (s.catch_trial) j["catch_trial"] = true;
      break;
    case Task::kBrightness:
      j["cell"] = {s.cell.i, s.cell.j};
      j["dot_radius_px"] = s.dot_radius_px;
      j["luminance_rel"] = s.luminance_rel;
      j["reference_cell"] = {s.reference_cell.i, s.reference_cell.j};
      j["reference_luminance_rel"] = s.reference_luminance_rel;
      break;
    case Task::kContrast:
      j["cell"] = {s.cell.i, s.cell.j};
      j["contrast"] = s.contrast;
      j["orientation"] = s.orientation;
      j["n_orientations"] = s.n_orientations;
      if (s.contrast_target != ContrastTarget::kUnstated) {
        j["contrast_target"] = s.contrast_target == ContrastTarget::kClearLens ? "clear_lens" : "cell";
      }
      break;
    case Task::kPsf:
      j["cell"] = {s.cell.i, s.cell.j};
      j["reference_cell"] = {s.reference_cell.i, s.reference_cell.j};
      j["model_beta"] = s.model_beta;
      j["model_sigma_deg"] = s.model_sigma_deg;
      break;
  }
  return j;
}

ordered_json presented_to_json(const Presented& p) {
  ordered_json j;
  j["stimulus"] = stimulus_to_json(p.stimulus);
  j["lens_xy_mm"] = {p.lens_xy_mm.x, p.lens_xy_mm.y};
  j["reference_lens_xy_mm"] = {p.reference_lens_xy_mm.x, p.reference_lens_xy_mm.y};
  j["beam_radius_mm"] = p.beam_radius_mm;
  j["reference_beam_radius_mm"] = p.reference_beam_radius_mm;
  return j;
}

ordered_json trial_to_json(const Trial& t) {
  ordered_json j;
  j["index"] = t.index;
  j["presented"] = presented_to_json(t.presented);
  j["response"] = response_to_json(t.response);
  j["session_time_s"] = t.session_time_s;
  return j;
}

ordered_json response_to_json(const Response& r) {
  return ordered_json{{"yes", r.yes},
                      {"yes2", r.yes2},
                      {"orientation", r.orientation},
                      {"response_time_s", r.response_time_s},
                      {"realigned", r.realigned}};
}

namespace {
Error bad(const std::string& what) { return Error{"session log: malformed " + what}; }

Cell cell_of(const json& j, const char* key) {
  if (!j.contains(key)) return Cell{};
  return Cell{j[key].at(0).get<int>(), j[key].at(1).get<int>()};
}
}  // namespace

Result<Stimulus> stimulus_from_json(const json& j) try {
  if (!j.is_object() || !j.contains("task")) return bad("stimulus");
  auto task = task_from_name(j["task"].get<std::string>());
  if (!task) return bad("stimulus task");
  Stimulus s;
  s.task = *task;
  s.ring_radius_mm = j.value("ring_radius_mm", 0.0);
  s.cell = cell_of(j, "cell");
  s.dot_radius_px = j.value("dot_radius_px", 0);
  s.luminance_rel = j.value("luminance_rel", 1.0);
  s.reference_cell = cell_of(j, "reference_cell");
  s.reference_luminance_rel = j.value("reference_luminance_rel", 1.0);
  s.dwell_s = j.value("dwell_s", 0.5);
  s.catch_trial = j.value("catch_trial", false);
  s.contrast = j.value("contrast", 0.0);
  s.orientation = j.value("orientation", 0);
  s.n_orientations = j.value("n_orientations", 4);
  if (j.contains("contrast_target")) {
    const std::string target = j.at("contrast_target").get<std::string>();
    if (target == "clear_lens") s.contrast_target = ContrastTarget::kClearLens;
    else if (target == "cell") s.contrast_target = ContrastTarget::kCell;
    else return bad("stimulus contrast_target (\"" + target + "\": must be cell or clear_lens)");
  }
  s.model_beta = j.value("model_beta", 0.0);
  s.model_sigma_deg = j.value("model_sigma_deg", 0.0);
  return s;
} catch (const json::exception& e) {
  return bad(std::string("stimulus (") + e.what() + ")");
}

Result<Presented> presented_from_json(const json& j) try {
  if (!j.is_object() || !j.contains("stimulus")) return bad("presented stimulus");
  auto s = stimulus_from_json(j["stimulus"]);
  CATRA_TRY(s);
  Presented p;
  p.stimulus = s.value();
  p.lens_xy_mm = {j["lens_xy_mm"].at(0).get<double>(), j["lens_xy_mm"].at(1).get<double>()};
  p.reference_lens_xy_mm = {j["reference_lens_xy_mm"].at(0).get<double>(), j["reference_lens_xy_mm"].at(1).get<double>()};
  p.beam_radius_mm = j.value("beam_radius_mm", 0.0);
  p.reference_beam_radius_mm = j.value("reference_beam_radius_mm", 0.0);
  return p;
} catch (const json::exception& e) {
  return bad(std::string("presented stimulus (") + e.what() + ")");
}

Result<Response> response_from_json(const json& j) try {
  if (!j.is_object()) return bad("response");
  Response r;
  r.yes = j.value("yes", false);
  r.yes2 = j.value("yes2", false);
  r.orientation = j.value("orientation", 0);
  r.response_time_s = j.value("response_time_s", 0.0);
  r.realigned = j.value("realigned", false);
  return r;
} catch (const json::exception& e) {
  return bad(std::string("response (") + e.what() + ")");
}

bool same_stimulus(const Stimulus& a, const Stimulus& b) {
  // A log written before trials named their contrast target (kUnstated)
  // still replays: the target is compared only where both state it.
  if (a.contrast_target == ContrastTarget::kUnstated || b.contrast_target == ContrastTarget::kUnstated) {
    Stimulus a2 = a, b2 = b;
    a2.contrast_target = b2.contrast_target = ContrastTarget::kUnstated;
    return stimulus_to_json(a2) == stimulus_to_json(b2);
  }
  return stimulus_to_json(a) == stimulus_to_json(b);
}

}  // namespace catra
